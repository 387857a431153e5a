#include "trainer/trainable_network.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>

#include "trainer/layers.h"

namespace ariadne::trainer {
namespace {

// Batches smaller than this run their per-graph loops on one thread: the
// threads' start costs more than the work.
constexpr int kParallelNodes = 2048;

// Grows `v` to at least `n` values and returns its data. The old values are
// not kept, and it grows with headroom, so that batches of varying size stop
// reallocating soon (fresh memory page-faults expensively).
template <typename T>
T* Grow(std::vector<T>& v, size_t n) {
  if (v.size() < n) {
    v.clear();
    v.resize(n + n / 4);
  }
  return v.data();
}

template <typename T>
T* Zeroed(std::vector<T>& v, size_t n) {
  T* p = Grow(v, n);
  std::fill(p, p + n, T(0));
  return p;
}

// Clears rows [first, last) of d values in each of `buffers`.
template <typename T>
void ZeroRows(int first, int last, int d, std::initializer_list<T*> buffers) {
  for (T* x : buffers) std::fill(x + size_t(first) * d, x + size_t(last) * d, T(0));
}

// A d x (stride) block of a row-major weight, for the critic's split action_embedding.
template <typename T>
using ConstBlock = Eigen::Map<const RowMatrix<T>, 0, Eigen::OuterStride<>>;
template <typename T>
using Block = Eigen::Map<RowMatrix<T>, 0, Eigen::OuterStride<>>;

}  // namespace

ParameterLayout::ParameterLayout(const NetworkConfig& config, NetworkRole role) {
  const int count = ExpectedTensorCount(config, role);
  specs_.resize(count);
  offsets_.assign(1, 0);
  for (int i = 0; i < count; ++i) {
    if (!ExpectedTensor(config, role, i, &specs_[i]).ok()) std::abort();
    size_t size = 1;
    for (int r = 0; r < specs_[i].rank; ++r) size *= size_t(specs_[i].shape[r]);
    offsets_.push_back(offsets_.back() + size);
  }
}

template <typename T>
struct TrainableNetwork<T>::Offsets {
  size_t w_query, w_key, w_value, w_out, norm1_weight, norm1_bias;
  size_t ff0_weight, ff0_bias, ff2_weight, ff2_bias, norm2_weight, norm2_bias;
};

template <typename T>
struct TrainableNetwork<T>::LayerCache {
  // Rows are nodes (encoder) or, for the decoder's query side, graphs.
  std::vector<T> xhat1, rstd1, norm1, q, k, v, probs, heads;
  std::vector<T> xhat2, rstd2, norm2, hidden;
  std::vector<T> packed_q, packed_k, packed_v;
  // Decoder only: the memory side's LayerNorm.
  std::vector<T> xhat_memory, rstd_memory, norm_memory;
};

template <typename T>
struct TrainableNetwork<T>::Cache {
  using Layer = LayerCache;
  std::vector<Layer> encoder, decoder;
  std::vector<T> features;   // N x input_dim, as T.
  std::vector<T> h;          // N x d: the encoder output after Forward().
  std::vector<T> current;    // B x d: encoder output at the robot's node.
  std::vector<T> target;     // B x d: decoder output.
  std::vector<T> cat;        // B x 2d: [decoder output, current node].
  std::vector<T> base;       // B x d.
  std::vector<T> pointer_q;  // B x d.
  std::vector<T> pointer_u;  // B x d.
  std::vector<T> tanh_z;     // B x k.
  std::vector<T> probs;      // B x k: policy probabilities.
  std::vector<T> gathered;   // B k x d: encoder outputs of the action nodes (critic).
  std::vector<T> action_x;   // B k x d: action embeddings (critic).
  // Backward scratch.
  std::vector<T> dh, dmem, dt, dx, dq, dk, dv, dpacked, dhidden, dsmall, dcat, dsmall2;
};

template <typename T>
TrainableNetwork<T>::TrainableNetwork(const NetworkConfig& config, NetworkRole role)
    : config_(config), role_(role), layout_(config, role), cache_(new Cache) {
  // By place in ExpectedTensor()'s order (ariadne/model.h), which holds the names.
  auto layer = [&](bool decoder, int l) {
    auto at = [&](LayerTensor tensor) {
      return layout_.offset(LayerTensorIndex(config, decoder, l, tensor));
    };
    return Offsets{at(kLayerWQuery),
                   at(kLayerWKey),
                   at(kLayerWValue),
                   at(kLayerWOut),
                   at(kLayerNorm1Weight),
                   at(kLayerNorm1Bias),
                   at(kLayerFeedForward0Weight),
                   at(kLayerFeedForward0Bias),
                   at(kLayerFeedForward2Weight),
                   at(kLayerFeedForward2Bias),
                   at(kLayerNorm2Weight),
                   at(kLayerNorm2Bias)};
  };
  for (int l = 0; l < config.encoder_layers; ++l) encoder_.push_back(layer(false, l));
  for (int l = 0; l < config.decoder_layers; ++l) decoder_.push_back(layer(true, l));
  embed_weight_ = layout_.offset(kEmbeddingWeight);
  embed_bias_ = layout_.offset(kEmbeddingBias);
  head_weight_ = layout_.offset(kProjectionWeight);
  head_bias_ = layout_.offset(kProjectionBias);
  second_weight_ = layout_.offset(TailTensorIndex(config, 0));
  second_bias_ = layout_.offset(TailTensorIndex(config, 1));
  cache_->encoder.resize(config.encoder_layers);
  cache_->decoder.resize(config.decoder_layers);
}

template <typename T>
TrainableNetwork<T>::~TrainableNetwork() {
  delete cache_;
}

template <typename T>
void TrainableNetwork<T>::Forward(std::span<const T> params, const GraphBatch& batch,
                                  std::span<T> out) {
  const T* p = params.data();
  forward_flops_ = 0.0;
  EncoderForward(p, batch);
  DecoderForward(p, batch);
  HeadForward(p, batch, out.data());
}

template <typename T>
void TrainableNetwork<T>::Backward(std::span<const T> params, const GraphBatch& batch,
                                   std::span<const T> d_out, std::span<T> grad) {
  const T* p = params.data();
  T* g = grad.data();
  const size_t nd = size_t(batch.total_nodes()) * config_.embedding_dim;
  Zeroed(cache_->dh, nd);  // d loss / d encoder output, filled by the head and decoder.
  HeadBackward(p, batch, d_out.data(), g);
  DecoderBackward(p, batch, g);
  EncoderBackward(p, batch, g);
}

template <typename T>
void TrainableNetwork<T>::PackProjections(const T* p, const Offsets& o, LayerCache& L) {
  const int d = config_.embedding_dim, heads = config_.heads;
  PackHeads(p + o.w_query, heads, d, Grow(L.packed_q, size_t(d) * d));
  PackHeads(p + o.w_key, heads, d, Grow(L.packed_k, size_t(d) * d));
  PackHeads(p + o.w_value, heads, d, Grow(L.packed_v, size_t(d) * d));
}

template <typename T>
void TrainableNetwork<T>::FeedForwardForward(const T* p, const Offsets& o,
                                             LayerCache& L, int rows, T* x) {
  const int d = config_.embedding_dim, ff = config_.feed_forward_dim;
  const size_t rd = size_t(rows) * d;
  LayerNormForward(x, rows, d, p + o.norm2_weight, p + o.norm2_bias, Grow(L.xhat2, rd),
                   Grow(L.rstd2, rows), Grow(L.norm2, rd));
  T* hidden = Grow(L.hidden, size_t(rows) * ff);
  LinearForward(L.norm2.data(), rows, d, p + o.ff0_weight, p + o.ff0_bias, ff, hidden);
  ReluInPlace(hidden, size_t(rows) * ff);
  LinearForward(hidden, rows, ff, p + o.ff2_weight, p + o.ff2_bias, d, x,
                ProductOutput::kAccumulate);
}

template <typename T>
void TrainableNetwork<T>::FeedForwardBackward(const T* p, const Offsets& o,
                                              LayerCache& L, int rows, T* dx, T* g) {
  Cache& c = *cache_;
  const int d = config_.embedding_dim, ff = config_.feed_forward_dim;
  T* dhidden = Grow(c.dhidden, size_t(rows) * ff);
  LinearBackward(L.hidden.data(), rows, ff, p + o.ff2_weight, d, dx, dhidden, g + o.ff2_weight,
                 g + o.ff2_bias, InputGradient::kOverwrite);
  ReluBackwardInPlace(L.hidden.data(), size_t(rows) * ff, dhidden);
  T* dnorm = Grow(c.dx, size_t(rows) * d);
  LinearBackward(L.norm2.data(), rows, d, p + o.ff0_weight, ff, dhidden, dnorm, g + o.ff0_weight,
                 g + o.ff0_bias, InputGradient::kOverwrite);
  LayerNormBackward(L.xhat2.data(), L.rstd2.data(), rows, d, p + o.norm2_weight, dnorm, dx,
                    g + o.norm2_weight, g + o.norm2_bias);
}

template <typename T>
void TrainableNetwork<T>::EncoderForward(const T* p, const GraphBatch& batch) {
  Cache& c = *cache_;
  const int n = batch.total_nodes(), d = config_.embedding_dim, heads = config_.heads;
  const int ff = config_.feed_forward_dim, in = config_.input_dim;
  const size_t nd = size_t(n) * d;
  const T scale = T(1.0 / std::sqrt(double(d / heads)));
  T* features = Grow(c.features, size_t(n) * in);
  // A batch may carry more columns than this network reads: the privileged
  // critic's features follow the observation's, and the policy takes the first ones.
  const int columns = batch.input_dim();
  for (int i = 0; i < n; ++i) {
    const float* row = batch.features().data() + size_t(i) * columns;
    std::copy(row, row + in, features + size_t(i) * in);
  }
  T* h = Grow(c.h, nd);
  LinearForward(features, n, in, p + embed_weight_, p + embed_bias_, d, h);
  const int graphs = batch.graphs();
  const int32_t* offset = batch.node_offset().data();
  for (size_t l = 0; l < encoder_.size(); ++l) {
    const Offsets& o = encoder_[l];
    typename Cache::Layer& L = c.encoder[l];
    LayerNormForward(h, n, d, p + o.norm1_weight, p + o.norm1_bias, Grow(L.xhat1, nd),
                     Grow(L.rstd1, n), Grow(L.norm1, nd));
    PackProjections(p, o, L);
    MatMulForward(L.norm1.data(), n, d, L.packed_q.data(), d, Grow(L.q, nd));
    MatMulForward(L.norm1.data(), n, d, L.packed_k.data(), d, Grow(L.k, nd));
    MatMulForward(L.norm1.data(), n, d, L.packed_v.data(), d, Grow(L.v, nd));
    T* probs = Grow(L.probs, size_t(n) * heads * batch.stride());
    T* attended = Grow(L.heads, nd);
#pragma omp parallel for schedule(dynamic) if (n > kParallelNodes)
    for (int b = 0; b < graphs; ++b) {
      NeighbourAttentionForward(L.q.data(), L.k.data(), L.v.data(), offset[b], offset[b + 1], d,
                                heads, batch.neighbors().data(), batch.neighbor_counts().data(),
                                batch.stride(), scale, probs, attended);
    }
    MatMulForward(attended, n, d, p + o.w_out, d, h, ProductOutput::kAccumulate);
    FeedForwardForward(p, o, L, n, h);
  }
  double attention = 0.0;
  for (int i = 0; i < n; ++i) attention += batch.neighbor_counts()[i];
  forward_flops_ += 2.0 * n * in * d +
                    double(encoder_.size()) * (2.0 * n * (4.0 * d * d + 2.0 * d * ff) + 4.0 * attention * d);
}

template <typename T>
void TrainableNetwork<T>::EncoderBackward(const T* p, const GraphBatch& batch, T* g) {
  Cache& c = *cache_;
  const int n = batch.total_nodes(), d = config_.embedding_dim, heads = config_.heads;
  const int in = config_.input_dim;
  const size_t nd = size_t(n) * d;
  const T scale = T(1.0 / std::sqrt(double(d / heads)));
  const int graphs = batch.graphs();
  const int32_t* offset = batch.node_offset().data();
  T* dh = c.dh.data();
  for (int l = int(encoder_.size()) - 1; l >= 0; --l) {
    const Offsets& o = encoder_[l];
    typename Cache::Layer& L = c.encoder[l];
    FeedForwardBackward(p, o, L, n, dh, g);  // h3 = h2 + FF(LN2(h2)).
    // h2 = h1 + MHA(LN1(h1)) Wo.
    T* dattended = Grow(c.dx, nd);
    MatMulBackward(L.heads.data(), n, d, p + o.w_out, d, dh, dattended, g + o.w_out,
                   InputGradient::kOverwrite);
    T* dq = Grow(c.dq, nd);
    T* dk = Grow(c.dk, nd);
    T* dv = Grow(c.dv, nd);
#pragma omp parallel for schedule(dynamic) if (n > kParallelNodes)
    for (int b = 0; b < graphs; ++b) {
      // Each graph's gradient rows are cleared just before its attention
      // adds to them, while they are in cache, not in a pass of their own.
      ZeroRows(offset[b], offset[b + 1], d, {dq, dk, dv});
      NeighbourAttentionBackward(L.q.data(), L.k.data(), L.v.data(), offset[b], offset[b + 1], d,
                                 heads, batch.neighbors().data(), batch.neighbor_counts().data(),
                                 batch.stride(), scale, L.probs.data(), dattended, dq, dk, dv);
    }
    T* dnorm = Grow(c.dt, nd);
    const std::pair<const T*, std::pair<const T*, size_t>> projections[] = {
        {dq, {L.packed_q.data(), o.w_query}},
        {dk, {L.packed_k.data(), o.w_key}},
        {dv, {L.packed_v.data(), o.w_value}}};
    InputGradient mode = InputGradient::kOverwrite;  // The first projection writes dnorm whole.
    for (const auto& [dy, weight] : projections) {
      T* dpacked = Zeroed(c.dpacked, size_t(d) * d);
      MatMulBackward(L.norm1.data(), n, d, weight.first, d, dy, dnorm, dpacked, mode);
      UnpackHeadsAdd(dpacked, heads, d, g + weight.second);
      mode = InputGradient::kAdd;
    }
    LayerNormBackward(L.xhat1.data(), L.rstd1.data(), n, d, p + o.norm1_weight, dnorm, dh,
                      g + o.norm1_weight, g + o.norm1_bias);
  }
  LinearBackward(c.features.data(), n, in, p + embed_weight_, d, dh, static_cast<T*>(nullptr),
                 g + embed_weight_, g + embed_bias_);
}

template <typename T>
void TrainableNetwork<T>::DecoderForward(const T* p, const GraphBatch& batch) {
  Cache& c = *cache_;
  const int n = batch.total_nodes(), d = config_.embedding_dim, heads = config_.heads;
  const int graphs = batch.graphs();
  const size_t nd = size_t(n) * d, bd = size_t(graphs) * d;
  const T scale = T(1.0 / std::sqrt(double(d / heads)));
  const int32_t* offset = batch.node_offset().data();
  const T* h = c.h.data();
  T* current = Grow(c.current, bd);
  for (int b = 0; b < graphs; ++b) {
    std::copy_n(h + size_t(batch.current()[b]) * d, d, current + size_t(b) * d);
  }
  T* t = Grow(c.target, bd);
  std::copy_n(current, bd, t);
  for (size_t l = 0; l < decoder_.size(); ++l) {
    const Offsets& o = decoder_[l];
    typename Cache::Layer& L = c.decoder[l];
    LayerNormForward(h, n, d, p + o.norm1_weight, p + o.norm1_bias, Grow(L.xhat_memory, nd),
                     Grow(L.rstd_memory, n), Grow(L.norm_memory, nd));
    LayerNormForward(t, graphs, d, p + o.norm1_weight, p + o.norm1_bias, Grow(L.xhat1, bd),
                     Grow(L.rstd1, graphs), Grow(L.norm1, bd));
    PackProjections(p, o, L);
    MatMulForward(L.norm1.data(), graphs, d, L.packed_q.data(), d, Grow(L.q, bd));
    MatMulForward(L.norm_memory.data(), n, d, L.packed_k.data(), d, Grow(L.k, nd));
    MatMulForward(L.norm_memory.data(), n, d, L.packed_v.data(), d, Grow(L.v, nd));
    T* probs = Grow(L.probs, size_t(n) * heads);
    T* attended = Grow(L.heads, bd);
#pragma omp parallel for schedule(dynamic) if (n > kParallelNodes)
    for (int b = 0; b < graphs; ++b) {
      const size_t first = size_t(offset[b]);
      DenseAttentionForward(L.q.data() + size_t(b) * d, L.k.data() + first * d,
                            L.v.data() + first * d, offset[b + 1] - offset[b], d, heads, scale,
                            probs + first * heads, attended + size_t(b) * d);
    }
    MatMulForward(attended, graphs, d, p + o.w_out, d, t, ProductOutput::kAccumulate);
    FeedForwardForward(p, o, L, graphs, t);
  }
  forward_flops_ += double(decoder_.size()) * (4.0 * n * d * d + 4.0 * n * d);
}

template <typename T>
void TrainableNetwork<T>::DecoderBackward(const T* p, const GraphBatch& batch, T* g) {
  Cache& c = *cache_;
  const int n = batch.total_nodes(), d = config_.embedding_dim, heads = config_.heads;
  const int graphs = batch.graphs();
  const size_t nd = size_t(n) * d, bd = size_t(graphs) * d;
  const T scale = T(1.0 / std::sqrt(double(d / heads)));
  const int32_t* offset = batch.node_offset().data();
  T* dt = c.dsmall.data();  // d loss / d decoder output, from HeadBackward.
  T* dh = c.dh.data();
  for (int l = int(decoder_.size()) - 1; l >= 0; --l) {
    const Offsets& o = decoder_[l];
    typename Cache::Layer& L = c.decoder[l];
    FeedForwardBackward(p, o, L, graphs, dt, g);
    T* dattended = Zeroed(c.dx, bd);
    MatMulBackward(L.heads.data(), graphs, d, p + o.w_out, d, dt, dattended, g + o.w_out);
    T* dq = Zeroed(c.dq, bd);
    T* dk = Grow(c.dk, nd);
    T* dv = Grow(c.dv, nd);
#pragma omp parallel for schedule(dynamic) if (n > kParallelNodes)
    for (int b = 0; b < graphs; ++b) {
      ZeroRows(offset[b], offset[b + 1], d, {dk, dv});
      const size_t first = size_t(offset[b]);
      DenseAttentionBackward(L.q.data() + size_t(b) * d, L.k.data() + first * d,
                             L.v.data() + first * d, offset[b + 1] - offset[b], d, heads, scale,
                             L.probs.data() + first * heads, dattended + size_t(b) * d,
                             dq + size_t(b) * d, dk + first * d, dv + first * d);
    }
    T* dquery = Zeroed(c.dcat, bd);
    T* dpacked = Zeroed(c.dpacked, size_t(d) * d);
    MatMulBackward(L.norm1.data(), graphs, d, L.packed_q.data(), d, dq, dquery, dpacked);
    UnpackHeadsAdd(dpacked, heads, d, g + o.w_query);
    T* dmemory = Grow(c.dmem, nd);
    dpacked = Zeroed(c.dpacked, size_t(d) * d);
    MatMulBackward(L.norm_memory.data(), n, d, L.packed_k.data(), d, dk, dmemory, dpacked,
                   InputGradient::kOverwrite);
    UnpackHeadsAdd(dpacked, heads, d, g + o.w_key);
    dpacked = Zeroed(c.dpacked, size_t(d) * d);
    MatMulBackward(L.norm_memory.data(), n, d, L.packed_v.data(), d, dv, dmemory, dpacked);
    UnpackHeadsAdd(dpacked, heads, d, g + o.w_value);
    LayerNormBackward(L.xhat1.data(), L.rstd1.data(), graphs, d, p + o.norm1_weight, dquery, dt,
                      g + o.norm1_weight, g + o.norm1_bias);
    LayerNormBackward(L.xhat_memory.data(), L.rstd_memory.data(), n, d, p + o.norm1_weight,
                      dmemory, dh, g + o.norm1_weight, g + o.norm1_bias);
  }
  // The decoder's first query is the encoder output at the robot's node.
  for (int b = 0; b < graphs; ++b) {
    T* row = dh + size_t(batch.current()[b]) * d;
    for (int e = 0; e < d; ++e) row[e] += dt[size_t(b) * d + e];
  }
}

template <typename T>
void TrainableNetwork<T>::HeadForward(const T* p, const GraphBatch& batch, T* out) {
  Cache& c = *cache_;
  const int d = config_.embedding_dim, k = config_.k, graphs = batch.graphs();
  const size_t bd = size_t(graphs) * d;
  const T* h = c.h.data();
  // Actions: the current node's list padded with node 0 to k; entry 0 and
  // every entry that is the graph's node 0 are masked (the published quirk).
  mask_.assign(size_t(graphs) * k, 1);
  action_nodes_.assign(size_t(graphs) * k, 0);
  for (int b = 0; b < graphs; ++b) {
    const int first = batch.node_offset()[b];
    const int node = batch.current()[b];
    const int count = std::min<int>(batch.neighbor_counts()[node], k);
    for (int a = 0; a < k; ++a) {
      const int target = a < count ? batch.neighbors()[size_t(node) * batch.stride() + a] : first;
      action_nodes_[size_t(b) * k + a] = target;
      mask_[size_t(b) * k + a] = a == 0 || target == first;
    }
  }
  T* cat = Grow(c.cat, 2 * bd);
  for (int b = 0; b < graphs; ++b) {
    std::copy_n(c.target.data() + size_t(b) * d, d, cat + size_t(b) * 2 * d);
    std::copy_n(c.current.data() + size_t(b) * d, d, cat + size_t(b) * 2 * d + d);
  }
  T* base = Grow(c.base, bd);
  if (role_ == NetworkRole::kPolicy) {
    LinearForward(cat, graphs, 2 * d, p + head_weight_, p + head_bias_, d, base);
    T* pointer_q = Grow(c.pointer_q, bd);
    MatMulForward(base, graphs, d, p + second_weight_, d, pointer_q);
    // u = pointer_q Wk^T, so that logit_a = clip tanh(h_a . u / sqrt(d)).
    T* u = Grow(c.pointer_u, bd);
    LinearForward(pointer_q, graphs, d, p + second_bias_, static_cast<const T*>(nullptr), d, u);
    T* tanh_z = Grow(c.tanh_z, size_t(graphs) * k);
    T* probs = Grow(c.probs, size_t(graphs) * k);
    const T norm = T(1.0 / std::sqrt(double(d)));
    const T clip = T(config_.tanh_clip);
    for (int b = 0; b < graphs; ++b) {
      T* logits = out + size_t(b) * k;
      T top = T(kMaskedLogit);
      for (int a = 0; a < k; ++a) {
        const size_t i = size_t(b) * k + a;
        if (mask_[i]) {
          logits[a] = T(kMaskedLogit);
          tanh_z[i] = 0;
          continue;
        }
        const T* ha = h + size_t(action_nodes_[i]) * d;
        T dot = 0;
        for (int e = 0; e < d; ++e) dot += ha[e] * u[size_t(b) * d + e];
        tanh_z[i] = std::tanh(norm * dot);
        logits[a] = clip * tanh_z[i];
        top = std::max(top, logits[a]);
      }
      double sum = 0.0;
      for (int a = 0; a < k; ++a) sum += std::exp(double(logits[a] - top));
      const T log_sum = T(std::log(sum)) + top;
      for (int a = 0; a < k; ++a) {
        logits[a] -= log_sum;
        probs[size_t(b) * k + a] = mask_[size_t(b) * k + a] ? T(0) : std::exp(logits[a]);
      }
    }
    forward_flops_ += 2.0 * graphs * (2.0 * d * d + 2.0 * d * d + k * d);
    return;
  }
  // Critic: x_a = action_embedding([decoded, current, h_a]), Q_a = q_values_layer(x_a).
  ConstBlock<T> w_shared(p + head_weight_, d, 2 * d, Eigen::OuterStride<>(3 * d));
  ConstBlock<T> w_action(p + head_weight_ + 2 * d, d, d, Eigen::OuterStride<>(3 * d));
  MatrixView<T> Base(base, graphs, d);
  Base.noalias() = ConstMatrixView<T>(cat, graphs, 2 * d) * w_shared.transpose();
  Base.rowwise() += ConstRowVector<T>(p + head_bias_, d);
  const size_t rows = size_t(graphs) * k;
  T* gathered = Grow(c.gathered, rows * d);
  for (size_t i = 0; i < rows; ++i) std::copy_n(h + size_t(action_nodes_[i]) * d, d, gathered + i * d);
  T* x = Grow(c.action_x, rows * d);
  MatrixView<T> X(x, rows, d);
  X.noalias() = ConstMatrixView<T>(gathered, rows, d) * w_action.transpose();
  for (size_t i = 0; i < rows; ++i) X.row(i) += Base.row(i / k);
  const T* wq = p + second_weight_;
  for (size_t i = 0; i < rows; ++i) {
    if (mask_[i]) {
      out[i] = 0;
      continue;
    }
    T q = p[second_bias_];
    for (int e = 0; e < d; ++e) q += wq[e] * x[i * d + e];
    out[i] = q;
  }
  forward_flops_ += 2.0 * graphs * (2.0 * d * d + k * d * d + k * d);
}

template <typename T>
void TrainableNetwork<T>::HeadBackward(const T* p, const GraphBatch& batch, const T* d_out, T* g) {
  Cache& c = *cache_;
  const int d = config_.embedding_dim, k = config_.k, graphs = batch.graphs();
  const size_t bd = size_t(graphs) * d;
  const T* h = c.h.data();
  T* dh = c.dh.data();
  T* dbase = Zeroed(c.dsmall2, bd);
  if (role_ == NetworkRole::kPolicy) {
    const T norm = T(1.0 / std::sqrt(double(d)));
    const T clip = T(config_.tanh_clip);
    T* du = Zeroed(c.dq, bd);
    for (int b = 0; b < graphs; ++b) {
      T total = 0;
      for (int a = 0; a < k; ++a) {
        if (!mask_[size_t(b) * k + a]) total += d_out[size_t(b) * k + a];
      }
      const T* u = c.pointer_u.data() + size_t(b) * d;
      for (int a = 0; a < k; ++a) {
        const size_t i = size_t(b) * k + a;
        if (mask_[i]) continue;
        // log_softmax, then clip tanh(norm dot).
        const T dlogit = d_out[i] - c.probs[i] * total;
        const T ddot = dlogit * clip * (1 - c.tanh_z[i] * c.tanh_z[i]) * norm;
        const T* ha = h + size_t(action_nodes_[i]) * d;
        T* dha = dh + size_t(action_nodes_[i]) * d;
        for (int e = 0; e < d; ++e) {
          du[size_t(b) * d + e] += ddot * ha[e];
          dha[e] += ddot * u[e];
        }
      }
    }
    T* dpointer_q = Zeroed(c.dk, bd);
    LinearBackward(c.pointer_q.data(), graphs, d, p + second_bias_, d, du, dpointer_q,
                   g + second_bias_, static_cast<T*>(nullptr));
    MatMulBackward(c.base.data(), graphs, d, p + second_weight_, d, dpointer_q, dbase,
                   g + second_weight_);
    T* dcat = Zeroed(c.dcat, 2 * bd);
    LinearBackward(c.cat.data(), graphs, 2 * d, p + head_weight_, d, dbase, dcat,
                   g + head_weight_, g + head_bias_);
    T* dt = Grow(c.dsmall, bd);
    for (int b = 0; b < graphs; ++b) {
      std::copy_n(dcat + size_t(b) * 2 * d, d, dt + size_t(b) * d);
      T* row = dh + size_t(batch.current()[b]) * d;
      for (int e = 0; e < d; ++e) row[e] += dcat[size_t(b) * 2 * d + d + e];
    }
    return;
  }
  const size_t rows = size_t(graphs) * k;
  const T* wq = p + second_weight_;
  T* dx = Zeroed(c.dx, rows * d);
  for (size_t i = 0; i < rows; ++i) {
    if (mask_[i]) continue;
    const T dq = d_out[i];
    g[second_bias_] += dq;
    for (int e = 0; e < d; ++e) {
      g[second_weight_ + e] += dq * c.action_x[i * d + e];
      dx[i * d + e] = dq * wq[e];
      dbase[(i / k) * d + e] += dx[i * d + e];
    }
  }
  ConstBlock<T> w_shared(p + head_weight_, d, 2 * d, Eigen::OuterStride<>(3 * d));
  ConstBlock<T> w_action(p + head_weight_ + 2 * d, d, d, Eigen::OuterStride<>(3 * d));
  Block<T> g_shared(g + head_weight_, d, 2 * d, Eigen::OuterStride<>(3 * d));
  Block<T> g_action(g + head_weight_ + 2 * d, d, d, Eigen::OuterStride<>(3 * d));
  ConstMatrixView<T> dX(dx, rows, d);
  g_action.noalias() += dX.transpose() * ConstMatrixView<T>(c.gathered.data(), rows, d);
  T* dgathered = Grow(c.dv, rows * d);
  MatrixView<T>(dgathered, rows, d).noalias() = dX * w_action;
  for (size_t i = 0; i < rows; ++i) {
    if (mask_[i]) continue;
    T* dha = dh + size_t(action_nodes_[i]) * d;
    for (int e = 0; e < d; ++e) dha[e] += dgathered[i * d + e];
  }
  ConstMatrixView<T> dBase(dbase, graphs, d);
  g_shared.noalias() += dBase.transpose() * ConstMatrixView<T>(c.cat.data(), graphs, 2 * d);
  RowVector<T>(g + head_bias_, d) += dBase.colwise().sum();
  T* dcat = Grow(c.dcat, 2 * bd);
  MatrixView<T>(dcat, graphs, 2 * d).noalias() = dBase * w_shared;
  T* dt = Grow(c.dsmall, bd);
  for (int b = 0; b < graphs; ++b) {
    std::copy_n(dcat + size_t(b) * 2 * d, d, dt + size_t(b) * d);
    T* row = dh + size_t(batch.current()[b]) * d;
    for (int e = 0; e < d; ++e) row[e] += dcat[size_t(b) * 2 * d + d + e];
  }
}

template class TrainableNetwork<float>;
template class TrainableNetwork<double>;

}  // namespace ariadne::trainer
