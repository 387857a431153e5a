#include "trainer/ground_truth_graph.h"

#include <algorithm>
#include <utility>

#include "ariadne/cell_values.h"

namespace ariadne::trainer {

bool GroundTruthGraph::Build(const sim::GroundTruth& truth, const ObservationConfig& config,
                             std::string* error) {
  Status s = builder_.Init(config);
  const GridView grid{truth.cells.data(), truth.width, truth.height, truth.width};
  if (s.ok()) s = builder_.Reset(grid, truth.start);
  if (!s.ok()) {
    *error = "the ground-truth graph of " + truth.name + ": " + s.message();
    return false;
  }
  return true;
}

bool GroundTruthGraph::CriticGraph(const sim::Episode& episode, const planning::KeyNodeGraph* view,
                                   GraphRecord* out, std::string* error) const {
  const ObservationBuilder& observed = episode.observation();
  const ObservationConfig& config = builder_.config();
  const int n = builder_.node_count(), k = config.k;
  const Point robot = episode.robot();
  const GridView belief = episode.belief();
  // The policy graph's node i as an observation node.
  auto source = [&](int i) { return view == nullptr ? i : int(view->source_nodes()[size_t(i)]); };
  auto truth_node = [&](int policy_node) {
    return builder_.FindNode(observed.node_coords()[size_t(source(policy_node))]);
  };
  // Every node the policy sees is a viewpoint free in the truth.
  const int policy_nodes = view == nullptr ? observed.node_count() : view->node_count();
  for (int i = 0; i < policy_nodes; ++i) {
    if (truth_node(i) < 0) {
      const Point p = observed.node_coords()[size_t(source(i))];
      *error = "the node at (" + std::to_string(p.x) + ", " + std::to_string(p.y) +
               ") is not in the ground-truth graph";
      return false;
    }
  }
  // Our node order: the truth's, with node 0 and the policy's node 0 swapped.
  const int zero = truth_node(0);
  auto order = [&](int truth_index) {
    return truth_index == zero ? 0 : truth_index == 0 ? zero : truth_index;
  };
  GraphRecord& g = *out;
  g = GraphRecord{};
  g.node_count = n;
  g.features.assign(size_t(n) * kNodeFeatureDim, 0.0f);
  g.neighbors.assign(size_t(n) * k, 0);
  g.counts.assign(size_t(n), 0);
  for (int t = 0; t < n; ++t) {
    const Point p = builder_.node_coords()[size_t(t)];
    float* f = g.features.data() + size_t(order(t)) * kNodeFeatureDim;
    const bool relative = config.robot_relative_coords;
    f[0] = float(p.x - (relative ? robot.x : 0)) / config.coord_scale;
    f[1] = float(p.y - (relative ? robot.y : 0)) / config.coord_scale;
    const int seen = observed.FindNode(p);
    f[2] = seen < 0 ? -1.0f : float(observed.utilities()[size_t(seen)]) / config.utility_scale;
    f[3] = belief.cells[size_t(p.y) * belief.stride + p.x] == kCellFree ? 0.0f : 1.0f;
    const auto list = builder_.neighbors(t);
    int16_t* row = g.neighbors.data() + size_t(order(t)) * k;
    for (size_t j = 0; j < list.size(); ++j) row[j] = int16_t(order(list[j]));
    g.counts[size_t(order(t))] = uint8_t(list.size());
  }
  // The robot's node lists the policy's actions.
  const int current_policy = view == nullptr ? observed.current_node() : view->current();
  std::span<const int32_t> actions;
  if (view == nullptr) {
    actions = observed.neighbors(current_policy);
  } else {
    actions = {view->neighbor_table() + size_t(current_policy) * k,
               size_t(view->neighbor_counts()[current_policy])};
  }
  g.current = order(truth_node(current_policy));
  int16_t* row = g.neighbors.data() + size_t(g.current) * k;
  std::fill(row, row + k, int16_t(0));
  for (size_t a = 0; a < actions.size(); ++a) row[a] = int16_t(order(truth_node(actions[a])));
  g.counts[size_t(g.current)] = uint8_t(actions.size());
  return true;
}

}  // namespace ariadne::trainer
