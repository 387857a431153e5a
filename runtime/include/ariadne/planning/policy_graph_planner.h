// The learned ARiADNE policy (Cao et al., ICRA 2023) behind the GraphPlanner
// interface as "ariadne": the observation's node features, the forward pass
// and the action, nothing else. The simulator and the tools swap it with the
// classical planners; a robot runs it through Planner (planner.h), which
// adds the deployment rules.
#ifndef ARIADNE_PLANNING_POLICY_GRAPH_PLANNER_H_
#define ARIADNE_PLANNING_POLICY_GRAPH_PLANNER_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "ariadne/graph_planner.h"
#include "ariadne/model.h"
#include "ariadne/observation_builder.h"
#include "ariadne/planning/attention_network.h"
#include "ariadne/planning/key_node_graph.h"
#include "ariadne/status.h"

namespace ariadne::planning {

class PolicyGraphPlanner final : public GraphPlanner {
 public:
  PolicyGraphPlanner();
  ~PolicyGraphPlanner() override;
  PolicyGraphPlanner(const PolicyGraphPlanner&) = delete;
  PolicyGraphPlanner& operator=(const PolicyGraphPlanner&) = delete;

  static size_t RequiredArenaBytes(const Model& model, int max_nodes);

  // Binds the model's policy for graphs of up to `max_nodes` nodes; a model
  // with a policy window (ObservationConfig::policy_window) sees its
  // KeyNodeGraph of them, at most max_policy_nodes. Greedy
  // (argmax, as in the paper's tests) or sampled with a generator seeded by
  // `seed`. `model` must outlive the planner. The arena (or the one block
  // allocated here) holds the network and the features.
  Status Init(const Model& model, int max_nodes, bool greedy, uint64_t seed,
              std::span<std::byte> arena = {});
  const char* name() const override { return "ariadne"; }
  // Restarts the sampling sequence from the seed.
  void Reset() override { rng_state_ = seed_; }

  // The policy's node: the greedy or sampled action of the current node's
  // neighbour list. The belief is not read (the policy sees only the
  // observation). kFailedPrecondition when every action is masked (the list
  // holds only the node itself and node 0, which the published policy masks).
  Status Plan(const GridView& belief, const ObservationBuilder& observation,
              int* next_node) override;
  std::span<const float> log_probs() const override;
  std::span<const uint8_t> action_mask() const override;

  size_t arena_used_bytes() const { return arena_used_; }

 private:
  // First, so that it is freed last.
  std::unique_ptr<std::byte[]> owned_arena_;
  AttentionNetwork policy_;
  KeyNodeGraph* view_ = nullptr;  // In the arena; with a policy window only.
  size_t arena_used_ = 0;
  float* features_ = nullptr;
  int max_nodes_ = 0;
  bool greedy_ = true;
  bool has_distribution_ = false;  // A Plan() since Init() ran the network.
  uint64_t seed_ = 0;
  uint64_t rng_state_ = 0;
};

}  // namespace ariadne::planning

#endif  // ARIADNE_PLANNING_POLICY_GRAPH_PLANNER_H_
