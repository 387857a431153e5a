#include "trainer/data_parallel_network.h"

#include <algorithm>

#include <omp.h>

namespace ariadne::trainer {

void Split(const GraphBatch& batch, int parts, SplitBatch* out) {
  const int graphs = batch.graphs();
  parts = std::max(1, std::min(parts, graphs));
  out->parts.resize(parts);
  out->first_graph.assign(1, 0);
  const std::vector<int32_t>& offset = batch.node_offset();
  int b = 0;
  for (int p = 0; p < parts; ++p) {
    GraphBatch& part = out->parts[p];
    part.Clear(batch.input_dim(), batch.stride());
    // Part p ends at the first graph that reaches its share of the nodes,
    // leaving at least one graph for every later part.
    const int64_t share = int64_t(batch.total_nodes()) * (p + 1) / parts;
    const int last = graphs - (parts - 1 - p);
    do {
      part.AddFrom(batch, b++);
    } while (b < last && offset[b] < share);
    if (p == parts - 1) {
      while (b < graphs) part.AddFrom(batch, b++);
    }
    out->first_graph.push_back(b);
  }
}

DataParallelNetwork::DataParallelNetwork(const NetworkConfig& config, NetworkRole role)
    : config_(config), role_(role) {}

void DataParallelNetwork::Forward(std::span<const float> params, const SplitBatch& batch,
                                  std::span<float> out) {
  const int parts = batch.part_count(), k = config_.k;
  while (int(replicas_.size()) < parts) {
    replicas_.push_back(std::make_unique<TrainableNetwork<float>>(config_, role_));
  }
#pragma omp parallel for num_threads(parts) schedule(static, 1) if (parts > 1)
  for (int p = 0; p < parts; ++p) {
    const size_t first = size_t(batch.first_graph[p]) * k;
    const size_t count = size_t(batch.first_graph[p + 1]) * k - first;
    replicas_[p]->Forward(params, batch.parts[p], out.subspan(first, count));
  }
  mask_.clear();
  forward_flops_ = 0.0;
  for (int p = 0; p < parts; ++p) {
    const std::vector<uint8_t>& part_mask = replicas_[p]->mask();
    mask_.insert(mask_.end(), part_mask.begin(), part_mask.end());
    forward_flops_ += replicas_[p]->forward_flops();
  }
}

void DataParallelNetwork::Backward(std::span<const float> params, const SplitBatch& batch,
                                   std::span<const float> d_out, std::span<float> grad) {
  const int parts = batch.part_count(), k = config_.k;
  if (int(part_grads_.size()) < parts) part_grads_.resize(parts);
#pragma omp parallel for num_threads(parts) schedule(static, 1) if (parts > 1)
  for (int p = 0; p < parts; ++p) {
    const size_t first = size_t(batch.first_graph[p]) * k;
    const size_t count = size_t(batch.first_graph[p + 1]) * k - first;
    std::span<float> g = grad;
    if (p > 0) {
      part_grads_[p].assign(grad.size(), 0.0f);
      g = part_grads_[p];
    }
    replicas_[p]->Backward(params, batch.parts[p], d_out.subspan(first, count), g);
  }
  for (int p = 1; p < parts; ++p) {
    const float* part = part_grads_[p].data();
    for (size_t i = 0; i < grad.size(); ++i) grad[i] += part[i];
  }
}

}  // namespace ariadne::trainer
