// The ARiADNE planner a robot links: owns the observation builder and the
// policy network, takes the caller's grid view and the robot position, and
// returns the next viewpoint with the action distribution.
//
// Two phases: Init() takes all memory (one arena for builder, network and
// feature buffer); Reset(), Update() and Plan() never allocate.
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
#include "ariadne/grid_view.h"
#include "ariadne/model.h"
#include "ariadne/observation_builder.h"
#include "ariadne/policy_graph_planner.h"
#include "ariadne/status.h"

namespace ariadne {

struct PlannerConfig {
  // Graph capacity; 0 takes the model's observation max_nodes.
  int max_nodes = 0;
  // Greedy (argmax, as in the paper's tests) or sampled from the policy.
  bool greedy = true;
  uint64_t seed = 1;  // Sampling only.
  // The oscillation guard (policy_graph_planner.h, oscillation_guard.h).
  bool oscillation_guard = true;
  // Plan()'s done report and masked-action fallback (see Plan()). Off: the
  // policy's choice alone, as in the paper, until the caller stops.
  bool deployment_guards = true;
};

class Planner {
 public:
  Planner();
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  static size_t RequiredArenaBytes(const Model& model, const PlannerConfig& config);

  // `model` must be loaded and outlive the planner.
  Status Init(const Model& model, const PlannerConfig& config, std::span<std::byte> arena = {});

  // Starts an exploration with the robot at `start`, a free cell of `grid`:
  // kOutOfRange outside the map, kInvalidArgument on an occupied or unknown
  // cell, kCapacityExceeded when the known free lattice points and the start
  // exceed max_nodes. Until a Reset() succeeds, Update() and Plan() fail.
  Status Reset(const GridView& grid, Point start);
  // The robot reached the node at `robot`, which must be a node of the graph
  // (a plan's target) and still a free cell of `grid`; the map changed only
  // inside `changed`. kOutOfRange outside the map, kInvalidArgument on an
  // occupied or unknown cell or off the graph; on these errors nothing has
  // changed and the caller may retry. kCapacityExceeded when the new lattice
  // points would exceed max_nodes: the graph is full, and Update() and Plan()
  // fail so until the next Reset().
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
  //   kOk                 the policy's move (through the oscillation guard).
  //                       When every action is masked (the node's list holds
  //                       only itself and node 0, which the published policy
  //                       masks): the nearest frontier's next step instead,
  //                       with fallback = true (*); kFailedPrecondition when
  //                       no frontier is reachable, or without the guards.
  // (*) PlannerConfig::deployment_guards, on by default; off, these checks
  // are skipped and the policy moves whatever the utility.
  Status Plan(PlanResult* result);

  const ObservationBuilder& observation() const { return builder_; }
  size_t arena_used_bytes() const { return arena_used_; }

 private:
  // First, so that it is freed last: builder_ and policy_ keep objects in it
  // (the fallback search) that their destructors still touch.
  std::unique_ptr<std::byte[]> owned_arena_;
  ObservationBuilder builder_;
  PolicyGraphPlanner policy_;
  size_t arena_used_ = 0;
  bool initialized_ = false;
  bool deployment_guards_ = true;
  bool has_episode_ = false;  // The last Reset() succeeded.
  bool graph_full_ = false;   // A Reset() or Update() since then exceeded max_nodes.
};

}  // namespace ariadne

#endif  // ARIADNE_PLANNER_H_
