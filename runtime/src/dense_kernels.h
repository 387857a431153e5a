// Dense kernels of the attention network. Activations are feature-major: a
// matrix of `rows` features by `ld` node columns (ld a multiple of
// kColumnBlock), so every kernel vectorises over nodes and reads the
// PyTorch-layout weights in place through a (row, column) stride pair.
// Private to the runtime; tests/runtime/dense_kernels_test.cc checks each fast
// kernel of every instruction set against its reference.
//
// The fast kernels are compiled once per instruction set (baseline x86-64,
// AVX2 + FMA, AVX2 + AVX-VNNI, AVX-512, AVX-512 + VNNI, AVX-512 + VNNI + BF16
// on x86-64; NEON, and NEON with sdot, on aarch64; the build's own
// target elsewhere, or with ARIADNE_NATIVE) and reached through a DenseKernels table: an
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
// A column's largest magnitude at or below which 127 / max would overflow:
// the column quantises to zeros (with its tiny scale), in every set alike.
inline constexpr float kSmallestQuantisedTop = 127.0f / 3.40282347e38f;

// Int8 products take their activations in groups of four inputs of one node
// (the operand of VNNI's vpdpbusd and of NEON's sdot).
inline constexpr int kDepthGroup = 4;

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
// The depth of a packed int8 operand: whole groups of kDepthGroup inputs.
inline int PaddedDepth(int in) { return (in + kDepthGroup - 1) / kDepthGroup * kDepthGroup; }
// Where input p of column c lies in a packed int8 operand of ld columns:
// groups of kDepthGroup inputs, a group of every column, then the next.
inline size_t PackedS8Index(int p, int c, int ld) {
  return (size_t(p / kDepthGroup) * size_t(ld) + size_t(c)) * kDepthGroup + size_t(p % kDepthGroup);
}
// The depth of a packed bfloat16 operand: whole pairs of inputs.
inline int PaddedPairs(int in) { return (in + 1) / 2 * 2; }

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

// y[o] = sum_p W[o][p] x[p] (+ bias[o]) for o < out: one vector (the
// decoder's query, the heads' inputs), W row-major with ld_w >= in floats a
// row; `bias` may be null.
void MatVecReference(const float* w, int ld_w, const float* bias, int out, int in, const float* x,
                     float* y);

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

// Quantises the feature-major x (in x ld_x) per node column, symmetrically:
// scales[c] = max_p |x[p][c]| / 127 and q = x * (127 / max) rounded to the
// nearest integer, ties to even, in [-127, 127] (a column of zeros, or one no
// larger than kSmallestQuantisedTop: q 0), for every column
// c < PaddedColumns(cols). Packed in groups of four inputs of a node:
// packed[((p / 4) * ld_x + c) * 4 + p % 4], inputs in..PaddedDepth(in) zero.
// Every set's copy writes the same bytes (the products below then agree
// exactly): one float multiply and one rounding per element.
void QuantiseColumnsReference(const float* x, int in, int ld_x, int cols, int8_t* packed,
                              float* scales);

// Y[o][c] (op)= fma(float(sum_p W[o][p] q[p][c]), w_scales[o] * x_scales[c], bias[o])
// for o < out and c < cols: W is out x in int8, row-major, `in` a multiple of
// kDepthGroup; w_sums[o] = sum_p W[o][p] (the VNNI kernels' offset
// correction); packed and x_scales as QuantiseColumns() wrote them with
// stride ld_x; `bias` may be null (0). The sums are exact in int32, and the
// one rounding is the fma's, so every instruction set gives the same floats.
void GemmS8Reference(const int8_t* w, const float* w_scales, const int32_t* w_sums,
                     const float* bias, int out, int in, const int8_t* packed,
                     const float* x_scales, int ld_x, int cols, float* y, int ld_y,
                     GemmOutput mode);

// bfloat16 products (bfloat16 models). The activations rounded to bfloat16
// (nearest, ties to even; a subnormal becomes zero, as AVX-512 BF16's
// conversion makes it) in pairs of inputs of one node, the operand of
// vdpbf16ps: packed[((p / 2) * ld_x + c) * 2 + p % 2] for every column
// c < PaddedColumns(cols), inputs in..PaddedPairs(in) zero.
void PackColumnsBf16Reference(const float* x, int in, int ld_x, int cols, uint16_t* packed);

// Y[o][c] (op)= sum_p W[o][p] x[p][c] + bias[o] in float32, for o < out and
// c < cols: W is out x in bfloat16 bits, row-major, `in` even; the products of
// two bfloat16 values are exact in float32, and the sum goes pair by pair,
// the odd input's product first, as vdpbf16ps adds them; `bias` may be null.
void GemmBf16Reference(const uint16_t* w, const float* bias, int out, int in,
                       const uint16_t* packed, int ld_x, int cols, float* y, int ld_y,
                       GemmOutput mode);

// The fast kernels of one instruction set; each entry computes what the
// reference of the same name computes (within float rounding), and
// `transpose` does y[c][r] = x[r][c]: feature-major (rows x ld_x) to
// node-major (cols x rows) and back.
struct DenseKernels {
  // "baseline", "avx2", "avxvnni", "avx512", "avx512vnni", "avx512bf16",
  // "neon", "neondot" or "native".
  const char* name;
  decltype(&GemmReference) gemm;
  decltype(&MatVecReference) mat_vec;
  decltype(&ProjectHeadsNodeMajorReference) project_heads_node_major;
  decltype(&LayerNormColumnsReference) layer_norm_columns;
  decltype(&NeighbourAttentionReference) neighbour_attention;
  void (*transpose)(const float* x, int rows, int cols, int ld_x, float* y, int ld_y);
  decltype(&QuantiseColumnsReference) quantise_columns;
  decltype(&GemmS8Reference) gemm_s8;
  decltype(&PackColumnsBf16Reference) pack_columns_bf16;
  decltype(&GemmBf16Reference) gemm_bf16;
  // Whether gemm_bf16 runs on the CPU's own bfloat16 instructions; without
  // them a network widens bfloat16 weights to float32 instead.
  bool bf16_native;
};

// Every set this build holds, best first (the CPU may not run all of them).
std::span<const DenseKernels* const> CompiledDenseKernels();
// The set called `name` if this build holds it and the CPU runs it; else null.
const DenseKernels* FindDenseKernels(const char* name);
// The best set the CPU runs, chosen on the first call.
const DenseKernels& BestDenseKernels();

}  // namespace ariadne::internal

#endif  // ARIADNE_SRC_DENSE_KERNELS_H_
