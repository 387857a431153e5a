#include "ariadne/planning/policy_graph_planner.h"

#include "ariadne/planning/arena.h"
#include "ariadne/planning/split_mix64.h"

namespace ariadne::planning {

PolicyGraphPlanner::PolicyGraphPlanner() = default;
PolicyGraphPlanner::~PolicyGraphPlanner() = default;

size_t PolicyGraphPlanner::RequiredArenaBytes(const Model& model, int max_nodes) {
  if (!model.loaded() || max_nodes < 1) return 0;
  return planning::ArenaBytesForParts(
      {AttentionNetwork::RequiredArenaBytes(model.network(), max_nodes),
       uint64_t(max_nodes) * kNodeFeatureDim * sizeof(float)});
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
  features_ = cursor.Take<float>(uint64_t(max_nodes) * kNodeFeatureDim);
  arena_used_ = cursor.used();
  max_nodes_ = max_nodes;
  greedy_ = greedy;
  seed_ = rng_state_ = seed;
  return Status::Ok();
}

Status PolicyGraphPlanner::Plan(const GridView& /*belief*/, const ObservationBuilder& observation,
                                int* next_node) {
  ARIADNE_ENSURE(features_ != nullptr, kFailedPrecondition,
                 "PolicyGraphPlanner used before Init()");
  ARIADNE_ENSURE(next_node != nullptr, kInvalidArgument, "next_node must not be null");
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
  has_distribution_ = true;
  const int action =
      greedy_
          ? policy_.GreedyAction()
          : policy_.SampleAction(double(planning::NextSplitMix64(&rng_state_) >> 11) * 0x1.0p-53);
  ARIADNE_ENSURE(action >= 0, kFailedPrecondition, "every action of the current node is masked");
  *next_node = policy_.action_nodes()[action];
  return Status::Ok();
}

std::span<const float> PolicyGraphPlanner::log_probs() const {
  return has_distribution_ ? policy_.log_probs() : std::span<const float>();
}

std::span<const uint8_t> PolicyGraphPlanner::action_mask() const {
  return has_distribution_ ? policy_.action_mask() : std::span<const uint8_t>();
}

}  // namespace ariadne::planning
