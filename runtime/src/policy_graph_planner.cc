#include "ariadne/planning/policy_graph_planner.h"

#include <algorithm>

#include "ariadne/planning/arena.h"
#include "ariadne/planning/split_mix64.h"

namespace ariadne::planning {

PolicyGraphPlanner::PolicyGraphPlanner() = default;
PolicyGraphPlanner::~PolicyGraphPlanner() { DestroyPlaced(&view_); }

namespace {

// The graph the network sees: the observation's, or with a policy window the
// key-node view of it; `max_nodes` is the observation's capacity.
int NetworkNodes(const Model& model, int max_nodes) {
  const ObservationConfig& o = model.observation_config();
  return o.policy_window > 0 ? std::min(max_nodes, o.max_policy_nodes) : max_nodes;
}

}  // namespace

size_t PolicyGraphPlanner::RequiredArenaBytes(const Model& model, int max_nodes) {
  if (!model.loaded() || max_nodes < 1) return 0;
  const int nodes = NetworkNodes(model, max_nodes);
  const ObservationConfig& o = model.observation_config();
  uint64_t view = kArenaAlign;  // A part of its own even when unused: one carving.
  if (o.policy_window > 0) {
    const size_t graph = KeyNodeGraph::RequiredArenaBytes(o, max_nodes);
    if (graph == 0) return 0;
    view = PlacedBytes<KeyNodeGraph>() + graph;
  }
  return planning::ArenaBytesForParts(
      {AttentionNetwork::RequiredArenaBytes(model, NetworkRole::kPolicy, nodes),
       uint64_t(nodes) * kNodeFeatureDim * sizeof(float), view});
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
  const int nodes = NetworkNodes(model, max_nodes);
  const size_t network = AttentionNetwork::RequiredArenaBytes(model, NetworkRole::kPolicy, nodes);
  ARIADNE_RETURN_IF_ERROR(
      policy_.Init(model, NetworkRole::kPolicy, nodes, {cursor.Take(network), network}));
  features_ = cursor.Take<float>(uint64_t(nodes) * kNodeFeatureDim);
  const ObservationConfig& o = model.observation_config();
  if (o.policy_window > 0) {
    view_ = Place<KeyNodeGraph>(cursor);
    const size_t graph = KeyNodeGraph::RequiredArenaBytes(o, max_nodes);
    ARIADNE_RETURN_IF_ERROR(view_->Init(o, max_nodes, {cursor.Take(graph), graph}));
  } else {
    cursor.Take(kArenaAlign);
  }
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
  GraphInput input;
  input.neighbor_stride = observation.config().k;
  if (view_ != nullptr) {
    ARIADNE_RETURN_IF_ERROR(view_->Build(observation));
    input.node_count = view_->node_count();
    input.features = view_->features().data();
    input.neighbors = view_->neighbor_table();
    input.neighbor_counts = view_->neighbor_counts();
    input.current = view_->current();
  } else {
    ARIADNE_RETURN_IF_ERROR(observation.FillNodeFeatures({features_, size_t(n) * kNodeFeatureDim}));
    input.node_count = n;
    input.features = features_;
    input.neighbors = observation.neighbor_table();
    input.neighbor_counts = observation.neighbor_counts();
    input.current = observation.current_node();
  }
  ARIADNE_RETURN_IF_ERROR(policy_.Forward(input));
  has_distribution_ = true;
  const int action =
      greedy_
          ? policy_.GreedyAction()
          : policy_.SampleAction(double(planning::NextSplitMix64(&rng_state_) >> 11) * 0x1.0p-53);
  ARIADNE_ENSURE(action >= 0, kFailedPrecondition, "every action of the current node is masked");
  const int chosen = policy_.action_nodes()[action];
  *next_node = view_ != nullptr ? view_->source_nodes()[chosen] : chosen;
  return Status::Ok();
}

std::span<const float> PolicyGraphPlanner::log_probs() const {
  return has_distribution_ ? policy_.log_probs() : std::span<const float>();
}

std::span<const uint8_t> PolicyGraphPlanner::action_mask() const {
  return has_distribution_ ? policy_.action_mask() : std::span<const uint8_t>();
}

}  // namespace ariadne::planning
