#include "ariadne/planner.h"

#include <new>

namespace ariadne {
namespace {

constexpr size_t kAlign = 64;

size_t AlignUp(size_t n) { return (n + kAlign - 1) / kAlign * kAlign; }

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
  return AlignUp(builder) + AlignUp(policy) + kAlign;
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
  if (arena.empty()) {
    owned_arena_.reset(new (std::nothrow) std::byte[need]);
    ARIADNE_ENSURE(owned_arena_ != nullptr, kCapacityExceeded,
                   "could not allocate the planner arena");
    arena = {owned_arena_.get(), need};
  }
  ARIADNE_ENSURE(arena.size() >= need, kCapacityExceeded,
                 "arena smaller than Planner::RequiredArenaBytes()");
  const auto base = reinterpret_cast<uintptr_t>(arena.data());
  std::byte* cursor = arena.data() + (AlignUp(base) - base);
  const size_t builder_bytes = ObservationBuilder::RequiredArenaBytes(observation);
  const size_t policy_bytes = PolicyPlanner::RequiredArenaBytes(model, observation.max_nodes);
  ARIADNE_RETURN_IF_ERROR(builder_.Init(observation, {cursor, builder_bytes}));
  cursor += AlignUp(builder_bytes);
  ARIADNE_RETURN_IF_ERROR(policy_.Init(model, observation.max_nodes, config.greedy, config.seed,
                                       {cursor, policy_bytes}));
  cursor += AlignUp(policy_bytes);
  arena_used_ = size_t(cursor - arena.data());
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
