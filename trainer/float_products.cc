#include "trainer/float_products.h"

#include <algorithm>
#include <cstddef>
#include <vector>

#include "dense_kernels.h"

namespace ariadne::trainer {
namespace {

// Depth of one pass over C. A weight gradient sums over every node of a batch
// (k in the ten thousands); in passes of this depth the slices of A and B
// that a pass reads (2 x 512 rows of at most a few hundred floats) stay in
// the core's L2 cache instead of streaming from memory once per tile.
constexpr int kDepthBlock = 512;

}  // namespace

bool KernelProduct(StridedOperand a, int m, int k, const float* b, int cols, float* c,
                   ProductOutput mode) {
  if (cols % internal::kColumnBlock != 0) return false;
  if (m <= 0 || cols <= 0) return true;
  if (k <= 0) {
    if (mode == ProductOutput::kStore) std::fill(c, c + size_t(m) * cols, 0.0f);
    return true;
  }
  const internal::DenseKernels& kernels = internal::BestDenseKernels();
  for (int k0 = 0; k0 < k; k0 += kDepthBlock) {
    const int depth = std::min(kDepthBlock, k - k0);
    const bool store = k0 == 0 && mode == ProductOutput::kStore;
    const internal::StridedWeights slice{a.data + size_t(k0) * a.col_stride, a.row_stride,
                                         a.col_stride};
    kernels.gemm(slice, nullptr, m, depth, b + size_t(k0) * cols, cols, cols, c, cols,
                 store ? internal::GemmOutput::kStore : internal::GemmOutput::kAccumulate);
  }
  return true;
}

bool KernelProductTransposedB(StridedOperand a, int m, int k, const float* b_transposed, int cols,
                              float* c, ProductOutput mode) {
  if (cols % internal::kColumnBlock != 0) return false;
  thread_local std::vector<float> b;
  b.resize(size_t(k) * cols);
  for (int col = 0; col < cols; ++col) {
    const float* row = b_transposed + size_t(col) * k;
    for (int p = 0; p < k; ++p) b[size_t(p) * cols + col] = row[p];
  }
  return KernelProduct(a, m, k, b.data(), cols, c, mode);
}

}  // namespace ariadne::trainer
