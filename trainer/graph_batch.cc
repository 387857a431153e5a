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

void GraphBatch::Add(const planning::GraphInput& graph) {
  AddGraph(graph.node_count, graph.features, graph.neighbors, graph.neighbor_counts,
           graph.neighbor_stride, graph.current);
}

void GraphBatch::Add(int node_count, const float* features, const int16_t* neighbors,
                     const uint8_t* counts, int neighbor_stride, int current) {
  AddGraph(node_count, features, neighbors, counts, neighbor_stride, current);
}

void GraphBatch::AddFrom(const GraphBatch& other, int graph) {
  const int first = other.node_offset_[graph], count = other.node_offset_[graph + 1] - first;
  const int shift = total_nodes() - first;
  features_.insert(features_.end(), other.features_.begin() + size_t(first) * input_dim_,
                   other.features_.begin() + size_t(first + count) * input_dim_);
  for (size_t i = size_t(first) * stride_; i < size_t(first + count) * stride_; ++i) {
    neighbors_.push_back(other.neighbors_[i] + shift);
  }
  neighbor_counts_.insert(neighbor_counts_.end(), other.neighbor_counts_.begin() + first,
                          other.neighbor_counts_.begin() + first + count);
  current_.push_back(other.current_[graph] + shift);
  node_offset_.push_back(total_nodes() + count);
}

template <typename Index>
void GraphBatch::AddGraph(int node_count, const float* features, const Index* neighbors,
                          const uint8_t* counts, int neighbor_stride, int current) {
  const int base = total_nodes();
  features_.insert(features_.end(), features, features + size_t(node_count) * input_dim_);
  for (int i = 0; i < node_count; ++i) {
    const Index* list = neighbors + size_t(i) * neighbor_stride;
    const int count = std::min<int>(counts[i], stride_);
    for (int j = 0; j < stride_; ++j) neighbors_.push_back(base + (j < count ? list[j] : list[0]));
    neighbor_counts_.push_back(uint8_t(count));
  }
  current_.push_back(base + current);
  node_offset_.push_back(base + node_count);
}

}  // namespace ariadne::trainer
