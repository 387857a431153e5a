// Dense kernels of the attention network. Activations are feature-major: a
// matrix of `rows` features by `ld` node columns (ld a multiple of
// kColumnBlock), so every kernel vectorises over nodes and reads the
// PyTorch-layout weights in place through a (row, column) stride pair.
// Private to the runtime; tests/runtime/dense_kernels_test.cc checks each fast
// kernel of every instruction set against its reference.
//
// The fast kernels are compiled once per instruction set (baseline x86-64,
// AVX2 + FMA, AVX-512 on x86-64; NEON on aarch64; the build's own target
// elsewhere, or with ARIADNE_NATIVE) and reached through a DenseKernels table: an
// AttentionNetwork takes BestDenseKernels() at Init(), which reads the CPU's
// features once.
#ifndef ARIADNE_SRC_DENSE_KERNELS_H_
#define ARIADNE_SRC_DENSE_KERNELS_H_

#include <cstddef>
#include <cstdint>
#include <span>

namespace ariadne::internal {

inline constexpr int kColumnBlock = 16;

inline constexpr float kLayerNormEps = 1e-5f;  // As torch.nn.LayerNorm.

// A weight matrix W[out][in] read as w[o * row_stride + p * col_stride].
struct StridedWeights {
  const float* w;
  int row_stride;
  int col_stride;
};

enum class GemmOutput { kStore, kStoreRelu, kAccumulate };

// Internal linkage, one copy per file: dense_kernels_target.cc is compiled
// once per instruction set, and an inline function of external linkage could
// be linked from another set's copy (an AVX-512 one on a CPU without it).
namespace {

inline int PaddedColumns(int n) { return (n + kColumnBlock - 1) / kColumnBlock * kColumnBlock; }

// A GEMM's output for accumulator `acc` over the old value `old`.
inline float FinishGemm(float acc, GemmOutput mode, float old) {
  switch (mode) {
    case GemmOutput::kStore:
      return acc;
    case GemmOutput::kStoreRelu:
      return acc > 0.0f ? acc : 0.0f;
    case GemmOutput::kAccumulate:
      return old + acc;
  }
  return acc;
}

}  // namespace

// Y[o][c] (op)= sum_p W[o][p] * X[p][c] (+ bias[o]) for o < out, c < cols.
// X is in x ld_x, Y is out x ld_y; `bias` may be null. kAccumulate adds to Y.
void GemmReference(StridedWeights w, const float* bias, int out, int in, const float* x,
                   int ld_x, int cols, float* y, int ld_y, GemmOutput mode);

// The per-head projections of multi-head attention, written node-major:
// y[c][h * 16 + t] = sum_p w[h][p][t] * x[p][c] for every column c < PaddedColumns(cols)
// and head h < heads; w is heads x in x 16 (the published w_query layout), x
// is in x ld_x feature-major, y has ld_y >= 16 heads floats a row.
void ProjectHeadsNodeMajorReference(const float* w, int heads, int in, const float* x, int ld_x,
                                    int cols, float* y, int ld_y);

// LayerNorm of every column over its `rows` features (eps 1e-5, biased
// variance, as torch.nn.LayerNorm); x and y may not alias.
void LayerNormColumnsReference(const float* x, int rows, int ld, int cols, const float* gamma,
                               const float* beta, float* y);

// One node's multi-head attention over its neighbour list `list` (`count`
// node indices, at most 255): for each head, softmax(scale * q . k_j) over the
// list, then the weighted sum of the v_j. `keys` and `values` are node-major
// (d floats a row); `query` and `out` are the node's d floats.
void NeighbourAttentionReference(const float* query, const float* keys, const float* values,
                                 int d, int heads, const int32_t* list, int count, float scale,
                                 float* out);

// The fast kernels of one instruction set; each entry computes what the
// reference of the same name computes (within float rounding), and
// `transpose` does y[c][r] = x[r][c]: feature-major (rows x ld_x) to
// node-major (cols x rows) and back.
struct DenseKernels {
  const char* name;  // "baseline", "avx2", "avx512", "neon" or "native".
  decltype(&GemmReference) gemm;
  decltype(&ProjectHeadsNodeMajorReference) project_heads_node_major;
  decltype(&LayerNormColumnsReference) layer_norm_columns;
  decltype(&NeighbourAttentionReference) neighbour_attention;
  void (*transpose)(const float* x, int rows, int cols, int ld_x, float* y, int ld_y);
};

// Every set this build holds, best first (the CPU may not run all of them).
std::span<const DenseKernels* const> CompiledDenseKernels();
// The set called `name` if this build holds it and the CPU runs it; else null.
const DenseKernels* FindDenseKernels(const char* name);
// The best set the CPU runs, chosen on the first call.
const DenseKernels& BestDenseKernels();

}  // namespace ariadne::internal

#endif  // ARIADNE_SRC_DENSE_KERNELS_H_
