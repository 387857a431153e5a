#include "ariadne/policy_graph_planner.h"

#include <new>

#include "ariadne/planning/arena.h"
#include "ariadne/planning/graph_search.h"
#include "ariadne/planning/split_mix64.h"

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

PolicyGraphPlanner::PolicyGraphPlanner() = default;
PolicyGraphPlanner::~PolicyGraphPlanner() { planning::DestroyPlacedGraphSearch(&fallback_); }

size_t PolicyGraphPlanner::RequiredArenaBytes(const Model& model, int max_nodes) {
  if (!model.loaded()) return 0;
  const size_t network = AttentionNetwork::RequiredArenaBytes(model.network(), max_nodes);
  if (network == 0) return 0;
  const size_t search = planning::PlacedGraphSearchBytes(max_nodes, model.network().k);
  if (search == 0) return 0;
  return planning::ArenaBytesFor(
      planning::AlignUp(network) +
      planning::AlignUp(size_t(max_nodes) * kNodeFeatureDim * sizeof(float)) + search);
}

Status PolicyGraphPlanner::Init(const Model& model, int max_nodes, bool greedy, uint64_t seed,
                                std::span<std::byte> arena) {
  ARIADNE_ENSURE(features_ == nullptr, kFailedPrecondition,
                 "PolicyGraphPlanner::Init called twice");
  ARIADNE_ENSURE(model.loaded(), kFailedPrecondition, "model is not loaded");
  const size_t need = RequiredArenaBytes(model, max_nodes);
  ARIADNE_ENSURE(need > 0, kInvalidArgument, "model or max_nodes is invalid");
  planning::ArenaCursor cursor;
  ARIADNE_RETURN_IF_ERROR(planning::AcquireArena(
      need, arena, &owned_arena_, "arena smaller than PolicyGraphPlanner::RequiredArenaBytes()",
      &cursor));
  const size_t network = AttentionNetwork::RequiredArenaBytes(model.network(), max_nodes);
  ARIADNE_RETURN_IF_ERROR(
      policy_.Init(model, NetworkRole::kPolicy, max_nodes, {cursor.Take(network), network}));
  features_ = cursor.Take<float>(size_t(max_nodes) * kNodeFeatureDim);
  ARIADNE_RETURN_IF_ERROR(
      planning::PlaceGraphSearch(cursor, max_nodes, model.network().k, &fallback_));
  arena_used_ = cursor.used();
  max_nodes_ = max_nodes;
  greedy_ = greedy;
  seed_ = rng_state_ = seed;
  return Status::Ok();
}

Status PolicyGraphPlanner::Plan(const ObservationBuilder& observation, PlanResult* result) {
  ARIADNE_ENSURE(features_ != nullptr, kFailedPrecondition,
                 "PolicyGraphPlanner used before Init()");
  ARIADNE_ENSURE(result != nullptr, kInvalidArgument, "result must not be null");
  const int n = observation.node_count();
  ARIADNE_ENSURE(n > 0, kFailedPrecondition, "observation has no graph yet");
  ARIADNE_ENSURE(n <= max_nodes_, kCapacityExceeded, "graph has more nodes than max_nodes");
  ARIADNE_ENSURE(observation.config().k == policy_.config().k, kInvalidArgument,
                 "observation k differs from the model's k");
  ARIADNE_RETURN_IF_ERROR(observation.FillNodeFeatures({features_, size_t(n) * kNodeFeatureDim}));
  GraphInput input;
  input.node_count = n;
  input.features = features_;
  input.neighbors = observation.neighbor_table();
  input.neighbor_counts = observation.neighbor_counts();
  input.neighbor_stride = observation.config().k;
  input.current = observation.current_node();
  ARIADNE_RETURN_IF_ERROR(policy_.Forward(input));
  const int action =
      greedy_
          ? policy_.GreedyAction()
          : policy_.SampleAction(double(planning::NextSplitMix64(&rng_state_) >> 11) * 0x1.0p-53);
  if (action < 0) return PlanMasked(observation, result);
  result->action = action;
  result->node = policy_.action_nodes()[action];
  result->target = observation.node_coords()[result->node];
  result->log_probs = policy_.log_probs();
  result->action_mask = policy_.action_mask();
  result->fallback = false;
  result->exploration = ExplorationState::kExploring;
  if (guard_enabled_) ApplyOscillationGuard(observation, result);
  return Status::Ok();
}

Status PolicyGraphPlanner::PlanMasked(const ObservationBuilder& observation, PlanResult* result) {
  ARIADNE_ENSURE(masked_fallback_, kFailedPrecondition,
                 "every action of the current node is masked");
  PlanResult moved;
  moved.log_probs = policy_.log_probs();
  moved.action_mask = policy_.action_mask();
  ARIADNE_ENSURE(MoveToNearestFrontier(observation, &moved), kFailedPrecondition,
                 "every action of the current node is masked and no frontier is reachable");
  // The oscillation guard keeps one entry per decision, this one included.
  if (guard_enabled_) {
    guard_.Observe(observation.node_coords()[observation.current_node()],
                   observation.total_utility());
  }
  *result = moved;
  return Status::Ok();
}

Status PolicyGraphPlanner::NearestFrontierStep(const ObservationBuilder& observation,
                                               int* next_node, int* target) {
  ARIADNE_ENSURE(fallback_ != nullptr, kFailedPrecondition,
                 "PolicyGraphPlanner used before Init()");
  ARIADNE_ENSURE(next_node != nullptr && target != nullptr, kInvalidArgument,
                 "next_node and target must not be null");
  return planning::NearestFrontierStep(*fallback_, observation, next_node, target);
}

bool PolicyGraphPlanner::MoveToNearestFrontier(const ObservationBuilder& observation,
                                               PlanResult* result) {
  int node = -1, target = -1;
  if (!planning::NearestFrontierStep(*fallback_, observation, &node, &target).ok() || node < 0) {
    return false;
  }
  const auto neighbors = observation.neighbors(observation.current_node());
  for (int a = 0; a < int(neighbors.size()); ++a) {
    if (neighbors[a] != node) continue;
    result->action = a;
    result->node = node;
    result->target = observation.node_coords()[node];
    result->fallback = true;
    return true;
  }
  return false;
}

void PolicyGraphPlanner::ApplyOscillationGuard(const ObservationBuilder& observation,
                                               PlanResult* result) {
  guard_.Observe(observation.node_coords()[observation.current_node()],
                 observation.total_utility());
  if (!guard_.in_fallback() && guard_.ClosesEmptyCycle(result->target)) guard_.EnterFallback();
  // With nothing left to reach, the policy's choice stands.
  if (guard_.in_fallback()) MoveToNearestFrontier(observation, result);
}

Status PolicyGraphPlanner::Plan(const GridView& /*belief*/, const ObservationBuilder& observation,
                                int* next_node) {
  ARIADNE_ENSURE(next_node != nullptr, kInvalidArgument, "next_node must not be null");
  PlanResult result;
  ARIADNE_RETURN_IF_ERROR(Plan(observation, &result));
  *next_node = result.node;
  return Status::Ok();
}

}  // namespace ariadne
