#include "ariadne/planning/attention_network.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>

#include "ariadne/planning/arena.h"
#include "dense_kernels.h"

namespace ariadne::planning {
namespace {

using internal::GemmOutput;
using internal::kColumnBlock;
using internal::PaddedColumns;
using internal::StridedWeights;

constexpr int kMaxEncoderLayers = 16;
constexpr int kMaxDecoderLayers = 4;
constexpr float kMasked = -1e8f;  // The published masked_fill value.

// Activation sizes, in floats, for `config` and `max_nodes`.
// Float counts, in 64 bits so that a size for a 32-bit target is checked
// rather than wrapped (RequiredArenaBytes says 0 when it does not fit).
struct Sizes {
  uint64_t columns, node_matrix, features, hidden, small;
};

Sizes MakeSizes(const NetworkConfig& c, int max_nodes) {
  Sizes s;
  s.columns = uint64_t(PaddedColumns(max_nodes));
  s.node_matrix = uint64_t(c.embedding_dim) * s.columns;
  s.features = uint64_t(c.input_dim) * s.columns;
  s.hidden = uint64_t(c.feed_forward_dim) * s.columns;
  // Decoder vectors (d each, a dozen of them), the feed-forward hidden vector,
  // attention scores over all nodes and the folded keys per head, and
  // per-action scratch.
  s.small = 16 * uint64_t(c.embedding_dim) + uint64_t(c.feed_forward_dim) +
            uint64_t(c.heads) * (s.columns + uint64_t(c.embedding_dim)) + 4 * uint64_t(c.k);
  return s;
}

// Tensor `index` (ExpectedTensor()'s order) of `role`; empty when missing.
TensorView TensorAt(const Model& model, NetworkRole role, int index) {
  TensorSpec spec;
  if (!ExpectedTensor(model.network(), role, index, &spec).ok()) return {};
  return model.tensor(role, spec.name);
}

// Whether tensor `index` (ExpectedTensor()'s order) of `role` runs on a
// quantised product (int8, or bfloat16 on a CPU with bfloat16 instructions,
// `kernels`): an encoder layer's attention projections (the three together,
// as they share one packed input), attention output or feed-forward
// weight, over whole groups of inputs. The rest of a quantised model, the
// decoder's included (one vector a decision), is widened to float32 at
// Init().
bool RunsOnProducts(const Model& model, NetworkRole role, int index,
                    const internal::DenseKernels& kernels) {
  const NetworkConfig& c = model.network();
  const auto stored = [&](int i, int in) {
    TensorSpec spec;
    if (!ExpectedTensor(c, role, i, &spec).ok()) return false;
    const TensorView t = model.tensor(role, spec.name);
    if (t.raw == nullptr) return false;
    if (t.type == TensorType::kInt8) return in % internal::kDepthGroup == 0;
    return t.type == TensorType::kBFloat16 && kernels.bf16_native && in % 2 == 0;
  };
  const int d = c.embedding_dim;
  for (int l = 0; l < c.encoder_layers; ++l) {
    const auto at = [&](LayerTensor w) { return LayerTensorIndex(c, false, l, w); };
    const int q = at(kLayerWQuery), k = at(kLayerWKey), v = at(kLayerWValue);
    if (index == q || index == k || index == v) {
      const TensorType type = TensorAt(model, role, q).type;
      return stored(q, d) && stored(k, d) && stored(v, d) &&
             TensorAt(model, role, k).type == type && TensorAt(model, role, v).type == type;
    }
    if (index == at(kLayerWOut) || index == at(kLayerFeedForward0Weight)) return stored(index, d);
    if (index == at(kLayerFeedForward2Weight)) return stored(index, c.feed_forward_dim);
  }
  return false;
}

// Whether the encoder's attention projections run on int8 products with the
// weights as the second operand (their channels as QuantiseColumns'
// columns) and the nodes as the first: the products then come out
// node-major, as the attention reads them, and need no transpose. Whole
// column blocks of channels (d a multiple of 16) keep the rows in bounds,
// and weights in [-127, 127] (what the quantiser writes) keep AVX2's
// sign trick exact on that operand; -128, which a file may hold, does not.
bool ProjectsNodeMajorInInt8(const Model& model, NetworkRole role, int index,
                             const internal::DenseKernels& kernels) {
  const NetworkConfig& c = model.network();
  if (c.embedding_dim % kColumnBlock != 0) return false;
  if (!RunsOnProducts(model, role, index, kernels)) return false;
  if (TensorAt(model, role, index).type != TensorType::kInt8) return false;
  for (int l = 0; l < c.encoder_layers; ++l) {
    const int projections[3] = {LayerTensorIndex(c, false, l, kLayerWQuery),
                                LayerTensorIndex(c, false, l, kLayerWKey),
                                LayerTensorIndex(c, false, l, kLayerWValue)};
    if (std::find(std::begin(projections), std::end(projections), index) == std::end(projections)) {
      continue;
    }
    for (const int i : projections) {
      const TensorView t = TensorAt(model, role, i);
      const int8_t* q = static_cast<const int8_t*>(t.raw);
      if (std::find(q, q + t.size(), int8_t(-128)) != q + t.size()) return false;
    }
    return true;
  }
  return false;
}

// The packed activations' buffer: int8 groups or bfloat16 pairs of the
// widest input, for every column.
uint64_t PackedBytes(const NetworkConfig& c, int max_nodes) {
  const int widest = std::max(c.embedding_dim, c.feed_forward_dim);
  const uint64_t columns = uint64_t(PaddedColumns(max_nodes));
  return planning::AlignUp(std::max(uint64_t(internal::PaddedDepth(widest)),
                                    uint64_t(internal::PaddedPairs(widest)) * 2) *
                           columns);
}

// Bytes of what Init() makes of `role`'s quantised tensors, each an arena
// part of its own: float32 copies of the widened ones; for the products
// each int8 weight row's sum, the weights of another layout copied into
// [out][in] rows (the node-major projections': into columns), and the
// packed activations.
uint64_t QuantisedWeightBytes(const Model& model, NetworkRole role, int max_nodes) {
  const NetworkConfig& c = model.network();
  const internal::DenseKernels& kernels = internal::BestDenseKernels();
  uint64_t bytes = 0;
  bool products = false, node_major = false;
  const int count = ExpectedTensorCount(c, role);
  for (int i = 0; i < count; ++i) {
    TensorSpec spec;
    if (!ExpectedTensor(c, role, i, &spec).ok()) return 0;
    const TensorView t = model.tensor(role, spec.name);
    if (ProjectsNodeMajorInInt8(model, role, i, kernels)) {
      bytes += planning::AlignUp(uint64_t(t.size()));  // Channels as columns.
      node_major = true;
    } else if (RunsOnProducts(model, role, i, kernels)) {
      const uint64_t element = t.type == TensorType::kInt8 ? 1 : 2;
      if (t.type == TensorType::kInt8) {
        bytes += planning::AlignUp(uint64_t(OutputChannelCount(spec)) * sizeof(int32_t));
      }
      if (spec.layout != ChannelLayout::kRows) {
        bytes += planning::AlignUp(uint64_t(t.size()) * element);
      }
      products = true;
    } else if (t.raw != nullptr && t.type != TensorType::kFloat32) {
      bytes += planning::AlignUp(uint64_t(t.size()) * sizeof(float));
    }
  }
  const uint64_t columns = uint64_t(PaddedColumns(max_nodes));
  if (products || node_major) {
    bytes += PackedBytes(c, max_nodes) + planning::AlignUp(columns * sizeof(float));
  }
  if (node_major) {
    bytes += planning::AlignUp(columns * uint64_t(c.embedding_dim)) +
             planning::AlignUp(columns * sizeof(int32_t));
  }
  return bytes;
}

// A quantised weight as its product reads it: [out][in] rows of int8 (with
// a scale and a sum a row) or of bfloat16 bits; or, for the node-major
// projections, int8 in QuantiseColumns' layout with the channels as columns
// (scales a channel, no sums).
struct PackedWeight {
  TensorType type = TensorType::kFloat32;  // kFloat32: not on a product.
  const void* w = nullptr;
  const float* scales = nullptr;
  const int32_t* sums = nullptr;
  bool channels_as_columns = false;
};

// Packs x (in x ld) for `type`'s product: int8 per node with its scales,
// or bfloat16 pairs.
void PackInput(const internal::DenseKernels& kernels, TensorType type, const float* x, int in,
               int n, int ld, void* packed, float* packed_scales) {
  if (type == TensorType::kInt8) {
    kernels.quantise_columns(x, in, ld, n, static_cast<int8_t*>(packed), packed_scales);
  } else {
    kernels.pack_columns_bf16(x, in, ld, n, static_cast<uint16_t*>(packed));
  }
}

// y (out x ld) (op)= W x + bias for nodes [0, n) from an input PackInput()
// packed for q's type.
void PackedProduct(const internal::DenseKernels& kernels, const PackedWeight& q, const float* bias,
                   int out, int in, const void* packed, const float* packed_scales, int n, int ld,
                   float* y, GemmOutput mode) {
  if (q.type == TensorType::kInt8) {
    kernels.gemm_s8(static_cast<const int8_t*>(q.w), q.scales, q.sums, bias, out, in,
                    static_cast<const int8_t*>(packed), packed_scales, ld, n, y, ld, mode);
  } else {
    kernels.gemm_bf16(static_cast<const uint16_t*>(q.w), bias, out, in,
                      static_cast<const uint16_t*>(packed), ld, n, y, ld, mode);
  }
}

// y (out x ld) (op)= W x + bias for nodes [0, n): on the product of a
// quantised weight (x packed first), else in float32 with `weight`'s strides.
void Linear(const internal::DenseKernels& kernels, StridedWeights weight, const PackedWeight& q,
            const float* bias, int out, int in, const float* x, int n, int ld, float* y,
            GemmOutput mode, void* packed, float* packed_scales) {
  if (q.w != nullptr) {
    PackInput(kernels, q.type, x, in, n, ld, packed, packed_scales);
    PackedProduct(kernels, q, bias, out, in, packed, packed_scales, n, ld, y, mode);
    return;
  }
  kernels.gemm(weight, bias, out, in, x, ld, n, y, ld, mode);
}

}  // namespace

struct AttentionNetwork::Weights {
  struct Layer {
    const float *w_query, *w_key, *w_value, *w_out;
    const float *norm1_weight, *norm1_bias, *norm2_weight, *norm2_bias;
    const float *ff0_weight, *ff0_bias, *ff2_weight, *ff2_bias;
    // Set (and the float pointers null) on the int8 product; the three
    // projections all or none.
    PackedWeight query_q, key_q, value_q, out_q, ff0_q, ff2_q;
  };
  const float *embed_weight, *embed_bias;
  Layer encoder[kMaxEncoderLayers];
  Layer decoder[kMaxDecoderLayers];
  // Policy: current_embedding (d x 2d) and the pointer; critic: action_embedding (d x 3d)
  // and q_values_layer.
  const float *head_weight, *head_bias;
  const float *pointer_query, *pointer_key;
  const float *q_weight, *q_bias;
};

AttentionNetwork::AttentionNetwork() = default;
AttentionNetwork::~AttentionNetwork() = default;

size_t AttentionNetwork::RequiredArenaBytes(const NetworkConfig& config, int max_nodes) {
  if (!config.Validate().ok() || max_nodes < 1) return 0;
  const Sizes s = MakeSizes(config, max_nodes);
  const uint64_t matrix = s.node_matrix * sizeof(float);
  const uint64_t k = uint64_t(config.k);
  return planning::ArenaBytesForParts({matrix, matrix, matrix, matrix, matrix, matrix, matrix,
                                       matrix, matrix, matrix,  // the ten node matrices
                                       s.features * sizeof(float), s.hidden * sizeof(float),
                                       s.small * sizeof(float),
                                       k * sizeof(float),    // outputs
                                       k,                    // mask
                                       k * sizeof(int32_t),  // action nodes
                                       planning::PlacedBytes<Weights>()});
}

size_t AttentionNetwork::RequiredArenaBytes(const Model& model, NetworkRole role, int max_nodes) {
  if (!model.loaded()) return 0;
  const size_t activations = RequiredArenaBytes(model.network(), max_nodes);
  const uint64_t weights = QuantisedWeightBytes(model, role, max_nodes);
  if (activations == 0 || weights > SIZE_MAX - activations) return 0;
  return activations + size_t(weights);
}

Status AttentionNetwork::Init(const Model& model, NetworkRole role, int max_nodes,
                              std::span<std::byte> arena) {
  ARIADNE_ENSURE(weights_ == nullptr, kFailedPrecondition, "AttentionNetwork::Init called twice");
  ARIADNE_ENSURE(model.loaded(), kFailedPrecondition, "model is not loaded");
  ARIADNE_ENSURE(role == NetworkRole::kPolicy || (role == NetworkRole::kCritic && model.has_critic()),
                 kInvalidArgument, "model has no critic network");
  const NetworkConfig& config = model.network();
  ARIADNE_RETURN_IF_ERROR(config.Validate());
  ARIADNE_ENSURE(config.encoder_layers <= kMaxEncoderLayers, kInvalidArgument,
                 "encoder_layers above what the runtime supports (16)");
  ARIADNE_ENSURE(config.decoder_layers >= 1 && config.decoder_layers <= kMaxDecoderLayers,
                 kInvalidArgument, "decoder_layers must be in [1, 4]");
  ARIADNE_ENSURE(max_nodes >= 1 && max_nodes <= (1 << 20), kInvalidArgument,
                 "max_nodes must be in [1, 2^20]");

  const size_t need = RequiredArenaBytes(model, role, max_nodes);
  planning::ArenaCursor cursor;
  ARIADNE_RETURN_IF_ERROR(
      planning::AcquireArena(need, arena, &owned_arena_,
                             "arena smaller than AttentionNetwork::RequiredArenaBytes()", &cursor));
  const Sizes s = MakeSizes(config, max_nodes);
  float* matrices[10];
  for (float*& m : matrices) m = cursor.Take<float>(s.node_matrix);
  h_ = matrices[0];
  norm_ = matrices[1];
  q_ = matrices[2];
  k_ = matrices[3];
  v_ = matrices[4];
  q_nodes_ = matrices[5];
  k_nodes_ = matrices[6];
  v_nodes_ = matrices[7];
  heads_nodes_ = matrices[8];
  heads_ = matrices[9];
  features_ = cursor.Take<float>(s.features);
  hidden_ = cursor.Take<float>(s.hidden);
  small_ = cursor.Take<float>(s.small);
  outputs_ = cursor.Take<float>(size_t(config.k));
  mask_ = cursor.Take<uint8_t>(size_t(config.k));
  action_nodes_ = cursor.Take<int32_t>(size_t(config.k));
  // Padding columns must hold finite values from the start (see Forward).
  std::memset(h_, 0, cursor.used());
  // The weight table (pointers into the model, bound by name once) is
  // carved last, after the memset, and kept only once every tensor is found.
  Weights* weights = planning::Place<Weights>(cursor);
  bool missing = false;
  // The tensors by their place in ExpectedTensor()'s order (model.h), which
  // holds the names: none is spelled here.
  auto bind = [&](int index) -> const float* {
    TensorSpec spec;
    if (!ExpectedTensor(config, role, index, &spec).ok()) {
      missing = true;
      return nullptr;
    }
    const TensorView t = model.tensor(role, spec.name);
    missing |= t.raw == nullptr;
    if (t.raw == nullptr || t.type == TensorType::kFloat32) return t.data;
    // A quantised tensor runs on the float32 kernels from its values,
    // widened here once.
    float* values = cursor.Take<float>(t.size());
    DequantiseTensor(t, spec, values);
    return values;
  };
  // A weight for a product: int8 or bfloat16 kept as it is in the model
  // (rows of another layout copied into [out][in]), int8 with its rows' sums.
  const internal::DenseKernels& kernels = internal::BestDenseKernels();
  bool any_product = false, node_major_projections = false;
  auto bind_packed = [&](int index, PackedWeight* out) {
    TensorSpec spec;
    if (!ExpectedTensor(config, role, index, &spec).ok()) return false;
    const TensorView t = model.tensor(role, spec.name);
    if (ProjectsNodeMajorInInt8(model, role, index, kernels)) {
      const int channels = int(OutputChannelCount(spec));
      int8_t* columns = cursor.Take<int8_t>(t.size());
      const int8_t* q = static_cast<const int8_t*>(t.raw);
      for (size_t i = 0; i < t.size(); ++i) {
        const int p = int(InputOfElement(spec, i));
        columns[internal::PackedS8Index(p, int(OutputChannel(spec, i)), channels)] = q[i];
      }
      *out = {t.type, columns, t.channel_scales, nullptr, true};
      node_major_projections = true;
      return true;
    }
    if (!RunsOnProducts(model, role, index, kernels)) return false;
    const int64_t rows = OutputChannelCount(spec);
    const size_t in = t.size() / size_t(rows);
    const size_t element = t.type == TensorType::kInt8 ? 1 : 2;
    int32_t* sums = t.type == TensorType::kInt8 ? cursor.Take<int32_t>(size_t(rows)) : nullptr;
    const std::byte* data = static_cast<const std::byte*>(t.raw);
    if (spec.layout != ChannelLayout::kRows) {
      std::byte* copy = cursor.Take<std::byte>(t.size() * element);
      for (size_t i = 0; i < t.size(); ++i) {
        const size_t to = size_t(OutputChannel(spec, i)) * in + size_t(InputOfElement(spec, i));
        std::memcpy(copy + to * element, data + i * element, element);
      }
      data = copy;
    }
    if (sums != nullptr) {
      const int8_t* q = reinterpret_cast<const int8_t*>(data);
      for (int64_t r = 0; r < rows; ++r) {
        int32_t sum = 0;
        for (size_t p = 0; p < in; ++p) sum += q[size_t(r) * in + p];
        sums[r] = sum;
      }
    }
    *out = {t.type, data, t.channel_scales, sums, false};
    any_product = true;
    return true;
  };
  auto bind_layer = [&](bool decoder, int index, Weights::Layer* layer) {
    auto get = [&](LayerTensor tensor) {
      return bind(LayerTensorIndex(config, decoder, index, tensor));
    };
    auto get_product = [&](LayerTensor tensor, PackedWeight* q) -> const float* {
      *q = {};
      const int i = LayerTensorIndex(config, decoder, index, tensor);
      return bind_packed(i, q) ? nullptr : bind(i);
    };
    layer->w_query = get_product(kLayerWQuery, &layer->query_q);
    layer->w_key = get_product(kLayerWKey, &layer->key_q);
    layer->w_value = get_product(kLayerWValue, &layer->value_q);
    layer->w_out = get_product(kLayerWOut, &layer->out_q);
    layer->norm1_weight = get(kLayerNorm1Weight);
    layer->norm1_bias = get(kLayerNorm1Bias);
    layer->ff0_weight = get_product(kLayerFeedForward0Weight, &layer->ff0_q);
    layer->ff0_bias = get(kLayerFeedForward0Bias);
    layer->ff2_weight = get_product(kLayerFeedForward2Weight, &layer->ff2_q);
    layer->ff2_bias = get(kLayerFeedForward2Bias);
    layer->norm2_weight = get(kLayerNorm2Weight);
    layer->norm2_bias = get(kLayerNorm2Bias);
  };
  weights->embed_weight = bind(kEmbeddingWeight);
  weights->embed_bias = bind(kEmbeddingBias);
  for (int l = 0; l < config.encoder_layers; ++l) bind_layer(false, l, &weights->encoder[l]);
  for (int l = 0; l < config.decoder_layers; ++l) bind_layer(true, l, &weights->decoder[l]);
  weights->head_weight = bind(kProjectionWeight);
  weights->head_bias = bind(kProjectionBias);
  if (role == NetworkRole::kPolicy) {
    weights->pointer_query = bind(TailTensorIndex(config, 0));
    weights->pointer_key = bind(TailTensorIndex(config, 1));
  } else {
    weights->q_weight = bind(TailTensorIndex(config, 0));
    weights->q_bias = bind(TailTensorIndex(config, 1));
  }
  // Model::Load checked names and shapes; this guards a model that was not.
  ARIADNE_ENSURE(!missing, kDataLoss, "model lacks a tensor the network needs");
  if (any_product || node_major_projections) {
    packed_ = cursor.Take(PackedBytes(config, max_nodes));
    packed_scales_ = cursor.Take<float>(s.columns);
  }
  if (node_major_projections) {
    node_rows_ = cursor.Take<int8_t>(s.columns * uint64_t(config.embedding_dim));
    node_sums_ = cursor.Take<int32_t>(s.columns);
  }

  arena_used_ = cursor.used();

  config_ = config;
  role_ = role;
  max_nodes_ = max_nodes;
  weights_ = weights;
  kernels_ = &kernels;
  return Status::Ok();
}

const char* AttentionNetwork::kernels() const { return kernels_ != nullptr ? kernels_->name : ""; }

Status AttentionNetwork::UseKernels(const char* name) {
  ARIADNE_ENSURE(weights_ != nullptr, kFailedPrecondition, "AttentionNetwork used before Init()");
  ARIADNE_ENSURE(name != nullptr, kInvalidArgument, "kernel name must not be null");
  const internal::DenseKernels* kernels = internal::FindDenseKernels(name);
  ARIADNE_ENSURE(kernels != nullptr, kInvalidArgument,
                 "no such kernels in this build, or the CPU cannot run them");
  kernels_ = kernels;
  return Status::Ok();
}

// The decoder's and the heads' vectors, carved from small_ in this order.
struct AttentionNetwork::Scratch {
  float* current;    // d: encoder output at the current node.
  float* target;     // d: the decoder's running query feature.
  float* normed;     // d
  float* query;      // d
  float* attended;   // d
  float* decoded;    // d (used by the heads)
  float* base;       // d
  float* pointer_q;  // d
  float* pointer_u;  // d
  float* projected;  // d
  float* mixed;      // d
  float* hidden;     // feed_forward_dim
  float* scores;     // heads x ld
  float* query_keys;  // heads x d
};

Status AttentionNetwork::Forward(const GraphInput& in) {
  ARIADNE_RETURN_IF_ERROR(CheckInput(in));
  const int n = in.node_count;
  const int ld = PaddedColumns(n);
  Embed(in, ld);
  for (int l = 0; l < config_.encoder_layers; ++l) EncoderLayer(in, l, ld);
  const int d = config_.embedding_dim;
  Scratch x;
  x.current = small_;
  x.target = x.current + d;
  x.normed = x.target + d;
  x.query = x.normed + d;
  x.attended = x.query + d;
  x.decoded = x.attended + d;
  x.base = x.decoded + d;
  x.pointer_q = x.base + d;
  x.pointer_u = x.pointer_q + d;
  x.projected = x.pointer_u + d;
  x.mixed = x.projected + d;
  x.hidden = x.mixed + d;
  x.scores = x.hidden + config_.feed_forward_dim;
  x.query_keys = x.scores + size_t(config_.heads) * ld;
  Decode(in, ld, x);
  SelectActions(in);
  if (role_ == NetworkRole::kPolicy) {
    PolicyHead(ld, x);
  } else {
    CriticHead(ld, x);
  }
  return Status::Ok();
}

Status AttentionNetwork::CheckInput(const GraphInput& in) const {
  ARIADNE_ENSURE(weights_ != nullptr, kFailedPrecondition, "AttentionNetwork used before Init()");
  const int n = in.node_count;
  ARIADNE_ENSURE(n >= 1, kInvalidArgument, "graph has no nodes");
  ARIADNE_ENSURE(n <= max_nodes_, kCapacityExceeded, "graph has more nodes than max_nodes");
  ARIADNE_ENSURE(in.features != nullptr && in.neighbors != nullptr && in.neighbor_counts != nullptr,
                 kInvalidArgument, "graph input has a null buffer");
  ARIADNE_ENSURE(in.neighbor_stride >= 1, kInvalidArgument, "neighbor_stride must be >= 1");
  ARIADNE_ENSURE(in.current >= 0 && in.current < n, kOutOfRange,
                 "current node is outside the graph");
  for (int i = 0; i < n; ++i) {
    const int count = in.neighbor_counts[i];
    ARIADNE_ENSURE(count >= 1 && count <= in.neighbor_stride, kInvalidArgument,
                   "a neighbour list is empty or longer than neighbor_stride");
    const int32_t* list = in.neighbors + size_t(i) * in.neighbor_stride;
    for (int j = 0; j < count; ++j) {
      ARIADNE_ENSURE(list[j] >= 0 && list[j] < n, kOutOfRange,
                     "a neighbour index is outside the graph");
    }
  }
  return Status::Ok();
}

// Embedding, feature-major: h[o][i] = sum_p W[o][p] features[i][p] + b[o],
// as a product on the features turned feature-major. Padding columns hold
// the bias alone (their features are zero), so every value stays finite.
void AttentionNetwork::Embed(const GraphInput& in, int ld) {
  const NetworkConfig& c = config_;
  const int n = in.node_count;
  for (int p = 0; p < c.input_dim; ++p) {
    float* row = features_ + size_t(p) * ld;
    for (int i = 0; i < n; ++i) row[i] = in.features[size_t(i) * c.input_dim + p];
    for (int i = n; i < ld; ++i) row[i] = 0.0f;
  }
  kernels_->gemm({weights_->embed_weight, c.input_dim, 1}, weights_->embed_bias, c.embedding_dim,
                 c.input_dim, features_, ld, n, h_, ld, GemmOutput::kStore);
}

// Per-head projections: Wq[h] is d x dh, read as weights[c][p] = Wq[h][p][c].
void AttentionNetwork::ProjectHeads(const float* weight, const float* x, float* y, int n,
                                    int ld) const {
  const int d = config_.embedding_dim;
  const int dh = d / config_.heads;
  for (int h = 0; h < config_.heads; ++h) {
    kernels_->gemm({weight + size_t(h) * d * dh, 1, dh}, nullptr, dh, d, x, ld, n,
                   y + size_t(h) * dh * ld, ld, GemmOutput::kStore);
  }
}

// The three attention projections of norm_ on int8 products, node-major:
// norm_ quantised per node as for any product, its groups of four bytes
// turned node by node (the 32-bit words moved as floats, bits unchanged),
// then each product with the nodes as the weight-side rows, so that it
// writes q_nodes_[node][channel]. Sums and scales are the column product's,
// so are the floats.
void AttentionNetwork::ProjectNodeMajorInInt8(int l, int ld) {
  const Weights::Layer& layer = weights_->encoder[l];
  const int d = config_.embedding_dim;
  const int words = d / internal::kDepthGroup;  // A node's groups of four bytes.
  kernels_->quantise_columns(norm_, d, ld, ld, static_cast<int8_t*>(packed_), packed_scales_);
  kernels_->transpose(static_cast<const float*>(packed_), words, ld, ld,
                      reinterpret_cast<float*>(node_rows_), words);
  for (int c = 0; c < ld; ++c) {
    const int8_t* row = node_rows_ + size_t(c) * d;
    int32_t sum = 0;
    for (int p = 0; p < d; ++p) sum += row[p];
    node_sums_[c] = sum;
  }
  const PackedWeight* weights[3] = {&layer.query_q, &layer.key_q, &layer.value_q};
  float* node_major[3] = {q_nodes_, k_nodes_, v_nodes_};
  for (int i = 0; i < 3; ++i) {
    kernels_->gemm_s8(node_rows_, packed_scales_, node_sums_, nullptr, ld, d,
                      static_cast<const int8_t*>(weights[i]->w), weights[i]->scales, d, d,
                      node_major[i], d, GemmOutput::kStore);
  }
}

// One encoder layer (pre-norm, as published): attention over each node's
// neighbour list, then the feed-forward block, each added to h_.
void AttentionNetwork::EncoderLayer(const GraphInput& in, int l, int ld) {
  const NetworkConfig& c = config_;
  const Weights::Layer& layer = weights_->encoder[l];
  const int n = in.node_count;
  const int d = c.embedding_dim;
  const int dh = d / c.heads;
  const float head_scale = 1.0f / std::sqrt(float(dh));
  kernels_->layer_norm_columns(h_, d, ld, n, layer.norm1_weight, layer.norm1_bias, norm_);
  if (layer.query_q.channels_as_columns) {
    ProjectNodeMajorInInt8(l, ld);
  } else if (layer.query_q.w != nullptr) {
    // One packed input for the three projections (of one type), then node-major.
    PackInput(*kernels_, layer.query_q.type, norm_, d, n, ld, packed_, packed_scales_);
    const PackedWeight* weights[3] = {&layer.query_q, &layer.key_q, &layer.value_q};
    float* feature_major[3] = {q_, k_, v_};
    float* node_major[3] = {q_nodes_, k_nodes_, v_nodes_};
    for (int i = 0; i < 3; ++i) {
      PackedProduct(*kernels_, *weights[i], nullptr, d, d, packed_, packed_scales_, n, ld,
                    feature_major[i], GemmOutput::kStore);
      kernels_->transpose(feature_major[i], d, n, ld, node_major[i], d);
    }
  } else if (dh == 16) {
    // Node-major straight from the projection: the attention reads rows.
    kernels_->project_heads_node_major(layer.w_query, c.heads, d, norm_, ld, n, q_nodes_, d);
    kernels_->project_heads_node_major(layer.w_key, c.heads, d, norm_, ld, n, k_nodes_, d);
    kernels_->project_heads_node_major(layer.w_value, c.heads, d, norm_, ld, n, v_nodes_, d);
  } else {
    ProjectHeads(layer.w_query, norm_, q_, n, ld);
    ProjectHeads(layer.w_key, norm_, k_, n, ld);
    ProjectHeads(layer.w_value, norm_, v_, n, ld);
    kernels_->transpose(q_, d, n, ld, q_nodes_, d);
    kernels_->transpose(k_, d, n, ld, k_nodes_, d);
    kernels_->transpose(v_, d, n, ld, v_nodes_, d);
  }
  // Attention over each node's neighbour list only (the published edge mask).
  for (int i = 0; i < n; ++i) {
    kernels_->neighbour_attention(q_nodes_ + size_t(i) * d, k_nodes_, v_nodes_, d, c.heads,
                                  in.neighbors + size_t(i) * in.neighbor_stride,
                                  in.neighbor_counts[i], head_scale, heads_nodes_ + size_t(i) * d);
  }
  kernels_->transpose(heads_nodes_, n, d, d, heads_, ld);
  // w_out is heads x dh x d: weights[e][p] = w_out[p][e] with p = (head, t).
  Linear(*kernels_, {layer.w_out, 1, d}, layer.out_q, nullptr, d, d, heads_, n, ld, h_,
         GemmOutput::kAccumulate, packed_, packed_scales_);
  kernels_->layer_norm_columns(h_, d, ld, n, layer.norm2_weight, layer.norm2_bias, norm_);
  Linear(*kernels_, {layer.ff0_weight, d, 1}, layer.ff0_q, layer.ff0_bias, c.feed_forward_dim, d,
         norm_, n, ld, hidden_, GemmOutput::kStoreRelu, packed_, packed_scales_);
  Linear(*kernels_, {layer.ff2_weight, c.feed_forward_dim, 1}, layer.ff2_q, layer.ff2_bias, d,
         c.feed_forward_dim, hidden_, n, ld, h_, GemmOutput::kAccumulate, packed_, packed_scales_);
}

namespace {

// y (cols) = x (rows) W for W rows x cols, row-major: rows of W added in
// turn, so the inner loop runs along y.
void VectorTimesMatrix(const float* x, const float* w, int rows, int cols, float* y) {
  for (int c = 0; c < cols; ++c) y[c] = 0.0f;
  for (int r = 0; r < rows; ++r) {
    const float* wr = w + size_t(r) * cols;
    for (int c = 0; c < cols; ++c) y[c] += x[r] * wr[c];
  }
}

void LayerNormVector(const float* x, const float* gamma, const float* beta, int d, float* y) {
  double mean = 0.0;
  for (int e = 0; e < d; ++e) mean += x[e];
  mean /= d;
  double var = 0.0;
  for (int e = 0; e < d; ++e) var += (x[e] - mean) * (x[e] - mean);
  const float inv = float(1.0 / std::sqrt(var / d + 1e-5));
  for (int e = 0; e < d; ++e) y[e] = (x[e] - float(mean)) * inv * gamma[e] + beta[e];
}

}  // namespace

// Decoder: the current node's feature attends to every node; the result in
// x.decoded, the current node's encoder output in x.current. There is one
// query, so the key and value weights fold into it rather than into every
// node: q_h . (Wk_h^T y_j) = (Wk_h q_h) . y_j and
// sum_j p_j Wv_h^T y_j = Wv_h^T (sum_j p_j y_j), heads x d products a node
// instead of the 2 d^2 of projecting its key and value.
void AttentionNetwork::Decode(const GraphInput& in, int ld, const Scratch& x) {
  const NetworkConfig& c = config_;
  const int n = in.node_count;
  const int d = c.embedding_dim;
  const int dh = d / c.heads;
  const float head_scale = 1.0f / std::sqrt(float(dh));
  for (int e = 0; e < d; ++e) x.current[e] = h_[size_t(e) * ld + in.current];
  std::memcpy(x.target, x.current, sizeof(float) * d);
  for (int l = 0; l < c.decoder_layers; ++l) {
    const Weights::Layer& layer = weights_->decoder[l];
    LayerNormVector(x.target, layer.norm1_weight, layer.norm1_bias, d, x.normed);
    kernels_->layer_norm_columns(h_, d, ld, n, layer.norm1_weight, layer.norm1_bias, norm_);
    for (int h = 0; h < c.heads; ++h) {
      float* query = x.query + h * dh;
      VectorTimesMatrix(x.normed, layer.w_query + size_t(h) * d * dh, d, dh, query);
      const float* wk = layer.w_key + size_t(h) * d * dh;
      float* query_key = x.query_keys + size_t(h) * d;
      kernels_->mat_vec(wk, dh, nullptr, d, dh, query, query_key);
      for (int p = 0; p < d; ++p) query_key[p] *= head_scale;
    }
    kernels_->gemm({x.query_keys, d, 1}, nullptr, c.heads, d, norm_, ld, n, x.scores, ld,
                   GemmOutput::kStore);
    for (int h = 0; h < c.heads; ++h) {
      float* s = x.scores + size_t(h) * ld;
      float top = -INFINITY;
      for (int j = 0; j < n; ++j) top = std::max(top, s[j]);
      float sum = 0.0f;
      for (int j = 0; j < n; ++j) sum += (s[j] = std::exp(s[j] - top));
      kernels_->mat_vec(norm_, ld, nullptr, d, n, s, x.mixed);
      for (int p = 0; p < d; ++p) x.mixed[p] /= sum;
      VectorTimesMatrix(x.mixed, layer.w_value + size_t(h) * d * dh, d, dh, x.attended + h * dh);
    }
    VectorTimesMatrix(x.attended, layer.w_out, d, d, x.projected);
    for (int e = 0; e < d; ++e) x.target[e] += x.projected[e];
    LayerNormVector(x.target, layer.norm2_weight, layer.norm2_bias, d, x.normed);
    kernels_->mat_vec(layer.ff0_weight, d, layer.ff0_bias, c.feed_forward_dim, d, x.normed,
                      x.hidden);
    for (int f = 0; f < c.feed_forward_dim; ++f) x.hidden[f] = std::max(x.hidden[f], 0.0f);
    kernels_->mat_vec(layer.ff2_weight, c.feed_forward_dim, layer.ff2_bias, d, c.feed_forward_dim,
                      x.hidden, x.projected);
    for (int e = 0; e < d; ++e) x.target[e] += x.projected[e];
  }
  std::memcpy(x.decoded, x.target, sizeof(float) * d);
}

// Actions: the current node's list padded with node 0 to k; entry 0 and
// every node-0 entry are masked (the published quirk).
void AttentionNetwork::SelectActions(const GraphInput& in) {
  const int32_t* current_list = in.neighbors + size_t(in.current) * in.neighbor_stride;
  const int current_count = std::min<int>(in.neighbor_counts[in.current], config_.k);
  for (int a = 0; a < config_.k; ++a) {
    action_nodes_[a] = a < current_count ? current_list[a] : 0;
    mask_[a] = a == 0 || action_nodes_[a] == 0;
  }
}

// x.base = the head projection's part over [decoded, current]: the whole of
// current_embedding (rows of 2d) or the shared two thirds of
// action_embedding (rows of 3d).
void AttentionNetwork::ProjectDecodedAndCurrent(int row_width, const Scratch& x) const {
  const Weights& w = *weights_;
  const int d = config_.embedding_dim;
  kernels_->mat_vec(w.head_weight, row_width, w.head_bias, d, d, x.decoded, x.base);
  kernels_->mat_vec(w.head_weight + d, row_width, nullptr, d, d, x.current, x.projected);
  for (int o = 0; o < d; ++o) x.base[o] += x.projected[o];
}

// current_embedding([decoded, current]) then the pointer:
// logit_a = clip * tanh((e Wq) . (h_a Wk) / sqrt(d)) = clip * tanh(h_a . (Wk (e Wq)^T) / sqrt(d)),
// then log-softmax over the k actions.
void AttentionNetwork::PolicyHead(int ld, const Scratch& x) {
  const NetworkConfig& c = config_;
  const Weights& w = *weights_;
  const int d = c.embedding_dim;
  ProjectDecodedAndCurrent(2 * d, x);
  VectorTimesMatrix(x.base, w.pointer_query, d, d, x.pointer_q);
  kernels_->mat_vec(w.pointer_key, d, nullptr, d, d, x.pointer_q, x.pointer_u);
  const float norm = 1.0f / std::sqrt(float(d));
  float top = -INFINITY;
  for (int a = 0; a < c.k; ++a) {
    float logit = kMasked;
    if (!mask_[a]) {
      float dot = 0.0f;
      for (int p = 0; p < d; ++p) dot += h_[size_t(p) * ld + action_nodes_[a]] * x.pointer_u[p];
      logit = c.tanh_clip * std::tanh(norm * dot);
    }
    outputs_[a] = logit;
    top = std::max(top, logit);
  }
  double sum = 0.0;
  for (int a = 0; a < c.k; ++a) sum += std::exp(double(outputs_[a]) - top);
  const float log_sum = float(std::log(sum)) + top;
  for (int a = 0; a < c.k; ++a) outputs_[a] -= log_sum;
}

// action_embedding([decoded, current, h_a]) then q_values_layer, with the
// first two thirds of the product shared by every action.
void AttentionNetwork::CriticHead(int ld, const Scratch& x) {
  const NetworkConfig& c = config_;
  const Weights& w = *weights_;
  const int d = c.embedding_dim;
  ProjectDecodedAndCurrent(3 * d, x);
  for (int a = 0; a < c.k; ++a) {
    if (mask_[a]) {
      outputs_[a] = 0.0f;
      continue;
    }
    float q = w.q_bias[0];
    for (int o = 0; o < d; ++o) {
      const float* wo = w.head_weight + size_t(o) * 3 * d + 2 * d;
      float acc = x.base[o];
      for (int p = 0; p < d; ++p) acc += wo[p] * h_[size_t(p) * ld + action_nodes_[a]];
      q += w.q_weight[o] * acc;
    }
    outputs_[a] = q;
  }
}

int AttentionNetwork::GreedyAction() const {
  int best = -1;
  for (int a = 0; a < config_.k; ++a) {
    if (mask_[a]) continue;
    if (best < 0 || outputs_[a] > outputs_[best]) best = a;
  }
  return best;
}

int AttentionNetwork::SampleAction(double uniform) const {
  double total = 0.0;
  for (int a = 0; a < config_.k; ++a) {
    if (!mask_[a]) total += std::exp(double(outputs_[a]));
  }
  double cumulative = 0.0;
  int last = -1;
  for (int a = 0; a < config_.k; ++a) {
    if (mask_[a]) continue;
    cumulative += std::exp(double(outputs_[a])) / total;
    last = a;
    if (uniform < cumulative) return a;
  }
  return last;
}

}  // namespace ariadne::planning
