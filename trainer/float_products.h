// The float products of the trainer's layers (layers.h) on the runtime's own
// GEMM kernels (runtime/src/dense_kernels.h: one copy per instruction set,
// chosen for the CPU at hand), faster on these node-major shapes than Eigen's
// general product, which the default build compiles for baseline x86-64
// (bench/RESULTS.md, the learner's products). The double instantiation of
// the layers, which the gradient checks use, stays on Eigen.
#ifndef ARIADNE_TRAINER_FLOAT_PRODUCTS_H_
#define ARIADNE_TRAINER_FLOAT_PRODUCTS_H_

namespace ariadne::trainer {

// A row-major operand read as a(r, c) = data[r * row_stride + c * col_stride].
struct StridedOperand {
  const float* data;
  int row_stride;
  int col_stride;
};

// The transpose of a row-major rows x cols matrix, as a strided operand.
inline StridedOperand Transposed(const float* data, int cols) { return {data, 1, cols}; }
// A row-major matrix with `cols` columns, as a strided operand.
inline StridedOperand RowMajor(const float* data, int cols) { return {data, cols, 1}; }

enum class ProductOutput { kStore, kAccumulate };

// C (=|+=) A B for A m x k (strided), B k x cols row-major, C m x cols
// row-major. The kernels write whole blocks of 16 columns, so this takes only
// products whose `cols` is a multiple of 16 and returns false, touching
// nothing, for any other; the caller then computes it another way.
bool KernelProduct(StridedOperand a, int m, int k, const float* b, int cols, float* c,
                   ProductOutput mode);

// The same with B given as the transpose of a row-major cols x k matrix
// (a weight stored [out][in], used as in x out): B is transposed into a
// per-thread scratch first, which costs k x cols copies against the
// product's m x k x cols multiply-adds.
bool KernelProductTransposedB(StridedOperand a, int m, int k, const float* b_transposed, int cols,
                              float* c, ProductOutput mode);

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_FLOAT_PRODUCTS_H_
