#include "ariadne/plan_result.h"

namespace ariadne {

const char* ExplorationStateMessage(ExplorationState state) {
  switch (state) {
    case ExplorationState::kExploring:
      return "exploring";
    case ExplorationState::kDoneNoFrontiers:
      return "done: no node sees a frontier (total utility 0)";
    case ExplorationState::kDoneNoReachableFrontier:
      return "done: no frontier is reachable along the graph from the robot";
    case ExplorationState::kStuck:
      return "stuck: no target, the planner's status says why";
  }
  return "unknown exploration state";
}

PlanResult NoTarget(ExplorationState state) {
  PlanResult result;
  result.target = {-1, -1};
  result.exploration = state;
  return result;
}

}  // namespace ariadne
