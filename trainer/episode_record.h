// What collection hands to learning: finished episodes, each state a compact
// copy of the observation the policy saw. The narrow boundary between the two
// (episodes in, weights out), so that collection can run elsewhere.
#ifndef ARIADNE_TRAINER_EPISODE_RECORD_H_
#define ARIADNE_TRAINER_EPISODE_RECORD_H_

#include <cstdint>
#include <string>
#include <vector>

#include "ariadne/observation_builder.h"
#include "ariadne/planning/key_node_graph.h"

namespace ariadne::trainer {

// One observation: node features, neighbour lists (k-strided, int16 node
// indices) and the robot's node.
struct GraphRecord {
  int node_count = 0;
  int current = 0;
  std::vector<float> features;     // node_count x kNodeFeatureDim.
  std::vector<int16_t> neighbors;  // node_count x k.
  std::vector<uint8_t> counts;     // node_count.
  // node_count x kPrivilegedFeatureDim ground-truth features for the critic
  // (privileged_features.h) when collected with them; else empty.
  std::vector<float> privileged;

  // Copies the observation's graph (k = its config's k). Graphs are at most
  // 32767 nodes, far above any observation's capacity.
  static GraphRecord FromObservation(const ObservationBuilder& observation);
  // Copies a policy window's view of it (planning/key_node_graph.h), the
  // graph the policy of that setting sees.
  static GraphRecord FromView(const planning::KeyNodeGraph& view, int k);
};

struct StepRecord {
  int action = 0;      // Index in the current node's neighbour list, in [1, k).
  float reward = 0.0f;
  bool done = false;   // Terminal: the done rule fired (not a step-limit cut).
  // What the critics regress onto in place of the bootstrapped target: k
  // values (a rollout's return, an expert's return-to-go; NaN where none), or
  // empty for none.
  std::vector<float> critic_target;
  // What label imitation moves the policy towards: k scores whose soft argmax
  // is the target distribution (NaN: an action left out), or empty for none.
  std::vector<float> policy_target;
};

struct EpisodeRecord {
  std::string map;
  std::vector<GraphRecord> states;  // steps.size() + 1.
  // With the ground-truth critic, each state's graph on the true map
  // (ground_truth_graph.h), as many as states; else empty.
  std::vector<GraphRecord> critic_states;
  std::vector<StepRecord> steps;
  double length = 0.0;              // Trajectory length in cells.
  double episode_return = 0.0;
  bool done = false;
  uint64_t weights_version = 0;     // The policy weights that acted.
};

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_EPISODE_RECORD_H_
