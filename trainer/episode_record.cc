#include "trainer/episode_record.h"

namespace ariadne::trainer {

GraphRecord GraphRecord::FromObservation(const ObservationBuilder& observation) {
  GraphRecord g;
  const int n = observation.node_count();
  const int k = observation.config().k;
  g.node_count = n;
  g.current = observation.current_node();
  g.features.resize(size_t(n) * kNodeFeatureDim);
  (void)observation.FillNodeFeatures(g.features);
  g.neighbors.assign(size_t(n) * k, 0);
  g.counts.assign(observation.neighbor_counts(), observation.neighbor_counts() + n);
  const int32_t* table = observation.neighbor_table();
  for (size_t i = 0; i < size_t(n) * k; ++i) g.neighbors[i] = int16_t(table[i]);
  return g;
}

GraphRecord GraphRecord::FromView(const planning::KeyNodeGraph& view, int k) {
  GraphRecord g;
  const int n = view.node_count();
  g.node_count = n;
  g.current = view.current();
  g.features.assign(view.features().begin(), view.features().end());
  g.neighbors.assign(size_t(n) * k, 0);
  g.counts.assign(view.neighbor_counts(), view.neighbor_counts() + n);
  const int32_t* table = view.neighbor_table();
  for (size_t i = 0; i < size_t(n) * k; ++i) g.neighbors[i] = int16_t(table[i]);
  return g;
}

}  // namespace ariadne::trainer
