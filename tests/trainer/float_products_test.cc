#include "trainer/float_products.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "trainer/layers.h"

namespace ariadne::trainer {
namespace {

std::vector<float> Random(size_t count, std::mt19937_64& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> v(count);
  for (float& x : v) x = u(rng);
  return v;
}

std::vector<double> AsDouble(const std::vector<float>& v) { return {v.begin(), v.end()}; }

// The largest |a - b| over the entries, relative to the largest |b| (so one
// scale fits products of any depth).
double WorstRelativeError(const std::vector<float>& a, const std::vector<double>& b) {
  double worst = 0.0, scale = 1e-30;
  for (double x : b) scale = std::max(scale, std::abs(x));
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
  return worst / scale;
}

// Float rounding of sums of up to a few thousand products of [-1, 1] values.
constexpr double kFloatTolerance = 1e-5;

TEST(FloatProductsTest, StridedProductsMatchTheirDefinitionOverSeveralDepthPasses) {
  std::mt19937_64 rng(1);
  const int m = 19, k = 1100, cols = 48;  // k spans three passes of the depth blocking.
  const auto a = Random(size_t(m) * k, rng), b = Random(size_t(k) * cols, rng);
  const auto c0 = Random(size_t(m) * cols, rng);
  for (bool transposed : {false, true}) {
    // The same A, stored as m x k row-major or as its k x m transpose.
    std::vector<float> stored(a.size());
    for (int r = 0; r < m; ++r) {
      for (int p = 0; p < k; ++p)
        stored[transposed ? size_t(p) * m + r : size_t(r) * k + p] = a[size_t(r) * k + p];
    }
    const StridedOperand operand =
        transposed ? Transposed(stored.data(), m) : RowMajor(stored.data(), k);
    for (ProductOutput mode : {ProductOutput::kStore, ProductOutput::kAccumulate}) {
      std::vector<double> expected(c0.begin(), c0.end());
      for (int r = 0; r < m; ++r) {
        for (int c = 0; c < cols; ++c) {
          double s = 0.0;
          for (int p = 0; p < k; ++p) s += double(a[size_t(r) * k + p]) * b[size_t(p) * cols + c];
          expected[size_t(r) * cols + c] =
              (mode == ProductOutput::kAccumulate ? c0[size_t(r) * cols + c] : 0.0) + s;
        }
      }
      std::vector<float> c = c0;
      ASSERT_TRUE(KernelProduct(operand, m, k, b.data(), cols, c.data(), mode));
      EXPECT_LT(WorstRelativeError(c, expected), kFloatTolerance)
          << (transposed ? "transposed A, " : "row-major A, ")
          << (mode == ProductOutput::kStore ? "store" : "accumulate");
    }
  }
}

TEST(FloatProductsTest, AWidthOffTheKernelsBlocksIsRefusedUntouched) {
  std::mt19937_64 rng(2);
  const int m = 5, k = 8, cols = 40;
  const auto a = Random(size_t(m) * k, rng), b = Random(size_t(k) * cols, rng);
  std::vector<float> c(size_t(m) * cols, 7.0f);
  EXPECT_FALSE(
      KernelProduct(RowMajor(a.data(), k), m, k, b.data(), cols, c.data(), ProductOutput::kStore));
  EXPECT_FALSE(KernelProductTransposedB(RowMajor(a.data(), k), m, k, b.data(), cols, c.data(),
                                        ProductOutput::kStore));
  for (float x : c) ASSERT_EQ(x, 7.0f);
}

// The float layers (the kernels where the width allows, Eigen elsewhere)
// against the double ones, which the gradient checks of layers_test.cc hold
// to finite differences. Widths of 48 take the kernels, 20 and 7 Eigen.
struct Shape {
  int n, in, out;
};

class FloatLayersTest : public ::testing::TestWithParam<Shape> {};

TEST_P(FloatLayersTest, LinearAndMatMulAgreeWithTheDoubleLayers) {
  const auto [n, in, out] = GetParam();
  std::mt19937_64 rng(3);
  const auto x = Random(size_t(n) * in, rng), w = Random(size_t(out) * in, rng);
  const auto b = Random(out, rng), dy = Random(size_t(n) * out, rng);
  const auto old_y = Random(size_t(n) * out, rng), old_dx = Random(size_t(n) * in, rng);
  const auto old_dw = Random(w.size(), rng), old_db = Random(out, rng);
  const auto xd = AsDouble(x), wd = AsDouble(w), bd = AsDouble(b), dyd = AsDouble(dy);

  for (ProductOutput mode : {ProductOutput::kStore, ProductOutput::kAccumulate}) {
    std::vector<float> y = old_y;
    std::vector<double> yd = AsDouble(old_y);
    LinearForward(x.data(), n, in, w.data(), b.data(), out, y.data(), mode);
    LinearForward(xd.data(), n, in, wd.data(), bd.data(), out, yd.data(), mode);
    EXPECT_LT(WorstRelativeError(y, yd), kFloatTolerance) << "LinearForward";
    y = old_y;
    yd = AsDouble(old_y);
    MatMulForward(x.data(), n, in, w.data(), out, y.data(), mode);  // w read as [in][out].
    MatMulForward(xd.data(), n, in, wd.data(), out, yd.data(), mode);
    EXPECT_LT(WorstRelativeError(y, yd), kFloatTolerance) << "MatMulForward";
  }
  for (InputGradient mode : {InputGradient::kOverwrite, InputGradient::kAdd}) {
    std::vector<float> dx = old_dx, dw = old_dw, db = old_db;
    std::vector<double> dxd = AsDouble(old_dx), dwd = AsDouble(old_dw), dbd = AsDouble(old_db);
    LinearBackward(x.data(), n, in, w.data(), out, dy.data(), dx.data(), dw.data(), db.data(),
                   mode);
    LinearBackward(xd.data(), n, in, wd.data(), out, dyd.data(), dxd.data(), dwd.data(), dbd.data(),
                   mode);
    EXPECT_LT(WorstRelativeError(dx, dxd), kFloatTolerance) << "LinearBackward dx";
    EXPECT_LT(WorstRelativeError(dw, dwd), kFloatTolerance) << "LinearBackward dw";
    EXPECT_LT(WorstRelativeError(db, dbd), kFloatTolerance) << "LinearBackward db";
    dx = old_dx, dw = old_dw;
    dxd = AsDouble(old_dx), dwd = AsDouble(old_dw);
    MatMulBackward(x.data(), n, in, w.data(), out, dy.data(), dx.data(), dw.data(), mode);
    MatMulBackward(xd.data(), n, in, wd.data(), out, dyd.data(), dxd.data(), dwd.data(), mode);
    EXPECT_LT(WorstRelativeError(dx, dxd), kFloatTolerance) << "MatMulBackward dx";
    EXPECT_LT(WorstRelativeError(dw, dwd), kFloatTolerance) << "MatMulBackward dw";
  }
}

INSTANTIATE_TEST_SUITE_P(Widths, FloatLayersTest,
                         ::testing::Values(Shape{37, 48, 48},  // every product on the kernels
                                           Shape{600, 32,
                                                 16},  // weight gradients of two depth passes
                                           Shape{23, 20, 48},  // some on the kernels, some on Eigen
                                           Shape{11, 7, 20}),  // every product on Eigen
                         [](const ::testing::TestParamInfo<Shape>& info) {
                           const Shape& s = info.param;
                           return "n" + std::to_string(s.n) + "_in" + std::to_string(s.in) +
                                  "_out" + std::to_string(s.out);
                         });

}  // namespace
}  // namespace ariadne::trainer
