// The published ARiADNE policy and critic (../shared/docs/reference-setting.md, "Network";
// the runtime's planning::AttentionNetwork) with exact gradients, over a batch of
// graphs of different sizes.
//
// Parameters live in one flat vector, the tensors in ExpectedTensor() order
// (the runtime's single truth for names and shapes), each row-major in the
// PyTorch layout: the trained vector is the model file's weights as they are,
// and an optimiser sees one contiguous array.
//
// Forward() keeps the activations the backward pass needs; Backward() must
// follow with the same parameters and batch. Workspace grows to the largest
// batch seen and is reused after that.
#ifndef ARIADNE_TRAINER_TRAINABLE_NETWORK_H_
#define ARIADNE_TRAINER_TRAINABLE_NETWORK_H_

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "ariadne/model.h"
#include "trainer/graph_batch.h"

namespace ariadne::trainer {

inline constexpr float kMaskedLogit = -1e8f;  // The published masked_fill value.

// Where each tensor of a network lives in its flat parameter vector.
class ParameterLayout {
 public:
  ParameterLayout(const NetworkConfig& config, NetworkRole role);
  int tensor_count() const { return int(specs_.size()); }
  const TensorSpec& spec(int i) const { return specs_[i]; }
  size_t offset(int i) const { return offsets_[i]; }
  size_t size(int i) const { return offsets_[i + 1] - offsets_[i]; }
  size_t total() const { return offsets_.back(); }

 private:
  std::vector<TensorSpec> specs_;
  std::vector<size_t> offsets_;
};

template <typename T>
class TrainableNetwork {
 public:
  TrainableNetwork(const NetworkConfig& config, NetworkRole role);
  ~TrainableNetwork();
  TrainableNetwork(const TrainableNetwork&) = delete;
  TrainableNetwork& operator=(const TrainableNetwork&) = delete;

  const NetworkConfig& config() const { return config_; }
  NetworkRole role() const { return role_; }
  const ParameterLayout& layout() const { return layout_; }
  size_t parameter_count() const { return layout_.total(); }

  // out: graphs x k. Policy: log-probabilities, masked actions kMaskedLogit
  // (as the runtime); critic: Q values, masked actions 0. The batch's
  // input_dim() may exceed the config's: the network reads the first columns.
  void Forward(std::span<const T> params, const GraphBatch& batch, std::span<T> out);
  // grad += d loss / d params for d_out = d loss / d out (entries of masked
  // actions are ignored). Needs the Forward() just before it.
  void Backward(std::span<const T> params, const GraphBatch& batch, std::span<const T> d_out,
                std::span<T> grad);

  // graphs x k, from the last Forward(): 1 for masked actions (entry 0, the
  // node itself, and every entry padded with or equal to local node 0, the
  // published quirk), and the batch-wide node of each action.
  const std::vector<uint8_t>& mask() const { return mask_; }
  const std::vector<int32_t>& action_nodes() const { return action_nodes_; }
  // Floating-point operations (2 per multiply-add) of the last Forward();
  // Backward() is about twice that.
  double forward_flops() const { return forward_flops_; }

 private:
  struct Offsets;
  struct LayerCache;
  struct Cache;
  // The layer's Q, K and V weights, each as one d x d matrix for every head.
  void PackProjections(const T* p, const Offsets& o, LayerCache& L);
  // x (rows x d) += FF(LN2(x)), the second half of every encoder and decoder layer.
  void FeedForwardForward(const T* p, const Offsets& o, LayerCache& L, int rows, T* x);
  // dx: d loss / d the block's output in, d loss / d its input out.
  void FeedForwardBackward(const T* p, const Offsets& o, LayerCache& L, int rows, T* dx,
                           T* g);
  void EncoderForward(const T* p, const GraphBatch& batch);
  void EncoderBackward(const T* p, const GraphBatch& batch, T* g);
  void DecoderForward(const T* p, const GraphBatch& batch);
  void DecoderBackward(const T* p, const GraphBatch& batch, T* g);
  void HeadForward(const T* p, const GraphBatch& batch, T* out);
  void HeadBackward(const T* p, const GraphBatch& batch, const T* d_out, T* g);

  NetworkConfig config_;
  NetworkRole role_;
  ParameterLayout layout_;
  std::vector<Offsets> encoder_;
  std::vector<Offsets> decoder_;
  size_t embed_weight_, embed_bias_, head_weight_, head_bias_, second_weight_, second_bias_;
  Cache* cache_;
  std::vector<uint8_t> mask_;
  std::vector<int32_t> action_nodes_;
  double forward_flops_ = 0.0;
};

extern template class TrainableNetwork<float>;
extern template class TrainableNetwork<double>;

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_TRAINABLE_NETWORK_H_
