// Picks the next viewpoint with the learned ARiADNE policy (Cao et al., ICRA
// 2023) from an observation someone else keeps, behind the GraphPlanner
// interface as "ariadne", so the simulator and the tools swap it with the
// classical planners. Robots use Planner (planner.h), which owns the
// observation too.
#ifndef ARIADNE_POLICY_GRAPH_PLANNER_H_
#define ARIADNE_POLICY_GRAPH_PLANNER_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "ariadne/attention_network.h"
#include "ariadne/geometry.h"
#include "ariadne/graph_planner.h"
#include "ariadne/model.h"
#include "ariadne/observation_builder.h"
#include "ariadne/oscillation_guard.h"
#include "ariadne/status.h"

namespace ariadne {
namespace planning {
class GraphSearch;
}  // namespace planning

// Whether exploration goes on, and if not why. PolicyGraphPlanner's plans are
// always kExploring; Planner::Plan() (planner.h) reports the others.
enum class ExplorationState : uint8_t {
  kExploring = 0,  // The plan has a target.
  // Done: no node sees a frontier, the total utility is 0 (the published done
  // rule, ../shared/docs/reference-setting.md, "Episode, reward, done").
  kDoneNoFrontiers = 1,
  // Done: nodes see frontiers, but the graph reaches none of them from the
  // robot's node, and the robot's own node sees none.
  kDoneNoReachableFrontier = 2,
  // No target and not done: the call failed, and its status says why.
  kStuck = 3,
};

// A short static message for `state` ("exploring", "done: ..."); never null.
const char* ExplorationStateMessage(ExplorationState state);

struct PlanResult {
  int node = -1;    // Node index of the next viewpoint; -1 when there is none.
  Point target;     // Its coordinates.
  int action = -1;  // Its index in the current node's neighbour list.
  // The policy's k log-probabilities (masked entries about -1e8) and its
  // action mask (1: masked, never chosen by the policy); valid until the next
  // Plan().
  std::span<const float> log_probs;
  std::span<const uint8_t> action_mask;
  // A guard overrode the policy (the oscillation guard, or the masked-action
  // fallback below): the target is the nearest frontier's next step
  // (log_probs stay the policy's, and may mask `action`).
  bool fallback = false;
  ExplorationState exploration = ExplorationState::kExploring;

  bool done() const {
    return exploration == ExplorationState::kDoneNoFrontiers ||
           exploration == ExplorationState::kDoneNoReachableFrontier;
  }
};

class PolicyGraphPlanner final : public GraphPlanner {
 public:
  PolicyGraphPlanner();
  ~PolicyGraphPlanner() override;
  PolicyGraphPlanner(const PolicyGraphPlanner&) = delete;
  PolicyGraphPlanner& operator=(const PolicyGraphPlanner&) = delete;

  static size_t RequiredArenaBytes(const Model& model, int max_nodes);

  // Binds the model's policy for graphs of up to `max_nodes` nodes. Greedy
  // (argmax, as in the paper's tests) or sampled with a generator seeded by
  // `seed`. `model` must outlive the planner. The arena (or the one block
  // allocated here) holds the network, the features and the guard's
  // nearest-frontier search.
  Status Init(const Model& model, int max_nodes, bool greedy, uint64_t seed,
              std::span<std::byte> arena = {});
  const char* name() const override { return "ariadne"; }
  // Restarts the sampling sequence from the seed and the guard's history.
  void Reset() override {
    rng_state_ = seed_;
    guard_.Reset();
  }
  // The oscillation guard (oscillation_guard.h), on by default: a move that
  // closes a cycle with no new information is replaced by the nearest
  // frontier's until the observation changes. Off: the policy's choice alone,
  // as the trainer collects it.
  void set_oscillation_guard(bool on) { guard_enabled_ = on; }
  const OscillationGuard& oscillation_guard() const { return guard_; }
  // The masked-action fallback, off by default (Planner turns it on): when
  // every action is masked (the current node's list holds only itself and
  // node 0, which the published policy masks), Plan() gives the nearest
  // frontier's next step with fallback = true instead of failing. Off: the
  // trainer's and the simulator's behaviour, an error.
  void set_masked_fallback(bool on) { masked_fallback_ = on; }

  // The next viewpoint with its distribution; writes `result` on success
  // only. kFailedPrecondition when every action is masked (and, with the
  // masked-action fallback, no frontier is reachable either).
  Status Plan(const ObservationBuilder& observation, PlanResult* result);
  // The nearest-frontier planner's choice (nearest_frontier_planner.h) on the
  // guards' search: the node with utility > 0 nearest along the graph, never
  // the robot's own, in *target, and the first node on the way in
  // *next_node. kFailedPrecondition when none is reachable. Never allocates.
  Status NearestFrontierStep(const ObservationBuilder& observation, int* next_node, int* target);
  // GraphPlanner: the node of Plan(); the belief is not read (the
  // policy sees only the observation).
  Status Plan(const GridView& belief, const ObservationBuilder& observation,
              int* next_node) override;

  size_t arena_used_bytes() const { return arena_used_; }

 private:
  void ApplyOscillationGuard(const ObservationBuilder& observation, PlanResult* result);
  Status PlanMasked(const ObservationBuilder& observation, PlanResult* result);
  // Points `result` at the nearest frontier's next step with fallback = true;
  // false, leaving it as it was, when there is none.
  bool MoveToNearestFrontier(const ObservationBuilder& observation, PlanResult* result);

  // First, so that it is freed last (the destructor ends fallback_'s life in it).
  std::unique_ptr<std::byte[]> owned_arena_;
  AttentionNetwork policy_;
  OscillationGuard guard_;
  planning::GraphSearch* fallback_ = nullptr;  // Constructed in the arena.
  bool guard_enabled_ = true;
  bool masked_fallback_ = false;
  size_t arena_used_ = 0;
  float* features_ = nullptr;
  int max_nodes_ = 0;
  bool greedy_ = true;
  uint64_t seed_ = 0;
  uint64_t rng_state_ = 0;
};

}  // namespace ariadne

#endif  // ARIADNE_POLICY_GRAPH_PLANNER_H_
