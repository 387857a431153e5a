// One exploration episode in the published setting (../shared/docs/reference-setting.md,
// "Episode, reward, done"): the robot starts on the map's start cell, senses,
// and at every decision moves in a straight line to a neighbouring viewpoint,
// where it senses again.
#ifndef ARIADNE_SIM_EPISODE_H_
#define ARIADNE_SIM_EPISODE_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "ariadne/geometry.h"
#include "ariadne/grid_view.h"
#include "ariadne/observation_builder.h"
#include "ariadne/observation_config.h"
#include "ariadne/sim/ground_truth.h"
#include "ariadne/sim/lidar.h"
#include "ariadne/status.h"

namespace ariadne::sim {

enum class DoneRule : uint8_t {
  kTraining = 0,  // Done when the sum of node utilities is 0.
  // Also done when at most `free_cells_margin` free cells are still unknown,
  // or when no node the robot can reach along the graph has utility > 0: the
  // frontiers left are where no viewpoint can go (the thin free streaks SLAM
  // draws through glass on a robot's map), and no planner could see them.
  kTesting = 1,
};

struct EpisodeConfig {
  ObservationConfig observation;
  LidarConfig lidar;
  DoneRule done_rule = DoneRule::kTesting;
  int free_cells_margin = 250;
  int max_steps = 128;
  // Reward: -distance / distance_scale + frontiers_removed / frontier_scale (+ done_bonus).
  double distance_scale = 64.0;
  double frontier_scale = 50.0;
  double done_bonus = 20.0;
  UpdateMode update_mode = UpdateMode::kIncremental;
};

// The published window (../shared/docs/reference-setting.md, "Maps").
inline constexpr int kPublishedMapWidth = 640;
inline constexpr int kPublishedMapHeight = 480;
// The viewpoint spacing of maps of another size: the published lattice is
// 639 / 29 = 22.0 cells apart along x and 479 / 29 = 16.5 along y, one point
// per 363 cells; a square one every 20 cells has one per 400.
inline constexpr int kLargeMapLatticeSpacing = 20;

// The scale-free observation (the models for maps of any size): on the
// published 640 x 480 window a viewpoint every kLargeMapLatticeSpacing cells,
// coordinates from the robot (over the published 640 cells, utilities over the
// published 50), and the policy's bounded input (planning/key_node_graph.h):
// every node within 240 cells of the robot (12 lattice hops, three lidar
// ranges; at most 645 nodes), outside it one key node per 80-cell square (a
// lidar range) with utility, 1024 nodes in all. A robot's map of another
// size takes it through ObservationConfig::ForMapOfSize().
ObservationConfig ScaleFreeObservation();

// The step limit of an episode on `truth`: the published 128 decisions on a
// 640 x 480 map; on another size one decision per 500 free cells, at least
// 128. A decision moves the robot about one lattice hop, so the decisions an
// exploration needs grow with the free area; the published maps have 40k to
// 108k free cells, and nearest-frontier takes up to 92 decisions there.
int StepLimitForMap(const GroundTruth& truth);

// `base` for `truth`'s map: unchanged for the published size; otherwise the
// observation with a viewpoint every lattice_spacing cells (the published
// setting: every kLargeMapLatticeSpacing; ObservationConfig::WithSpacedLattice)
// and StepLimitForMap()'s limit.
EpisodeConfig EpisodeConfigForMap(const GroundTruth& truth, const EpisodeConfig& base = {});

enum class MoveRule : uint8_t {
  kAlongEdge = 0,       // The target must be in the current node's neighbour list (not itself).
  kAlongClearLine = 1,  // Also accept a node seen along a clear line (replaying foreign traces).
};

struct StepResult {
  double reward = 0.0;
  double distance = 0.0;
  bool done = false;       // By the done rule (the bonus is in the reward).
  bool truncated = false;  // The step limit was reached without done.
  bool off_graph = false;  // kAlongClearLine accepted a target that is not a neighbour.
  int frontiers_removed = 0;
  double sensor_ms = 0.0;
  double observation_ms = 0.0;
};

class Episode {
 public:
  Episode() = default;

  // Starts on `truth`, which must outlive the episode. Buffers are sized on the
  // first Reset and again only when the observation config changes.
  Status Reset(const GroundTruth& truth, const EpisodeConfig& config);

  // Makes this episode a copy of `other`, which must have been Reset()
  // (kInvalidArgument otherwise): the same ground truth (shared, not copied),
  // config, belief, robot, trajectory, counters, done and failed flags and
  // observation; stepping either afterwards leaves the other as it was. For
  // rolling out many actions from one state. Allocates nothing when this
  // episode was Reset() with the same observation config (hence map size)
  // and a max_steps no smaller than other's; otherwise it sizes its buffers
  // first (a builder of another config is made anew).
  Status CopyFrom(const Episode& other);

  // Moves to node `target`, senses, updates the observation. A target that is
  // not allowed changes nothing; if the observation cannot be updated after
  // the move (kCapacityExceeded), the episode is finished and failed().
  Status Step(int target, StepResult* result, MoveRule rule = MoveRule::kAlongEdge);

  // True once Reset() has accepted a ground truth: observation() exists.
  bool started() const { return truth_ != nullptr; }
  const EpisodeConfig& config() const { return config_; }
  const GroundTruth& truth() const { return *truth_; }
  const ObservationBuilder& observation() const { return *builder_; }
  GridView belief() const {
    return {belief_.data(), truth_->width, truth_->height, truth_->width, CellEncoding::kPublished};
  }
  Point robot() const { return progress_.robot; }
  const std::vector<Point>& trajectory() const { return trajectory_; }
  double travel_distance() const { return progress_.travel_distance; }
  int steps() const { return progress_.steps; }
  bool done() const { return progress_.done; }
  bool finished() const {
    return progress_.done || progress_.failed || progress_.steps >= config_.max_steps;
  }
  bool failed() const { return progress_.failed; }
  int known_free_cells() const { return progress_.known_free; }
  int known_occupied_cells() const { return progress_.known_occupied; }
  double explored_ratio() const;
  double last_sensor_ms() const { return progress_.last_sensor_ms; }
  double last_observation_ms() const { return progress_.last_observation_ms; }

 private:
  bool CheckDone();
  bool ReachableNodeHasUtility();
  void SizeFlood(int max_nodes);

  EpisodeConfig config_;
  const GroundTruth* truth_ = nullptr;
  std::unique_ptr<ObservationBuilder> builder_;
  std::vector<uint8_t> belief_;
  std::vector<Point> trajectory_;
  // ReachableNodeHasUtility()'s flood: a queue and a seen flag per node.
  std::vector<int32_t> flood_queue_;
  std::vector<uint8_t> flood_seen_;
  // The episode's scalars, one struct so that CopyFrom() copies them whole
  // and cannot miss a member added later: add it here.
  struct Progress {
    Point robot;
    double travel_distance = 0.0;
    int steps = 0;
    bool done = false;
    bool failed = false;
    int known_free = 0;
    int known_occupied = 0;
    double last_sensor_ms = 0.0;
    double last_observation_ms = 0.0;
  };
  Progress progress_;
};

}  // namespace ariadne::sim

#endif  // ARIADNE_SIM_EPISODE_H_
