#include "ariadne/planner.h"

#include "ariadne/planning/arena.h"
#include "ariadne/planning/guarded_graph_planner.h"
#include "ariadne/planning/policy_graph_planner.h"

namespace ariadne {
namespace {

ObservationConfig WithCapacity(ObservationConfig observation, const PlannerConfig& config) {
  if (config.max_nodes > 0) observation.max_nodes = config.max_nodes;
  return observation;
}

// The model's observation at the configured map capacity and max_nodes.
Status ModelObservation(const Model& model, const PlannerConfig& config, ObservationConfig* out) {
  ARIADNE_ENSURE(config.max_nodes >= 0, kInvalidArgument, "max_nodes must be >= 0");
  ARIADNE_ENSURE((config.map_width == 0) == (config.map_height == 0) && config.map_width >= 0 &&
                     config.map_height >= 0,
                 kInvalidArgument, "map_width and map_height must both be 0 or both positive");
  const ObservationConfig& own = model.observation_config();
  ObservationConfig sized = own;
  if (config.map_width > 0) {
    ARIADNE_RETURN_IF_ERROR(own.ForMapOfSize(config.map_width, config.map_height, &sized));
  }
  *out = WithCapacity(sized, config);
  return out->Validate();
}

// The builder's and the rules' parts of a Planner's arena.
size_t RulesAndBuilderBytes(const ObservationConfig& observation) {
  if (!observation.Validate().ok()) return 0;
  return planning::ArenaBytesForParts(
      {ObservationBuilder::RequiredArenaBytes(observation),
       planning::PlacedBytes<planning::GuardedGraphPlanner>(),
       planning::GuardedGraphPlanner::RequiredArenaBytes(observation.max_nodes, observation.k)});
}

constexpr const char* kGraphFull =
    "viewpoint graph is full: the map needed more than max_nodes nodes; Reset() to go on";

}  // namespace

Planner::Planner() = default;

Planner::~Planner() {
  planning::DestroyPlaced(&rules_);
  planning::DestroyPlaced(&policy_);
}

size_t Planner::RequiredArenaBytes(const ObservationConfig& observation,
                                   const PlannerConfig& config) {
  if (config.max_nodes < 0) return 0;
  return RulesAndBuilderBytes(WithCapacity(observation, config));
}

size_t Planner::RequiredArenaBytes(const Model& model, const PlannerConfig& config) {
  ObservationConfig observation;
  if (!model.loaded() || !ModelObservation(model, config, &observation).ok()) return 0;
  return planning::ArenaBytesForParts(
      {RulesAndBuilderBytes(observation), planning::PlacedBytes<planning::PolicyGraphPlanner>(),
       planning::PolicyGraphPlanner::RequiredArenaBytes(model, observation.max_nodes)});
}

Status Planner::Init(const Model& model, const PlannerConfig& config, std::span<std::byte> arena) {
  ARIADNE_ENSURE(rules_ == nullptr && policy_ == nullptr, kFailedPrecondition,
                 "Planner::Init called twice");
  ARIADNE_ENSURE(model.loaded(), kFailedPrecondition, "model is not loaded");
  ObservationConfig observation;
  // Says which setting is wrong (a max_nodes override past the lattice, say).
  ARIADNE_RETURN_IF_ERROR(ModelObservation(model, config, &observation));
  ARIADNE_ENSURE(observation.k == model.network().k, kInvalidArgument,
                 "model's observation k differs from its network k");
  const size_t need = RequiredArenaBytes(model, config);
  ARIADNE_ENSURE(need > 0, kInvalidArgument, "model or planner config is invalid");
  planning::ArenaCursor cursor;
  ARIADNE_RETURN_IF_ERROR(planning::AcquireArena(
      need, arena, &owned_arena_, "arena smaller than Planner::RequiredArenaBytes()", &cursor));
  const size_t policy_bytes =
      planning::PolicyGraphPlanner::RequiredArenaBytes(model, observation.max_nodes);
  policy_ = planning::Place<planning::PolicyGraphPlanner>(cursor);
  ARIADNE_RETURN_IF_ERROR(policy_->Init(model, observation.max_nodes, config.greedy, config.seed,
                                        {cursor.Take(policy_bytes), policy_bytes}));
  return InitRules(*policy_, observation, config, cursor);
}

Status Planner::Init(GraphPlanner& planner, const ObservationConfig& observation,
                     const PlannerConfig& config, std::span<std::byte> arena) {
  ARIADNE_ENSURE(rules_ == nullptr && policy_ == nullptr, kFailedPrecondition,
                 "Planner::Init called twice");
  ARIADNE_ENSURE(config.max_nodes >= 0, kInvalidArgument, "max_nodes must be >= 0");
  const ObservationConfig capped = WithCapacity(observation, config);
  ARIADNE_RETURN_IF_ERROR(capped.Validate());
  const size_t need = RulesAndBuilderBytes(capped);
  ARIADNE_ENSURE(need > 0, kInvalidArgument, "observation config is invalid");
  planning::ArenaCursor cursor;
  ARIADNE_RETURN_IF_ERROR(planning::AcquireArena(
      need, arena, &owned_arena_, "arena smaller than Planner::RequiredArenaBytes()", &cursor));
  return InitRules(planner, capped, config, cursor);
}

// The builder and the rules over `planner`, carved at `cursor`.
Status Planner::InitRules(GraphPlanner& planner, const ObservationConfig& observation,
                          const PlannerConfig& config, planning::ArenaCursor& cursor) {
  const size_t builder_bytes = ObservationBuilder::RequiredArenaBytes(observation);
  ARIADNE_RETURN_IF_ERROR(builder_.Init(observation, {cursor.Take(builder_bytes), builder_bytes}));
  const size_t rules_bytes =
      planning::GuardedGraphPlanner::RequiredArenaBytes(observation.max_nodes, observation.k);
  planning::GuardedGraphPlanner* rules = planning::Place<planning::GuardedGraphPlanner>(cursor);
  const Status status = rules->Init(
      planner, observation.max_nodes, observation.k,
      {.deployment_rules = config.deployment_guards, .oscillation_guard = config.oscillation_guard},
      {cursor.Take(rules_bytes), rules_bytes});
  // Set only once all is in place: a failed Init() leaves no half planner.
  if (!status.ok()) {
    planning::DestroyPlaced(&rules);
    return status;
  }
  rules_ = rules;
  arena_used_ = cursor.used();
  return Status::Ok();
}

Status Planner::Reset(const GridView& grid, Point start) {
  ARIADNE_ENSURE(rules_ != nullptr, kFailedPrecondition, "Planner used before Init()");
  rules_->Reset();
  const Status status = builder_.Reset(grid, start);
  has_episode_ = status.ok();
  graph_full_ = status.code() == StatusCode::kCapacityExceeded;
  if (status.ok()) grid_ = grid;
  return status;
}

Status Planner::Update(const GridView& grid, Point robot, Window changed) {
  ARIADNE_ENSURE(rules_ != nullptr, kFailedPrecondition, "Planner used before Init()");
  ARIADNE_ENSURE(!graph_full_, kCapacityExceeded, kGraphFull);
  ARIADNE_ENSURE(has_episode_, kFailedPrecondition, "Update called before a successful Reset()");
  const Status status = builder_.Step(grid, robot, changed);
  graph_full_ = status.code() == StatusCode::kCapacityExceeded;
  if (status.ok()) grid_ = grid;
  return status;
}

Status Planner::CheckPlannable() const {
  ARIADNE_ENSURE(rules_ != nullptr, kFailedPrecondition, "Planner used before Init()");
  ARIADNE_ENSURE(!graph_full_, kCapacityExceeded, kGraphFull);
  ARIADNE_ENSURE(has_episode_, kFailedPrecondition, "Plan called before a successful Reset()");
  return Status::Ok();
}

Status Planner::Plan(PlanResult* result) {
  ARIADNE_ENSURE(result != nullptr, kInvalidArgument, "result must not be null");
  *result = NoTarget(ExplorationState::kStuck);
  ARIADNE_RETURN_IF_ERROR(CheckPlannable());
  return rules_->Plan(grid_, builder_, result);
}

Status Planner::PlanNearestFrontier(PlanResult* result) {
  ARIADNE_ENSURE(result != nullptr, kInvalidArgument, "result must not be null");
  *result = NoTarget(ExplorationState::kStuck);
  ARIADNE_RETURN_IF_ERROR(CheckPlannable());
  return rules_->PlanNearestFrontier(grid_, builder_, result);
}

const char* Planner::planner_name() const {
  return rules_ != nullptr ? rules_->name() : "uninitialised";
}

}  // namespace ariadne
