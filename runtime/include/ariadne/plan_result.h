// What a plan says: the next viewpoint with the policy's distribution, or no
// target and why. Planner::Plan() (planner.h) writes it.
#ifndef ARIADNE_PLAN_RESULT_H_
#define ARIADNE_PLAN_RESULT_H_

#include <cstdint>
#include <span>

#include "ariadne/geometry.h"

namespace ariadne {

// Whether exploration goes on, and if not why.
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
  int action = -1;  // Its index in the current node's neighbour list; -1 off the list.
  // The learned policy's k log-probabilities (masked entries about -1e8) and
  // its action mask (1: masked, never chosen by the policy); valid until the
  // next Plan(). Empty for a classical planner, which has no distribution.
  std::span<const float> log_probs;
  std::span<const uint8_t> action_mask;
  // A guard overrode the planner (the oscillation guard, or the fallback of
  // Planner::Plan()): the target is the nearest frontier's next step
  // (log_probs stay the policy's, and may mask `action`).
  bool fallback = false;
  ExplorationState exploration = ExplorationState::kExploring;

  bool done() const {
    return exploration == ExplorationState::kDoneNoFrontiers ||
           exploration == ExplorationState::kDoneNoReachableFrontier;
  }
};

// A plan with no target: node = action = -1, target (-1, -1), no
// log_probs, fallback false, and `state` saying why.
PlanResult NoTarget(ExplorationState state);

}  // namespace ariadne

#endif  // ARIADNE_PLAN_RESULT_H_
