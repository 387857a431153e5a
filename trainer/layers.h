// The layers of the ARiADNE networks with their gradients, for the trainer:
// forward and backward of Linear, LayerNorm, the encoder's attention over each
// node's neighbour list, the decoder's attention of one query over a graph's
// nodes. Templated on the scalar so that the gradient checks run in double
// (tests/trainer/layers_test.cc) and training runs in float.
//
// Activations are node-major: a matrix of n rows (nodes) by d features,
// row-major. Weights keep the PyTorch layout of the model file
// (../shared/docs/reference-setting.md, "Network"), so a trained tensor is written as it is.
// Every Backward *adds* to its gradient outputs; callers clear them first.
// The float products run on the runtime's GEMM kernels where their shapes
// allow (float_products.h), the rest and every double product on Eigen.
#ifndef ARIADNE_TRAINER_LAYERS_H_
#define ARIADNE_TRAINER_LAYERS_H_

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "trainer/float_products.h"

namespace ariadne::trainer {

template <typename T>
using RowMatrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <typename T>
using MatrixView = Eigen::Map<RowMatrix<T>>;
template <typename T>
using ConstMatrixView = Eigen::Map<const RowMatrix<T>>;
template <typename T>
using ConstRowVector = Eigen::Map<const Eigen::Matrix<T, 1, Eigen::Dynamic>>;
template <typename T>
using RowVector = Eigen::Map<Eigen::Matrix<T, 1, Eigen::Dynamic>>;

inline constexpr double kLayerNormEps = 1e-5;  // torch.nn.LayerNorm's default.

// nn.Linear: y = x W^T + b (or y += x W^T + b), x n x in, W [out][in], y n x
// out; b may be null.
template <typename T>
void LinearForward(const T* x, int n, int in, const T* w, const T* b, int out, T* y,
                   ProductOutput mode = ProductOutput::kStore) {
  MatrixView<T> Y(y, n, out);
  bool done = false;
  if constexpr (std::is_same_v<T, float>) {
    done = KernelProductTransposedB(RowMajor(x, in), n, in, w, out, y, mode);
  }
  const auto product = ConstMatrixView<T>(x, n, in) * ConstMatrixView<T>(w, out, in).transpose();
  if (!done && mode == ProductOutput::kAccumulate) {
    Y.noalias() += product;
  } else if (!done) {
    Y.noalias() = product;
  }
  if (b != nullptr) Y.rowwise() += ConstRowVector<T>(b, out);
}

// How a backward pass writes the input gradient: added to what is there, or
// in place of it (saves clearing a buffer that is written whole).
enum class InputGradient { kAdd, kOverwrite };

inline ProductOutput ProductOutputFor(InputGradient mode) {
  return mode == InputGradient::kAdd ? ProductOutput::kAccumulate : ProductOutput::kStore;
}

// dx += dy W (or dx = dy W), dW += dy^T x, db += the column sums of dy; each
// output may be null.
template <typename T>
void LinearBackward(const T* x, int n, int in, const T* w, int out, const T* dy, T* dx, T* dw,
                    T* db, InputGradient mode = InputGradient::kAdd) {
  ConstMatrixView<T> dY(dy, n, out);
  bool dx_done = dx == nullptr, dw_done = dw == nullptr;
  if constexpr (std::is_same_v<T, float>) {
    dx_done =
        dx_done || KernelProduct(RowMajor(dy, out), n, out, w, in, dx, ProductOutputFor(mode));
    dw_done = dw_done ||
              KernelProduct(Transposed(dy, out), out, n, x, in, dw, ProductOutput::kAccumulate);
  }
  if (!dx_done && mode == InputGradient::kAdd) {
    MatrixView<T>(dx, n, in).noalias() += dY * ConstMatrixView<T>(w, out, in);
  } else if (!dx_done) {
    MatrixView<T>(dx, n, in).noalias() = dY * ConstMatrixView<T>(w, out, in);
  }
  if (!dw_done) {
    MatrixView<T>(dw, out, in).noalias() += dY.transpose() * ConstMatrixView<T>(x, n, in);
  }
  if (db != nullptr) {
    // Row by row: Eigen's column sums of a row-major matrix walk it by columns.
    RowVector<T> bias_gradient(db, out);
    for (int i = 0; i < n; ++i) bias_gradient += dY.row(i);
  }
}

// A plain product with the weight stored [in][out] (the attention and
// pointer projections): y = x W (or y += x W).
template <typename T>
void MatMulForward(const T* x, int n, int in, const T* w, int out, T* y,
                   ProductOutput mode = ProductOutput::kStore) {
  if constexpr (std::is_same_v<T, float>) {
    if (KernelProduct(RowMajor(x, in), n, in, w, out, y, mode)) return;
  }
  const auto product = ConstMatrixView<T>(x, n, in) * ConstMatrixView<T>(w, in, out);
  if (mode == ProductOutput::kAccumulate) {
    MatrixView<T>(y, n, out).noalias() += product;
  } else {
    MatrixView<T>(y, n, out).noalias() = product;
  }
}

// dx += dy W^T (or dx = dy W^T; dx may be null), dW += x^T dy.
template <typename T>
void MatMulBackward(const T* x, int n, int in, const T* w, int out, const T* dy, T* dx, T* dw,
                    InputGradient mode = InputGradient::kAdd) {
  ConstMatrixView<T> dY(dy, n, out);
  bool dx_done = dx == nullptr, dw_done = false;
  if constexpr (std::is_same_v<T, float>) {
    dx_done = dx_done || KernelProductTransposedB(RowMajor(dy, out), n, out, w, in, dx,
                                                  ProductOutputFor(mode));
    dw_done = KernelProduct(Transposed(x, in), in, n, dy, out, dw, ProductOutput::kAccumulate);
  }
  if (!dx_done && mode == InputGradient::kAdd) {
    MatrixView<T>(dx, n, in).noalias() += dY * ConstMatrixView<T>(w, in, out).transpose();
  } else if (!dx_done) {
    MatrixView<T>(dx, n, in).noalias() = dY * ConstMatrixView<T>(w, in, out).transpose();
  }
  if (!dw_done) {
    MatrixView<T>(dw, in, out).noalias() += ConstMatrixView<T>(x, n, in).transpose() * dY;
  }
}

// The published per-head projection weight [heads][d][head_dim] as one
// d x d matrix [p][h * head_dim + t], so one product serves every head.
template <typename T>
void PackHeads(const T* w, int heads, int d, T* packed) {
  const int dh = d / heads;
  for (int h = 0; h < heads; ++h) {
    for (int p = 0; p < d; ++p) {
      for (int t = 0; t < dh; ++t) packed[size_t(p) * d + h * dh + t] = w[(size_t(h) * d + p) * dh + t];
    }
  }
}

// Adds a packed gradient back into the [heads][d][head_dim] layout.
template <typename T>
void UnpackHeadsAdd(const T* packed, int heads, int d, T* w) {
  const int dh = d / heads;
  for (int h = 0; h < heads; ++h) {
    for (int p = 0; p < d; ++p) {
      for (int t = 0; t < dh; ++t) w[(size_t(h) * d + p) * dh + t] += packed[size_t(p) * d + h * dh + t];
    }
  }
}

// LayerNorm of every row: xhat = (x - mean) / sqrt(var + eps) (biased
// variance), y = xhat * gamma + beta. Keeps xhat and 1 / sqrt(var + eps) for
// the backward pass.
template <typename T>
void LayerNormForward(const T* x, int n, int d, const T* gamma, const T* beta, T* xhat, T* rstd,
                      T* y) {
  using Row = Eigen::Map<Eigen::Array<T, Eigen::Dynamic, 1>>;
  using ConstRow = Eigen::Map<const Eigen::Array<T, Eigen::Dynamic, 1>>;
  const ConstRow g(gamma, d), b(beta, d);
  for (int i = 0; i < n; ++i) {
    const ConstRow xi(x + size_t(i) * d, d);
    Row hi(xhat + size_t(i) * d, d);
    const T mean = xi.sum() / T(d);
    hi = xi - mean;
    const T inv = T(1) / std::sqrt(hi.square().sum() / T(d) + T(kLayerNormEps));
    rstd[i] = inv;
    hi *= inv;
    Row(y + size_t(i) * d, d) = hi * g + b;
  }
}

// dx += rstd (g - mean(g) - xhat mean(g xhat)) with g = dy gamma;
// dgamma += sum dy xhat, dbeta += sum dy.
template <typename T>
void LayerNormBackward(const T* xhat, const T* rstd, int n, int d, const T* gamma, const T* dy,
                       T* dx, T* dgamma, T* dbeta) {
  using Row = Eigen::Map<Eigen::Array<T, Eigen::Dynamic, 1>>;
  using ConstRow = Eigen::Map<const Eigen::Array<T, Eigen::Dynamic, 1>>;
  const ConstRow gam(gamma, d);
  Row dgam(dgamma, d), dbet(dbeta, d);
  for (int i = 0; i < n; ++i) {
    const ConstRow hi(xhat + size_t(i) * d, d);
    const ConstRow gi(dy + size_t(i) * d, d);
    const T mean_g = (gi * gam).sum() / T(d);
    const T mean_gh = (gi * gam * hi).sum() / T(d);
    dgam += gi * hi;
    dbet += gi;
    Row(dx + size_t(i) * d, d) += rstd[i] * (gi * gam - mean_g - hi * mean_gh);
  }
}

// Softmax of `count` scores in place (Eigen's vectorised exp).
template <typename T>
void SoftmaxInPlace(T* s, int count) {
  Eigen::Map<Eigen::Array<T, Eigen::Dynamic, 1>> a(s, count);
  a = (a - a.maxCoeff()).exp();
  a /= a.sum();
}

// Softmax of the first `count` of each of `rows` rows of `stride` values, in
// place; the rest of each row is overwritten. One vectorised exp over the
// whole block: a short row's own exp would run mostly in its scalar tail.
template <typename T>
void SoftmaxRowsInPlace(T* s, int rows, int count, int stride) {
  for (int r = 0; r < rows; ++r) {
    T* row = s + size_t(r) * stride;
    const T max = *std::max_element(row, row + count);
    for (int j = 0; j < count; ++j) row[j] -= max;
    std::fill(row + count, row + stride, T(0));
  }
  Eigen::Map<Eigen::Array<T, Eigen::Dynamic, 1>> block(s, size_t(rows) * stride);
  block = block.exp();
  for (int r = 0; r < rows; ++r) {
    T* row = s + size_t(r) * stride;
    T sum = 0;
    for (int j = 0; j < count; ++j) sum += row[j];
    const T inverse = T(1) / sum;
    for (int j = 0; j < count; ++j) row[j] *= inverse;
  }
}

// Multi-head attention of nodes [begin, end) over their neighbour lists (the
// published edge mask): for head h, a_j = softmax_j(scale q_i,h . k_j,h) over
// the list, out_i,h = sum_j a_j v_j,h. q, k, v, out are node-major (d a row);
// lists hold `stride` node indices a row, counts[i] of them used; probs keeps
// heads x stride weights a node.
// The bodies take the head dimension as a template argument when it is
// known (kHeadDim > 0; 16 is the published one).
// One head's slice of a node-major row, as an Eigen vector: fixed-size when
// the head dimension is known, so that dot products reduce in vector
// registers (a plain loop's float sum stays a serial chain without
// -ffast-math).
template <int kHeadDim, typename T>
using HeadSlice = Eigen::Map<Eigen::Matrix<T, (kHeadDim > 0 ? kHeadDim : Eigen::Dynamic), 1>>;
template <int kHeadDim, typename T>
using ConstHeadSlice =
    Eigen::Map<const Eigen::Matrix<T, (kHeadDim > 0 ? kHeadDim : Eigen::Dynamic), 1>>;

// A head's sum over a node's neighbours: in registers when the head
// dimension is known, so that the sum is not a chain of stores and reloads.
template <int kHeadDim, typename T>
struct HeadAccumulator {
  Eigen::Matrix<T, kHeadDim, 1> sum = Eigen::Matrix<T, kHeadDim, 1>::Zero();
  HeadAccumulator(T*, int) {}
  template <typename Vector>
  void Add(T weight, const Vector& x) {
    sum += weight * x;
  }
  void AddTo(T* out) const { HeadSlice<kHeadDim, T>(out, kHeadDim) += sum; }
};

template <typename T>
struct HeadAccumulator<0, T> {  // Any head dimension: the sum is kept in `out` itself.
  T* out;
  int dh;
  HeadAccumulator(T* out_row, int head_dim) : out(out_row), dh(head_dim) {}
  template <typename Vector>
  void Add(T weight, const Vector& x) {
    HeadSlice<0, T>(out, dh) += weight * x;
  }
  void AddTo(T*) const {}
};

template <int kHeadDim, typename T>
void NeighbourAttentionForwardImpl(const T* q, const T* k, const T* v, int begin, int end, int d,
                                   int heads, const int32_t* lists, const uint8_t* counts,
                                   int stride, T scale, T* probs, T* out) {
  using ConstSlice = ConstHeadSlice<kHeadDim, T>;
  const int dh = kHeadDim > 0 ? kHeadDim : d / heads;
  for (int i = begin; i < end; ++i) {
    const int32_t* list = lists + size_t(i) * stride;
    const int count = counts[i];
    T* node_probs = probs + size_t(i) * heads * stride;
    for (int h = 0; h < heads; ++h) {
      const ConstSlice qi(q + size_t(i) * d + h * dh, dh);
      T* a = node_probs + size_t(h) * stride;
      for (int j = 0; j < count; ++j) {
        a[j] = scale * qi.dot(ConstSlice(k + size_t(list[j]) * d + h * dh, dh));
      }
    }
    SoftmaxRowsInPlace(node_probs, heads, count, stride);
    for (int h = 0; h < heads; ++h) {
      const T* a = node_probs + size_t(h) * stride;
      T* oi = out + size_t(i) * d + h * dh;
      std::fill(oi, oi + dh, T(0));
      HeadAccumulator<kHeadDim, T> sum(oi, dh);
      for (int j = 0; j < count; ++j) {
        sum.Add(a[j], ConstSlice(v + size_t(list[j]) * d + h * dh, dh));
      }
      sum.AddTo(oi);
    }
  }
}

template <typename T>
void NeighbourAttentionForward(const T* q, const T* k, const T* v, int begin, int end, int d,
                               int heads, const int32_t* lists, const uint8_t* counts, int stride,
                               T scale, T* probs, T* out) {
  if (d == 16 * heads) {
    NeighbourAttentionForwardImpl<16>(q, k, v, begin, end, d, heads, lists, counts, stride, scale,
                                      probs, out);
  } else {
    NeighbourAttentionForwardImpl<0>(q, k, v, begin, end, d, heads, lists, counts, stride, scale,
                                     probs, out);
  }
}

template <int kHeadDim, typename T>
void NeighbourAttentionBackwardImpl(const T* q, const T* k, const T* v, int begin, int end, int d,
                                    int heads, const int32_t* lists, const uint8_t* counts,
                                    int stride, T scale, const T* probs, const T* dout, T* dq,
                                    T* dk, T* dv) {
  using Slice = HeadSlice<kHeadDim, T>;
  using ConstSlice = ConstHeadSlice<kHeadDim, T>;
  const int dh = kHeadDim > 0 ? kHeadDim : d / heads;
  T da[256];
  for (int i = begin; i < end; ++i) {
    const int32_t* list = lists + size_t(i) * stride;
    const int count = counts[i];
    for (int h = 0; h < heads; ++h) {
      const T* a = probs + (size_t(i) * heads + h) * stride;
      const ConstSlice go(dout + size_t(i) * d + h * dh, dh);
      T weighted = 0;
      for (int j = 0; j < count; ++j) {
        const size_t row = size_t(list[j]) * d + h * dh;
        da[j] = go.dot(ConstSlice(v + row, dh));
        Slice(dv + row, dh) += a[j] * go;
        weighted += a[j] * da[j];
      }
      const ConstSlice qi(q + size_t(i) * d + h * dh, dh);
      T* dqi = dq + size_t(i) * d + h * dh;
      HeadAccumulator<kHeadDim, T> sum(dqi, dh);
      for (int j = 0; j < count; ++j) {
        const T ds = scale * a[j] * (da[j] - weighted);
        const size_t row = size_t(list[j]) * d + h * dh;
        sum.Add(ds, ConstSlice(k + row, dh));
        Slice(dk + row, dh) += ds * qi;
      }
      sum.AddTo(dqi);
    }
  }
}

// Adds the gradients of NeighbourAttentionForward to dq, dk and dv. The lists
// of [begin, end) must reach only nodes that no other concurrent call touches
// (one graph of a batch), since dk and dv are scattered.
template <typename T>
void NeighbourAttentionBackward(const T* q, const T* k, const T* v, int begin, int end, int d,
                                int heads, const int32_t* lists, const uint8_t* counts,
                                int stride, T scale, const T* probs, const T* dout, T* dq, T* dk,
                                T* dv) {
  if (d == 16 * heads) {
    NeighbourAttentionBackwardImpl<16>(q, k, v, begin, end, d, heads, lists, counts, stride, scale,
                                       probs, dout, dq, dk, dv);
  } else {
    NeighbourAttentionBackwardImpl<0>(q, k, v, begin, end, d, heads, lists, counts, stride, scale,
                                      probs, dout, dq, dk, dv);
  }
}

// One query (d floats) attending to all n rows of k and v, per head; probs
// keeps heads x n weights.
template <typename T>
void DenseAttentionForward(const T* q, const T* k, const T* v, int n, int d, int heads, T scale,
                           T* probs, T* out) {
  const int dh = d / heads;
  for (int h = 0; h < heads; ++h) {
    T* a = probs + size_t(h) * n;
    for (int j = 0; j < n; ++j) {
      const T* kj = k + size_t(j) * d + h * dh;
      T s = 0;
      for (int t = 0; t < dh; ++t) s += q[h * dh + t] * kj[t];
      a[j] = scale * s;
    }
    SoftmaxInPlace(a, n);
    for (int t = 0; t < dh; ++t) out[h * dh + t] = 0;
    for (int j = 0; j < n; ++j) {
      const T* vj = v + size_t(j) * d + h * dh;
      for (int t = 0; t < dh; ++t) out[h * dh + t] += a[j] * vj[t];
    }
  }
}

// Adds the gradients of DenseAttentionForward to dq (d), dk and dv (n x d).
template <typename T>
void DenseAttentionBackward(const T* q, const T* k, const T* v, int n, int d, int heads, T scale,
                            const T* probs, const T* dout, T* dq, T* dk, T* dv) {
  const int dh = d / heads;
  for (int h = 0; h < heads; ++h) {
    const T* a = probs + size_t(h) * n;
    const T* go = dout + h * dh;
    T weighted = 0;
    for (int j = 0; j < n; ++j) {
      const T* vj = v + size_t(j) * d + h * dh;
      T s = 0;
      for (int t = 0; t < dh; ++t) s += go[t] * vj[t];
      weighted += a[j] * s;
    }
    for (int j = 0; j < n; ++j) {
      const T* vj = v + size_t(j) * d + h * dh;
      const T* kj = k + size_t(j) * d + h * dh;
      T* dvj = dv + size_t(j) * d + h * dh;
      T* dkj = dk + size_t(j) * d + h * dh;
      T s = 0;
      for (int t = 0; t < dh; ++t) {
        s += go[t] * vj[t];
        dvj[t] += a[j] * go[t];
      }
      const T ds = scale * a[j] * (s - weighted);
      for (int t = 0; t < dh; ++t) {
        dq[h * dh + t] += ds * kj[t];
        dkj[t] += ds * q[h * dh + t];
      }
    }
  }
}

// ReLU in place; its backward masks the gradient where the output is 0.
template <typename T>
void ReluInPlace(T* x, size_t count) {
  for (size_t i = 0; i < count; ++i) x[i] = x[i] > T(0) ? x[i] : T(0);
}

template <typename T>
void ReluBackwardInPlace(const T* y, size_t count, T* dy) {
  for (size_t i = 0; i < count; ++i) {
    if (!(y[i] > T(0))) dy[i] = 0;
  }
}

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_LAYERS_H_
