// One network's forward and backward passes split over threads by graphs:
// each thread runs a replica of the network (its own activations) on a
// contiguous run of the batch's graphs, and the replicas' gradients are
// summed. Every per-node and per-graph layer is independent across graphs
// (LayerNorm normalises a node, attention stays inside its graph), so the
// split changes nothing but the order of the gradient sums.
//
// Splitting the batch rather than each product keeps every thread busy in
// the attention, normalisation and gathering loops too, which a threaded
// GEMM leaves on one core.
#ifndef ARIADNE_TRAINER_DATA_PARALLEL_NETWORK_H_
#define ARIADNE_TRAINER_DATA_PARALLEL_NETWORK_H_

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "trainer/graph_batch.h"
#include "trainer/trainable_network.h"

namespace ariadne::trainer {

// A batch cut into parts of about equal node counts.
struct SplitBatch {
  std::vector<GraphBatch> parts;
  std::vector<int> first_graph;  // parts.size() + 1 entries: part p holds graphs [first_graph[p],
                                 // first_graph[p + 1]).

  int part_count() const { return int(parts.size()); }
  int graphs() const { return first_graph.empty() ? 0 : first_graph.back(); }
};

// Cuts `batch` into at most `parts` runs of whole graphs (fewer when it has
// fewer graphs), keeping `out`'s memory.
void Split(const GraphBatch& batch, int parts, SplitBatch* out);

class DataParallelNetwork {
 public:
  DataParallelNetwork(const NetworkConfig& config, NetworkRole role);

  // As TrainableNetwork's, over the whole batch (graphs x k outputs), one
  // OpenMP thread a part.
  void Forward(std::span<const float> params, const SplitBatch& batch, std::span<float> out);
  void Backward(std::span<const float> params, const SplitBatch& batch,
                std::span<const float> d_out, std::span<float> grad);

  // graphs x k, from the last Forward(): as TrainableNetwork::mask().
  const std::vector<uint8_t>& mask() const { return mask_; }
  double forward_flops() const { return forward_flops_; }

 private:
  NetworkConfig config_;
  NetworkRole role_;
  std::vector<std::unique_ptr<TrainableNetwork<float>>> replicas_;  // One a part, grown on demand.
  std::vector<std::vector<float>>
      part_grads_;  // Gradients of parts 1.. (part 0 adds into the caller's).
  std::vector<uint8_t> mask_;
  double forward_flops_ = 0.0;
};

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_DATA_PARALLEL_NETWORK_H_
