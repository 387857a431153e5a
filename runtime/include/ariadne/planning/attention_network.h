// The ARiADNE attention networks (Cao et al., ICRA 2023, Sec. IV; the
// published PolicyNet and QNet): a linear embedding of the node features, an
// encoder of pre-norm transformer layers whose attention is restricted to each
// node's neighbour list, a decoder layer whose query is the current node, and
// either a single-head pointer over the current node's neighbours (policy) or
// one Q value per neighbour (critic).
//
// Exact to the published dense masked attention: the masked scores there are
// -1e8, whose softmax weight is exactly 0 in float32, so attending over the
// neighbour list alone gives the same result; node padding likewise changes
// nothing for the real nodes and is not needed here.
//
// Two phases: Init() binds the model's weights (in place) and takes an arena
// sized for `max_nodes`; Forward() never allocates.
#ifndef ARIADNE_PLANNING_ATTENTION_NETWORK_H_
#define ARIADNE_PLANNING_ATTENTION_NETWORK_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "ariadne/model.h"
#include "ariadne/status.h"

namespace ariadne::internal {
struct DenseKernels;
}  // namespace ariadne::internal

namespace ariadne::planning {

// A graph observation as the builder lays it out.
struct GraphInput {
  int node_count = 0;
  // node_count x input_dim features, row-major.
  const float* features = nullptr;
  // node_count x neighbor_stride node indices; row i holds neighbor_counts[i]
  // entries, nearest first, the node itself first.
  const int32_t* neighbors = nullptr;
  const uint8_t* neighbor_counts = nullptr;
  int neighbor_stride = 0;
  int current = 0;  // The robot's node.
};

class AttentionNetwork {
 public:
  AttentionNetwork();
  ~AttentionNetwork();
  AttentionNetwork(const AttentionNetwork&) = delete;
  AttentionNetwork& operator=(const AttentionNetwork&) = delete;

  // The arena of a network of `config` on float32 weights, read in place.
  static size_t RequiredArenaBytes(const NetworkConfig& config, int max_nodes);
  // The arena of the `role` network of `model`: the above, plus float32
  // copies of the model's quantised (int8, bfloat16) tensors, which run on
  // the float32 kernels.
  static size_t RequiredArenaBytes(const Model& model, NetworkRole role, int max_nodes);

  // Binds the `role` weights of `model`, which must outlive the network. With
  // an empty `arena` the network allocates RequiredArenaBytes(model, role,
  // max_nodes) here, once.
  Status Init(const Model& model, NetworkRole role, int max_nodes, std::span<std::byte> arena = {});

  // Runs the network. The current node's neighbour list, padded to k with
  // node 0 as in the published code, gives the k actions; action 0 (the node
  // itself) and every padded or node-0 entry are masked (../shared/docs/reference-setting.md,
  // "Network", quirk). Results stay valid until the next Forward().
  Status Forward(const GraphInput& input);

  // Policy: k log-probabilities; masked entries are about -1e8, as published.
  std::span<const float> log_probs() const { return {outputs_, size_t(config_.k)}; }
  // Critic: k Q values; masked entries are 0.
  std::span<const float> q_values() const { return {outputs_, size_t(config_.k)}; }
  // 1 for the masked actions of the last Forward().
  std::span<const uint8_t> action_mask() const { return {mask_, size_t(config_.k)}; }
  // The node index of each action of the last Forward().
  std::span<const int32_t> action_nodes() const { return {action_nodes_, size_t(config_.k)}; }

  // The best unmasked action (ties to the lower index); -1 if all are masked.
  int GreedyAction() const;
  // Draws an unmasked action from exp(log_probs()) with `uniform` in [0, 1).
  int SampleAction(double uniform) const;

  NetworkRole role() const { return role_; }
  const NetworkConfig& config() const { return config_; }
  size_t arena_used_bytes() const { return arena_used_; }

  // The instruction set of the kernels Init() chose from the CPU's features:
  // "baseline", "avx2" or "avx512" on x86-64, "neon" on aarch64, "native" in
  // a -march=native build, "baseline" elsewhere. Empty before Init().
  const char* kernels() const;
  // Runs on the kernels of `name` instead (benchmarks, or ruling out a
  // vector unit on a robot); after Init(). kInvalidArgument when this build
  // has no such kernels or the CPU cannot run them; the choice is kept then.
  Status UseKernels(const char* name);

 private:
  struct Weights;
  struct Scratch;
  // Forward()'s stages, in the paper's order; ld is the padded column count.
  Status CheckInput(const GraphInput& in) const;
  void Embed(const GraphInput& in, int ld);
  void ProjectHeads(const float* weight, const float* x, float* y, int n, int ld) const;
  void EncoderLayer(const GraphInput& in, int layer, int ld);
  void ProjectNodeMajorInInt8(int layer, int ld);
  void Decode(const GraphInput& in, int ld, const Scratch& x);
  void SelectActions(const GraphInput& in);
  void ProjectDecodedAndCurrent(int row_width, const Scratch& x) const;
  void PolicyHead(int ld, const Scratch& x);
  void CriticHead(int ld, const Scratch& x);
  const internal::DenseKernels* kernels_ = nullptr;
  Weights* weights_ = nullptr;  // In the arena; null until Init() succeeds.
  NetworkConfig config_;
  NetworkRole role_ = NetworkRole::kPolicy;
  int max_nodes_ = 0;
  std::unique_ptr<std::byte[]> owned_arena_;
  size_t arena_used_ = 0;
  float* outputs_ = nullptr;
  uint8_t* mask_ = nullptr;
  int32_t* action_nodes_ = nullptr;
  // Activations, carved from the arena.
  float* h_ = nullptr;        // d x max_nodes: node features between layers.
  float* norm_ = nullptr;     // d x max_nodes: layer-normed features.
  float* q_ = nullptr;        // d x max_nodes: queries, all heads (feature-major).
  float* k_ = nullptr;        // d x max_nodes.
  float* v_ = nullptr;        // d x max_nodes.
  float* q_nodes_ = nullptr;  // max_nodes x d: the same, node-major for the
  float* k_nodes_ = nullptr;  //   neighbour-list attention.
  float* v_nodes_ = nullptr;
  float* heads_nodes_ = nullptr;  // max_nodes x d: attention outputs, all heads.
  float* heads_ = nullptr;        // d x max_nodes: the same, feature-major.
  float* features_ = nullptr;     // input_dim x max_nodes: the input, feature-major.
  float* hidden_ = nullptr;       // feed_forward_dim x max_nodes.
  float* small_ = nullptr;        // Decoder and head scratch.
  // A quantised model's activations for its products: int8 per node (with
  // a scale a node) or bfloat16 pairs, for the widest input; null when no
  // product runs.
  void* packed_ = nullptr;
  float* packed_scales_ = nullptr;
  // The int8 attention projections' input node by node (max_nodes x d
  // bytes) and each node's sum of bytes: the projections then come out
  // node-major. Null when they do not run on int8 products.
  int8_t* node_rows_ = nullptr;
  int32_t* node_sums_ = nullptr;
};

}  // namespace ariadne::planning

#endif  // ARIADNE_PLANNING_ATTENTION_NETWORK_H_
