#include "trainer/graph_batch.h"

#include <algorithm>

namespace ariadne::trainer {

void GraphBatch::Clear(int input_dim, int stride) {
  input_dim_ = input_dim;
  stride_ = stride;
  node_offset_.assign(1, 0);
  features_.clear();
  neighbors_.clear();
  neighbor_counts_.clear();
  current_.clear();
}

void GraphBatch::Add(const GraphInput& graph) {
  const int base = total_nodes();
  features_.insert(features_.end(), graph.features,
                   graph.features + size_t(graph.node_count) * input_dim_);
  for (int i = 0; i < graph.node_count; ++i) {
    const int32_t* list = graph.neighbors + size_t(i) * graph.neighbor_stride;
    const int count = std::min<int>(graph.neighbor_counts[i], stride_);
    for (int j = 0; j < stride_; ++j) neighbors_.push_back(base + (j < count ? list[j] : list[0]));
    neighbor_counts_.push_back(uint8_t(count));
  }
  current_.push_back(base + graph.current);
  node_offset_.push_back(base + graph.node_count);
}

}  // namespace ariadne::trainer
