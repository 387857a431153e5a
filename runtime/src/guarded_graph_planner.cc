#include "ariadne/planning/guarded_graph_planner.h"

#include <utility>

#include "ariadne/planning/arena.h"
#include "ariadne/planning/graph_search.h"

namespace ariadne::planning {
namespace {

// The index of `node` in the robot's neighbour list; -1 off the list (a
// planner that moves off the graph).
int ActionOf(const ObservationBuilder& observation, int node) {
  const auto neighbors = observation.neighbors(observation.current_node());
  for (int a = 0; a < int(neighbors.size()); ++a) {
    if (neighbors[a] == node) return a;
  }
  return -1;
}

}  // namespace

GuardedGraphPlanner::GuardedGraphPlanner() = default;
GuardedGraphPlanner::~GuardedGraphPlanner() { DestroyPlaced(&search_); }

size_t GuardedGraphPlanner::RequiredArenaBytes(int max_nodes, int k) {
  return SearchOnlyArenaBytes(max_nodes, k);
}

Status GuardedGraphPlanner::Init(GraphPlanner& planner, int max_nodes, int k, PlanRules rules,
                                 std::span<std::byte> arena) {
  ARIADNE_ENSURE(planner_ == nullptr, kFailedPrecondition,
                 "GuardedGraphPlanner::Init called twice");
  ARIADNE_RETURN_IF_ERROR(InitSearchOnlyArena(
      max_nodes, k, arena, &owned_arena_,
      "arena smaller than GuardedGraphPlanner::RequiredArenaBytes()", &search_));
  planner_ = &planner;
  rules_ = rules;
  guard_.Reset();
  return Status::Ok();
}

Status GuardedGraphPlanner::Init(std::unique_ptr<GraphPlanner> planner, int max_nodes, int k,
                                 PlanRules rules, std::span<std::byte> arena) {
  ARIADNE_ENSURE(planner != nullptr, kInvalidArgument, "planner must not be null");
  ARIADNE_RETURN_IF_ERROR(Init(*planner, max_nodes, k, rules, arena));
  owned_planner_ = std::move(planner);
  return Status::Ok();
}

const char* GuardedGraphPlanner::name() const {
  return planner_ != nullptr ? planner_->name() : "guarded";
}

void GuardedGraphPlanner::Reset() {
  if (planner_ != nullptr) planner_->Reset();
  guard_.Reset();
}

bool GuardedGraphPlanner::MovesAlongGraph() const {
  return planner_ == nullptr || planner_->MovesAlongGraph();
}

std::span<const float> GuardedGraphPlanner::log_probs() const {
  return planner_ != nullptr ? planner_->log_probs() : std::span<const float>();
}

std::span<const uint8_t> GuardedGraphPlanner::action_mask() const {
  return planner_ != nullptr ? planner_->action_mask() : std::span<const uint8_t>();
}

Status GuardedGraphPlanner::Plan(const GridView& belief, const ObservationBuilder& observation,
                                 PlanResult* result) {
  return Decide(belief, observation, /*nearest_frontier_only=*/false, result);
}

Status GuardedGraphPlanner::PlanNearestFrontier(const GridView& belief,
                                                const ObservationBuilder& observation,
                                                PlanResult* result) {
  return Decide(belief, observation, /*nearest_frontier_only=*/true, result);
}

Status GuardedGraphPlanner::Plan(const GridView& belief, const ObservationBuilder& observation,
                                 int* next_node) {
  ARIADNE_ENSURE(next_node != nullptr, kInvalidArgument, "next_node must not be null");
  PlanResult result;
  ARIADNE_RETURN_IF_ERROR(Plan(belief, observation, &result));
  ARIADNE_ENSURE(!result.done(), kFailedPrecondition, "exploration is done: nothing to explore");
  *next_node = result.node;
  return Status::Ok();
}

Status GuardedGraphPlanner::Decide(const GridView& belief, const ObservationBuilder& observation,
                                   bool nearest_frontier_only, PlanResult* result) {
  ARIADNE_ENSURE(result != nullptr, kInvalidArgument, "result must not be null");
  *result = NoTarget(ExplorationState::kStuck);
  ARIADNE_ENSURE(planner_ != nullptr, kFailedPrecondition,
                 "GuardedGraphPlanner used before Init()");
  ARIADNE_ENSURE(observation.node_count() > 0, kFailedPrecondition, "observation has no graph yet");
  if (rules_.deployment_rules && observation.total_utility() == 0) {
    *result = NoTarget(ExplorationState::kDoneNoFrontiers);
    return Status::Ok();
  }
  const int current = observation.current_node();
  // The list starts with the node itself.
  ARIADNE_ENSURE(observation.neighbors(current).size() > 1, kFailedPrecondition,
                 "the robot's node has no neighbour: no clear line leads from it to another node");
  int next = -1, target = -1;
  if (rules_.deployment_rules && observation.utilities()[current] == 0 &&
      !NearestFrontierStep(*search_, observation, &next, &target).ok()) {
    *result = NoTarget(ExplorationState::kDoneNoReachableFrontier);
    return Status::Ok();
  }

  PlanResult planned;
  const Status status =
      nearest_frontier_only ? Status::Ok() : planner_->Plan(belief, observation, &planned.node);
  // The planner has no move (or is not asked): the nearest frontier's, when the rules allow.
  const bool no_move = status.code() == StatusCode::kFailedPrecondition;
  if (!status.ok() && !(no_move && rules_.deployment_rules)) return status;
  if (nearest_frontier_only || no_move) {
    planned.log_probs = planner_->log_probs();
    planned.action_mask = planner_->action_mask();
    ARIADNE_ENSURE(MoveToNearestFrontier(observation, &planned), kFailedPrecondition,
                   nearest_frontier_only
                       ? "no frontier is reachable from the robot's node"
                       : "the planner has no move (every action masked, or nothing to explore) "
                         "and no frontier is reachable");
    // The oscillation guard keeps one entry per decision, this one included.
    if (rules_.oscillation_guard) {
      guard_.Observe(observation.node_coords()[current], observation.total_utility());
    }
    *result = planned;
    return Status::Ok();
  }
  ARIADNE_ENSURE(planned.node >= 0 && planned.node < observation.node_count(), kOutOfRange,
                 "the planner's node is not a node of the graph");
  planned.action = ActionOf(observation, planned.node);
  planned.target = observation.node_coords()[planned.node];
  planned.log_probs = planner_->log_probs();
  planned.action_mask = planner_->action_mask();
  if (rules_.oscillation_guard) ApplyOscillationGuard(observation, &planned);
  *result = planned;
  return Status::Ok();
}

bool GuardedGraphPlanner::MoveToNearestFrontier(const ObservationBuilder& observation,
                                                PlanResult* result) {
  int node = -1, target = -1;
  if (!NearestFrontierStep(*search_, observation, &node, &target).ok() || node < 0) return false;
  const int action = ActionOf(observation, node);
  if (action < 0) return false;
  result->action = action;
  result->node = node;
  result->target = observation.node_coords()[node];
  result->fallback = true;
  return true;
}

void GuardedGraphPlanner::ApplyOscillationGuard(const ObservationBuilder& observation,
                                                PlanResult* result) {
  guard_.Observe(observation.node_coords()[observation.current_node()],
                 observation.total_utility());
  if (!guard_.in_fallback() && guard_.ClosesEmptyCycle(result->target)) guard_.EnterFallback();
  // With nothing left to reach, the planner's choice stands.
  if (guard_.in_fallback()) MoveToNearestFrontier(observation, result);
}

}  // namespace ariadne::planning
