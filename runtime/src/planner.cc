#include "ariadne/planner.h"

#include "arena.h"

namespace ariadne {
namespace {

ObservationConfig PlannerObservation(const Model& model, const PlannerConfig& config) {
  ObservationConfig observation = model.observation();
  if (config.max_nodes > 0) observation.max_nodes = config.max_nodes;
  return observation;
}

}  // namespace

Planner::Planner() = default;
Planner::~Planner() = default;

size_t Planner::RequiredArenaBytes(const Model& model, const PlannerConfig& config) {
  if (!model.loaded() || config.max_nodes < 0) return 0;
  const ObservationConfig observation = PlannerObservation(model, config);
  const size_t builder = ObservationBuilder::RequiredArenaBytes(observation);
  const size_t policy = PolicyPlanner::RequiredArenaBytes(model, observation.max_nodes);
  if (builder == 0 || policy == 0) return 0;
  return internal::ArenaBytesFor(internal::AlignUp(builder) + internal::AlignUp(policy));
}

Status Planner::Init(const Model& model, const PlannerConfig& config, std::span<std::byte> arena) {
  ARIADNE_ENSURE(!initialized_, kFailedPrecondition, "Planner::Init called twice");
  ARIADNE_ENSURE(model.loaded(), kFailedPrecondition, "model is not loaded");
  ARIADNE_ENSURE(config.max_nodes >= 0, kInvalidArgument, "max_nodes must be >= 0");
  const ObservationConfig observation = PlannerObservation(model, config);
  ARIADNE_ENSURE(observation.k == model.network().k, kInvalidArgument,
                 "model's observation k differs from its network k");
  const size_t need = RequiredArenaBytes(model, config);
  ARIADNE_ENSURE(need > 0, kInvalidArgument, "model or planner config is invalid");
  internal::ArenaCursor cursor;
  ARIADNE_RETURN_IF_ERROR(internal::AcquireArena(
      need, arena, &owned_arena_, "arena smaller than Planner::RequiredArenaBytes()", &cursor));
  const size_t builder_bytes = ObservationBuilder::RequiredArenaBytes(observation);
  const size_t policy_bytes = PolicyPlanner::RequiredArenaBytes(model, observation.max_nodes);
  ARIADNE_RETURN_IF_ERROR(builder_.Init(observation, {cursor.Take(builder_bytes), builder_bytes}));
  ARIADNE_RETURN_IF_ERROR(policy_.Init(model, observation.max_nodes, config.greedy, config.seed,
                                       {cursor.Take(policy_bytes), policy_bytes}));
  policy_.set_oscillation_guard(config.oscillation_guard);
  arena_used_ = cursor.used();
  initialized_ = true;
  return Status::Ok();
}

Status Planner::Reset(const GridView& grid, Point start) {
  ARIADNE_ENSURE(initialized_, kFailedPrecondition, "Planner used before Init()");
  policy_.Reset();
  return builder_.Reset(grid, start);
}

Status Planner::Update(const GridView& grid, Point robot, Window changed) {
  ARIADNE_ENSURE(initialized_, kFailedPrecondition, "Planner used before Init()");
  return builder_.Step(grid, robot, changed);
}

Status Planner::Plan(PlanResult* result) {
  ARIADNE_ENSURE(initialized_, kFailedPrecondition, "Planner used before Init()");
  return policy_.Plan(builder_, result);
}

}  // namespace ariadne
