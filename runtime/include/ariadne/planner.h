// The planner a robot links: owns the observation builder and the deployment
// rules, runs the learned ARiADNE policy (or any GraphPlanner: a classical
// one of ariadne/baselines/ through the same rules), takes the caller's grid
// view and the robot position, and returns the next viewpoint.
//
// Two phases: Init() takes all memory (one arena for builder, planner and
// rules); Reset(), Update() and Plan() never allocate.
//
// Typical cycle:
//   planner.Reset(map, start);               // once per exploration
//   loop: planner.Plan(&plan);               // the next viewpoint
//         if (plan.done()) stop: ExplorationStateMessage(plan.exploration)
//         ... drive to plan.target, update the map ...
//         planner.Update(map, plan.target, changed_window);
//
// Deployment guards: the robot's position is checked at every Reset() and
// Update(); every Plan() leaves a defined result, a target or none (node -1)
// with the reason in plan.exploration; a graph that outgrew max_nodes stops
// the planner with kCapacityExceeded until the next Reset(), and never
// crashes it.
#ifndef ARIADNE_PLANNER_H_
#define ARIADNE_PLANNER_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "ariadne/geometry.h"
#include "ariadne/graph_planner.h"
#include "ariadne/grid_view.h"
#include "ariadne/model.h"
#include "ariadne/observation_builder.h"
#include "ariadne/observation_config.h"
#include "ariadne/plan_result.h"
#include "ariadne/status.h"

namespace ariadne {

namespace planning {
class ArenaCursor;
class GuardedGraphPlanner;
class PolicyGraphPlanner;
}  // namespace planning

struct PlannerConfig {
  // The learned planner's map capacity in cells: the largest grid Update()
  // takes, all memory sized for it at Init(). 0 takes the model's window
  // (map_width x map_height of its observation). A larger one needs a model
  // with a spaced lattice (ObservationConfig::ForMapOfSize()); its
  // viewpoints stay where they are as the map grows inside it.
  int map_width = 0;
  int map_height = 0;
  // Graph capacity; 0 takes the observation's max_nodes (the model's, or
  // every lattice point of the capacity above).
  int max_nodes = 0;
  // The learned policy's action: greedy (argmax, as in the paper's tests) or
  // sampled with a generator seeded by `seed`.
  bool greedy = true;
  uint64_t seed = 1;
  // The oscillation guard (oscillation_guard.h): a move that closes a cycle
  // with no new information becomes the nearest frontier's next step.
  bool oscillation_guard = true;
  // Plan()'s done reports and its fallback when the planner has no move (see
  // Plan()). Off: the planner's choice alone, as in the paper, until the
  // caller stops.
  bool deployment_guards = true;
};

class Planner {
 public:
  Planner();
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  // The learned planner's arena, and that of a Planner over another
  // GraphPlanner (whose own memory is its own); 0 for invalid settings.
  static size_t RequiredArenaBytes(const Model& model, const PlannerConfig& config);
  static size_t RequiredArenaBytes(const ObservationConfig& observation,
                                   const PlannerConfig& config);

  // The learned planner: `model` must be loaded and outlive the planner.
  Status Init(const Model& model, const PlannerConfig& config, std::span<std::byte> arena = {});
  // Any graph planner, Init()ed for graphs of the observation's max_nodes (or
  // config.max_nodes) nodes and its k; it must outlive this Planner.
  // config.greedy and config.seed are the learned planner's and not read.
  Status Init(GraphPlanner& planner, const ObservationConfig& observation,
              const PlannerConfig& config, std::span<std::byte> arena = {});

  // Starts an exploration with the robot at `start`, a free cell of `grid`:
  // kOutOfRange outside the map, kInvalidArgument on an occupied or unknown
  // cell, kCapacityExceeded when the known free lattice points and the start
  // exceed max_nodes. Until a Reset() succeeds, Update() and Plan() fail.
  // The planner keeps the view (not the cells) for Plan(): a planner that
  // reads the belief (a classical one; the learned one does not) reads the
  // cells then, so they must stay valid until the next Plan() returns.
  Status Reset(const GridView& grid, Point start);
  // The robot reached the node at `robot`, which must be a node of the graph
  // (a plan's target) and still a free cell of `grid`; the map changed only
  // inside `changed`. kOutOfRange outside the map, kInvalidArgument on an
  // occupied or unknown cell or off the graph; on these errors nothing has
  // changed and the caller may retry. kCapacityExceeded when the new lattice
  // points would exceed max_nodes: the graph is full, and Update() and Plan()
  // fail so until the next Reset(). The view is kept as Reset()'s is.
  Status Update(const GridView& grid, Point robot, Window changed);
  // The next viewpoint. Every call writes *result: either a target, or none
  // (node = action = -1, target (-1, -1), no log_probs, fallback false) with
  // the reason in result->exploration: kStuck when the status is an error, a
  // done state when it is kOk. In order:
  //   kCapacityExceeded   the graph is full (see Update()). The default
  //                       max_nodes, the model's, holds the whole lattice.
  //   kFailedPrecondition no successful Reset() yet.
  //   kOk, done           kDoneNoFrontiers: no node sees a frontier (*).
  //   kFailedPrecondition the robot's node has no neighbour: no clear line
  //                       leads from it to another node.
  //   kOk, done           kDoneNoReachableFrontier (*).
  //   kOk                 the planner's move (through the oscillation guard).
  //                       When the planner has none (the learned policy with
  //                       every action masked: the node's list holds only
  //                       itself and node 0, which the published policy
  //                       masks; a classical planner that finds nothing): the
  //                       nearest frontier's next step instead, with
  //                       fallback = true (*); kFailedPrecondition when no
  //                       frontier is reachable, or without the guards.
  // (*) PlannerConfig::deployment_guards, on by default; off, these checks
  // are skipped and the planner moves whatever the utility.
  // The rules themselves live in planning/guarded_graph_planner.h.
  Status Plan(PlanResult* result);
  // Plan() with the nearest frontier's next step in place of the planner's
  // move (fallback = true), for a caller that knows the planner's input no
  // longer describes the map; the same checks and done reports.
  Status PlanNearestFrontier(PlanResult* result);

  const ObservationBuilder& observation() const { return builder_; }
  // The name of the planner in use ("ariadne", "nearest", ...).
  const char* planner_name() const;
  size_t arena_used_bytes() const { return arena_used_; }

 private:
  Status InitRules(GraphPlanner& planner, const ObservationConfig& observation,
                   const PlannerConfig& config, planning::ArenaCursor& cursor);
  Status CheckPlannable() const;

  // First, so that it is freed last: builder_, policy_ and rules_ keep objects
  // in it that their destructors still touch.
  std::unique_ptr<std::byte[]> owned_arena_;
  ObservationBuilder builder_;
  planning::PolicyGraphPlanner* policy_ = nullptr;  // The learned Init()'s, placed in the arena.
  planning::GuardedGraphPlanner* rules_ = nullptr;  // Placed in the arena.
  GridView grid_;  // The last Reset()'s or Update()'s view, for Plan().
  size_t arena_used_ = 0;
  bool has_episode_ = false;  // The last Reset() succeeded.
  bool graph_full_ = false;   // A Reset() or Update() since then exceeded max_nodes.
};

}  // namespace ariadne

#endif  // ARIADNE_PLANNER_H_
