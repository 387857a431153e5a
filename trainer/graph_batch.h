// A batch of graph observations for the trainer's networks: the nodes of all
// graphs concatenated, neighbour lists rewritten to batch-wide node indices,
// so that every per-node layer runs as one product over the batch (no padding
// to the largest graph).
#ifndef ARIADNE_TRAINER_GRAPH_BATCH_H_
#define ARIADNE_TRAINER_GRAPH_BATCH_H_

#include <cstdint>
#include <vector>

#include "ariadne/planning/attention_network.h"

namespace ariadne::trainer {

class GraphBatch {
 public:
  // Empties the batch (keeping its memory) for lists of `stride` = k entries.
  void Clear(int input_dim, int stride);
  // Appends one graph; its neighbour lists are cut to `stride` entries.
  void Add(const planning::GraphInput& graph);
  // The same from compact storage (node indices as int16, as the replay buffer keeps them).
  void Add(int node_count, const float* features, const int16_t* neighbors,
           const uint8_t* counts, int neighbor_stride, int current);
  // Appends graph `graph` of `other`, which must have this batch's input_dim() and stride().
  void AddFrom(const GraphBatch& other, int graph);

  int graphs() const { return int(current_.size()); }
  int total_nodes() const { return node_offset_.back(); }
  int input_dim() const { return input_dim_; }
  int stride() const { return stride_; }
  // Graph b's nodes are [node_offset()[b], node_offset()[b + 1]).
  const std::vector<int32_t>& node_offset() const { return node_offset_; }
  // total_nodes() x input_dim().
  const std::vector<float>& features() const { return features_; }
  // total_nodes() x stride() batch-wide node indices; row i holds
  // neighbor_counts()[i] of them, the node itself first.
  const std::vector<int32_t>& neighbors() const { return neighbors_; }
  const std::vector<uint8_t>& neighbor_counts() const { return neighbor_counts_; }
  // The robot's node of each graph, batch-wide.
  const std::vector<int32_t>& current() const { return current_; }

 private:
  template <typename Index>
  void AddGraph(int node_count, const float* features, const Index* neighbors,
                const uint8_t* counts, int neighbor_stride, int current);

  int input_dim_ = 4;
  int stride_ = 20;
  std::vector<int32_t> node_offset_{0};
  std::vector<float> features_;
  std::vector<int32_t> neighbors_;
  std::vector<uint8_t> neighbor_counts_;
  std::vector<int32_t> current_;
};

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_GRAPH_BATCH_H_
