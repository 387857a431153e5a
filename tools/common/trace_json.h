// Episode traces in the format of the reference fixtures
// (../shared/fixtures/reference/README.md, "Environment traces"):
//
//   {"map": name, "start": [x, y], "ground_truth_free_cells": n,
//    "steps": [{"step", "robot", "node_coords", "utility", "guidepost", "neighbors",
//               "frontiers", "known_free_cells", "known_occupied_cells", "travel_dist",
//               "action", "reward_after_action", "done_after_action"}, ...]}
//
// Step i is the state after i actions, then the action taken from it and its
// outcome. The last step has "action": null and no reward or done keys. Keys
// are written in the fixtures' order.
#ifndef ARIADNE_TOOLS_COMMON_TRACE_JSON_H_
#define ARIADNE_TOOLS_COMMON_TRACE_JSON_H_

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ariadne/geometry.h"
#include "ariadne/sim/episode.h"

namespace ariadne::tools {

// Records one episode. Call BeginEpisode() after Episode::Reset(), then
// RecordState() for the state before each action and RecordAction() for the
// action, and RecordState() once more for the final state.
class TraceRecorder {
 public:
  // Drops any earlier recording and takes the episode's map name, start and
  // ground-truth free cell count.
  void BeginEpisode(const sim::Episode& episode);
  // Appends the episode's current state as a new step without an action.
  void RecordState(const sim::Episode& episode);
  // Sets the action taken from the last recorded state and its outcome
  // (replacing an earlier one); does nothing before the first RecordState().
  void RecordAction(int action, double reward, bool done);

  nlohmann::ordered_json ToJson() const;
  // Writes ToJson() to `path`; false with a message when the file cannot be written.
  bool WriteFile(const std::string& path, std::string* error) const;

 private:
  nlohmann::ordered_json header_;
  std::vector<nlohmann::ordered_json> steps_;
};

struct TraceStep {
  int step = 0;
  Point robot;
  std::vector<Point> node_coords;
  std::vector<int> utility;                 // One per node.
  std::vector<int> guidepost;               // One per node, 0 or 1.
  std::vector<std::vector<int>> neighbors;  // One list per node, nearest first.
  std::vector<Point> frontiers;             // Full resolution.
  int known_free_cells = 0;
  int known_occupied_cells = 0;
  double travel_dist = 0.0;
  std::optional<int> action;         // Empty on the last step ("action": null or absent).
  double reward_after_action = 0.0;  // Meaningful only with an action.
  bool done_after_action = false;    // Meaningful only with an action.
};

struct Trace {
  std::string map;
  Point start;
  int ground_truth_free_cells = 0;
  std::vector<TraceStep> steps;
};

// Parses a trace written by TraceRecorder or the published code. Checks every
// key's presence and type and that the per-node lists have one entry per node;
// the message names the key and step. `out` is replaced only on success.
bool ParseTrace(const nlohmann::ordered_json& json, Trace* out, std::string* error);
bool ReadTrace(const std::string& path, Trace* out, std::string* error);

}  // namespace ariadne::tools

#endif  // ARIADNE_TOOLS_COMMON_TRACE_JSON_H_
