#include "ariadne/planner.h"

#include "ariadne/planning/arena.h"

namespace ariadne {
namespace {

ObservationConfig PlannerObservation(const Model& model, const PlannerConfig& config) {
  ObservationConfig observation = model.observation_config();
  if (config.max_nodes > 0) observation.max_nodes = config.max_nodes;
  return observation;
}

constexpr const char* kGraphFull =
    "viewpoint graph is full: the map needed more than max_nodes nodes; Reset() to go on";

// The result of a Plan() that gives no target.
PlanResult NoTarget(ExplorationState state) {
  PlanResult result;
  result.target = {-1, -1};
  result.exploration = state;
  return result;
}

}  // namespace

Planner::Planner() = default;
Planner::~Planner() = default;

size_t Planner::RequiredArenaBytes(const Model& model, const PlannerConfig& config) {
  if (!model.loaded() || config.max_nodes < 0) return 0;
  const ObservationConfig observation = PlannerObservation(model, config);
  const size_t builder = ObservationBuilder::RequiredArenaBytes(observation);
  const size_t policy = PolicyGraphPlanner::RequiredArenaBytes(model, observation.max_nodes);
  if (builder == 0 || policy == 0) return 0;
  return planning::ArenaBytesFor(planning::AlignUp(builder) + planning::AlignUp(policy));
}

Status Planner::Init(const Model& model, const PlannerConfig& config, std::span<std::byte> arena) {
  ARIADNE_ENSURE(!initialized_, kFailedPrecondition, "Planner::Init called twice");
  ARIADNE_ENSURE(model.loaded(), kFailedPrecondition, "model is not loaded");
  ARIADNE_ENSURE(config.max_nodes >= 0, kInvalidArgument, "max_nodes must be >= 0");
  const ObservationConfig observation = PlannerObservation(model, config);
  // Says which setting is wrong (a max_nodes override past the lattice, say).
  ARIADNE_RETURN_IF_ERROR(observation.Validate());
  ARIADNE_ENSURE(observation.k == model.network().k, kInvalidArgument,
                 "model's observation k differs from its network k");
  const size_t need = RequiredArenaBytes(model, config);
  ARIADNE_ENSURE(need > 0, kInvalidArgument, "model or planner config is invalid");
  planning::ArenaCursor cursor;
  ARIADNE_RETURN_IF_ERROR(planning::AcquireArena(
      need, arena, &owned_arena_, "arena smaller than Planner::RequiredArenaBytes()", &cursor));
  const size_t builder_bytes = ObservationBuilder::RequiredArenaBytes(observation);
  const size_t policy_bytes = PolicyGraphPlanner::RequiredArenaBytes(model, observation.max_nodes);
  ARIADNE_RETURN_IF_ERROR(builder_.Init(observation, {cursor.Take(builder_bytes), builder_bytes}));
  ARIADNE_RETURN_IF_ERROR(policy_.Init(model, observation.max_nodes, config.greedy, config.seed,
                                       {cursor.Take(policy_bytes), policy_bytes}));
  policy_.set_oscillation_guard(config.oscillation_guard);
  policy_.set_masked_fallback(config.deployment_guards);
  deployment_guards_ = config.deployment_guards;
  arena_used_ = cursor.used();
  initialized_ = true;
  return Status::Ok();
}

Status Planner::Reset(const GridView& grid, Point start) {
  ARIADNE_ENSURE(initialized_, kFailedPrecondition, "Planner used before Init()");
  policy_.Reset();
  const Status status = builder_.Reset(grid, start);
  has_episode_ = status.ok();
  graph_full_ = status.code() == StatusCode::kCapacityExceeded;
  return status;
}

Status Planner::Update(const GridView& grid, Point robot, Window changed) {
  ARIADNE_ENSURE(initialized_, kFailedPrecondition, "Planner used before Init()");
  ARIADNE_ENSURE(!graph_full_, kCapacityExceeded, kGraphFull);
  ARIADNE_ENSURE(has_episode_, kFailedPrecondition, "Update called before a successful Reset()");
  const Status status = builder_.Step(grid, robot, changed);
  graph_full_ = status.code() == StatusCode::kCapacityExceeded;
  return status;
}

Status Planner::Plan(PlanResult* result) {
  ARIADNE_ENSURE(result != nullptr, kInvalidArgument, "result must not be null");
  *result = NoTarget(ExplorationState::kStuck);
  ARIADNE_ENSURE(initialized_, kFailedPrecondition, "Planner used before Init()");
  ARIADNE_ENSURE(!graph_full_, kCapacityExceeded, kGraphFull);
  ARIADNE_ENSURE(has_episode_, kFailedPrecondition, "Plan called before a successful Reset()");
  if (deployment_guards_ && builder_.total_utility() == 0) {
    *result = NoTarget(ExplorationState::kDoneNoFrontiers);
    return Status::Ok();
  }
  const int current = builder_.current_node();
  // The list starts with the node itself.
  ARIADNE_ENSURE(builder_.neighbors(current).size() > 1, kFailedPrecondition,
                 "the robot's node has no neighbour: no clear line leads from it to another node");
  int next = -1, target = -1;
  if (deployment_guards_ && builder_.utilities()[current] == 0 &&
      !policy_.NearestFrontierStep(builder_, &next, &target).ok()) {
    *result = NoTarget(ExplorationState::kDoneNoReachableFrontier);
    return Status::Ok();
  }
  const Status status = policy_.Plan(builder_, result);
  if (!status.ok()) *result = NoTarget(ExplorationState::kStuck);
  return status;
}

}  // namespace ariadne
