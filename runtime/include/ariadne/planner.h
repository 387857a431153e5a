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
//         ... drive to plan.target, update the map ...
//         planner.Update(map, plan.target, changed_window);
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
#include "ariadne/policy_planner.h"
#include "ariadne/status.h"

namespace ariadne {

struct PlannerConfig {
  // Graph capacity; 0 takes the model's observation max_nodes.
  int max_nodes = 0;
  // Greedy (argmax, as in the paper's tests) or sampled from the policy.
  bool greedy = true;
  uint64_t seed = 1;  // Sampling only.
  // The oscillation guard (policy_planner.h, oscillation_guard.h).
  bool oscillation_guard = true;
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

  Status Reset(const GridView& grid, Point start);
  // The robot reached the node at `robot`; the map changed inside `changed`.
  Status Update(const GridView& grid, Point robot, Window changed);
  // kFailedPrecondition when no action is available (all masked).
  Status Plan(PlanResult* result);

  const ObservationBuilder& observation() const { return builder_; }
  const AttentionNetwork& policy() const { return policy_.policy(); }
  size_t arena_used_bytes() const { return arena_used_; }

 private:
  ObservationBuilder builder_;
  PolicyPlanner policy_;
  std::unique_ptr<std::byte[]> owned_arena_;
  size_t arena_used_ = 0;
  bool initialized_ = false;
};

}  // namespace ariadne

#endif  // ARIADNE_PLANNER_H_
