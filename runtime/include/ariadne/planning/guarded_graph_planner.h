// The robot's rules around any graph planner, in one place. Planner
// (planner.h) plans through them with every rule on; the simulator's
// "ariadne" (planner_registry.h) with the oscillation guard alone, as the
// published setting is evaluated. Each Plan(), in order:
//   done   (deployment rules) no node sees a frontier: kDoneNoFrontiers.
//   error  the robot's node has no neighbour (no clear line leads from it to
//          another node): kFailedPrecondition.
//   done   (deployment rules) the robot's node sees no frontier and the graph
//          reaches none: kDoneNoReachableFrontier.
//   the planner's node. When the planner has none (kFailedPrecondition: the
//          learned policy with every action masked, a classical planner that
//          finds nothing) and the deployment rules are on, the nearest
//          frontier's next step instead, with fallback = true; an error when
//          no frontier is reachable either.
//   the oscillation guard (oscillation_guard.h), when on: a move that closes
//          a cycle with no new information becomes the nearest frontier's
//          next step (fallback = true), until the observation changes.
// For the runtime and the tools built with it; robots use Planner.
#ifndef ARIADNE_PLANNING_GUARDED_GRAPH_PLANNER_H_
#define ARIADNE_PLANNING_GUARDED_GRAPH_PLANNER_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "ariadne/graph_planner.h"
#include "ariadne/grid_view.h"
#include "ariadne/observation_builder.h"
#include "ariadne/plan_result.h"
#include "ariadne/planning/oscillation_guard.h"
#include "ariadne/status.h"

namespace ariadne::planning {

class GraphSearch;

struct PlanRules {
  bool deployment_rules = true;  // The done reports and the fallback above.
  bool oscillation_guard = true;
};

class GuardedGraphPlanner final : public GraphPlanner {
 public:
  GuardedGraphPlanner();
  ~GuardedGraphPlanner() override;
  GuardedGraphPlanner(const GuardedGraphPlanner&) = delete;
  GuardedGraphPlanner& operator=(const GuardedGraphPlanner&) = delete;

  // The arena holds the nearest-frontier search of the rules, for graphs of
  // up to `max_nodes` nodes with `k` neighbours.
  static size_t RequiredArenaBytes(int max_nodes, int k);
  // Plans with `planner`, which must be Init()ed for the same graphs and
  // outlive this one.
  Status Init(GraphPlanner& planner, int max_nodes, int k, PlanRules rules,
              std::span<std::byte> arena = {});
  // The same, owning `planner`.
  Status Init(std::unique_ptr<GraphPlanner> planner, int max_nodes, int k, PlanRules rules,
              std::span<std::byte> arena = {});

  const char* name() const override;
  // A new exploration: the planner's Reset() and the guard's history.
  void Reset() override;

  // The rules above. Every call writes *result: a target, or none (node =
  // action = -1, target (-1, -1), no log_probs, fallback false) with the
  // reason in result->exploration: kStuck when the status is an error, a done
  // state when it is kOk.
  Status Plan(const GridView& belief, const ObservationBuilder& observation, PlanResult* result);
  // The same rules with the nearest frontier's next step in place of the
  // planner's node (fallback = true): for a caller that knows the planner's
  // input no longer describes the map.
  Status PlanNearestFrontier(const GridView& belief, const ObservationBuilder& observation,
                             PlanResult* result);
  // GraphPlanner: the target node of Plan(); kFailedPrecondition when it
  // reports done.
  Status Plan(const GridView& belief, const ObservationBuilder& observation,
              int* next_node) override;
  bool MovesAlongGraph() const override;
  std::span<const float> log_probs() const override;
  std::span<const uint8_t> action_mask() const override;

  const OscillationGuard& oscillation_guard() const { return guard_; }

 private:
  Status Decide(const GridView& belief, const ObservationBuilder& observation,
                bool nearest_frontier_only, PlanResult* result);
  void ApplyOscillationGuard(const ObservationBuilder& observation, PlanResult* result);
  // Points `result` at the nearest frontier's next step with fallback = true;
  // false, leaving it as it was, when there is none.
  bool MoveToNearestFrontier(const ObservationBuilder& observation, PlanResult* result);

  // First, so that it is freed last (the destructor ends search_'s life in it).
  std::unique_ptr<std::byte[]> owned_arena_;
  std::unique_ptr<GraphPlanner> owned_planner_;
  GraphPlanner* planner_ = nullptr;
  GraphSearch* search_ = nullptr;  // Placed in the arena.
  OscillationGuard guard_;
  PlanRules rules_;
};

}  // namespace ariadne::planning

#endif  // ARIADNE_PLANNING_GUARDED_GRAPH_PLANNER_H_
