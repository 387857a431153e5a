#include "trainer/layers.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "tests/trainer/gradient_check.h"

namespace ariadne::trainer {
namespace {

using testing::RandomVector;
using testing::WorstGradientError;

constexpr double kTolerance = 1e-6;

// Loss = sum(weights * y) for a layer's output y, so d loss / d y = weights.
double Dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

TEST(LayersTest, LinearGradientsMatchFiniteDifferences) {
  std::mt19937_64 rng(1);
  const int n = 5, in = 7, out = 4;
  auto x = RandomVector(n * in, rng), w = RandomVector(out * in, rng), b = RandomVector(out, rng);
  const auto r = RandomVector(n * out, rng);
  std::vector<double> y(n * out);
  auto loss = [&] {
    LinearForward(x.data(), n, in, w.data(), b.data(), out, y.data());
    return Dot(y, r);
  };
  std::vector<double> dx(x.size()), dw(w.size()), db(b.size());
  LinearBackward(x.data(), n, in, w.data(), out, r.data(), dx.data(), dw.data(), db.data());
  EXPECT_LT(WorstGradientError(x, dx, loss), kTolerance);
  EXPECT_LT(WorstGradientError(w, dw, loss), kTolerance);
  EXPECT_LT(WorstGradientError(b, db, loss), kTolerance);
}

TEST(LayersTest, MatMulAndHeadPackingGradientsMatchFiniteDifferences) {
  std::mt19937_64 rng(2);
  const int n = 6, d = 8, heads = 2;
  auto x = RandomVector(n * d, rng), w = RandomVector(d * d, rng);  // w as [heads][d][d / heads].
  const auto r = RandomVector(n * d, rng);
  std::vector<double> packed(d * d), y(n * d);
  auto loss = [&] {
    PackHeads(w.data(), heads, d, packed.data());
    MatMulForward(x.data(), n, d, packed.data(), d, y.data());
    return Dot(y, r);
  };
  loss();
  std::vector<double> dx(x.size()), dpacked(d * d), dw(w.size());
  MatMulBackward(x.data(), n, d, packed.data(), d, r.data(), dx.data(), dpacked.data());
  UnpackHeadsAdd(dpacked.data(), heads, d, dw.data());
  EXPECT_LT(WorstGradientError(x, dx, loss), kTolerance);
  EXPECT_LT(WorstGradientError(w, dw, loss), kTolerance);
}

TEST(LayersTest, LayerNormGradientsMatchFiniteDifferences) {
  std::mt19937_64 rng(3);
  const int n = 4, d = 9;
  auto x = RandomVector(n * d, rng, 3.0), gamma = RandomVector(d, rng), beta = RandomVector(d, rng);
  const auto r = RandomVector(n * d, rng);
  std::vector<double> xhat(n * d), rstd(n), y(n * d);
  auto loss = [&] {
    LayerNormForward(x.data(), n, d, gamma.data(), beta.data(), xhat.data(), rstd.data(), y.data());
    return Dot(y, r);
  };
  loss();
  std::vector<double> dx(x.size()), dgamma(d), dbeta(d);
  LayerNormBackward(xhat.data(), rstd.data(), n, d, gamma.data(), r.data(), dx.data(),
                    dgamma.data(), dbeta.data());
  EXPECT_LT(WorstGradientError(x, dx, loss), kTolerance);
  EXPECT_LT(WorstGradientError(gamma, dgamma, loss), kTolerance);
  EXPECT_LT(WorstGradientError(beta, dbeta, loss), kTolerance);
}

class TrainerNeighbourAttentionTest : public ::testing::TestWithParam<int> {};

// Head dimensions 4 (the generic loop) and 16 (the published one, unrolled).
TEST_P(TrainerNeighbourAttentionTest, GradientsMatchFiniteDifferences) {
  std::mt19937_64 rng(4);
  const int n = 7, heads = 2, d = heads * GetParam(), stride = 4;
  // Each node lists itself first, then up to 3 others (some lists shorter).
  std::vector<int32_t> lists(n * stride, 0);
  std::vector<uint8_t> counts(n);
  for (int i = 0; i < n; ++i) {
    const int count = 1 + i % stride;
    counts[i] = uint8_t(count);
    for (int j = 0; j < count; ++j) lists[i * stride + j] = (i + 2 * j) % n;
  }
  auto q = RandomVector(n * d, rng), k = RandomVector(n * d, rng), v = RandomVector(n * d, rng);
  const auto r = RandomVector(n * d, rng);
  std::vector<double> probs(n * heads * stride), out(n * d);
  const double scale = 1.0 / std::sqrt(double(d / heads));
  auto loss = [&] {
    NeighbourAttentionForward(q.data(), k.data(), v.data(), 0, n, d, heads, lists.data(),
                              counts.data(), stride, scale, probs.data(), out.data());
    return Dot(out, r);
  };
  loss();
  std::vector<double> dq(q.size()), dk(k.size()), dv(v.size());
  NeighbourAttentionBackward(q.data(), k.data(), v.data(), 0, n, d, heads, lists.data(),
                             counts.data(), stride, scale, probs.data(), r.data(), dq.data(),
                             dk.data(), dv.data());
  EXPECT_LT(WorstGradientError(q, dq, loss), kTolerance);
  EXPECT_LT(WorstGradientError(k, dk, loss), kTolerance);
  EXPECT_LT(WorstGradientError(v, dv, loss), kTolerance);
}

INSTANTIATE_TEST_SUITE_P(HeadDims, TrainerNeighbourAttentionTest, ::testing::Values(4, 16));

TEST(LayersTest, DenseAttentionGradientsMatchFiniteDifferences) {
  std::mt19937_64 rng(5);
  const int n = 6, d = 8, heads = 4;
  auto q = RandomVector(d, rng, 2.0), k = RandomVector(n * d, rng), v = RandomVector(n * d, rng);
  const auto r = RandomVector(d, rng);
  std::vector<double> probs(heads * n), out(d);
  const double scale = 1.0 / std::sqrt(double(d / heads));
  auto loss = [&] {
    DenseAttentionForward(q.data(), k.data(), v.data(), n, d, heads, scale, probs.data(),
                          out.data());
    return Dot(out, r);
  };
  loss();
  std::vector<double> dq(q.size()), dk(k.size()), dv(v.size());
  DenseAttentionBackward(q.data(), k.data(), v.data(), n, d, heads, scale, probs.data(), r.data(),
                         dq.data(), dk.data(), dv.data());
  EXPECT_LT(WorstGradientError(q, dq, loss), kTolerance);
  EXPECT_LT(WorstGradientError(k, dk, loss), kTolerance);
  EXPECT_LT(WorstGradientError(v, dv, loss), kTolerance);
}

TEST(LayersTest, ABrokenBackwardIsCaught) {
  // The check itself must be able to fail: a LayerNorm backward that forgets
  // the mean terms is off by far more than the tolerance.
  std::mt19937_64 rng(6);
  const int n = 2, d = 5;
  auto x = RandomVector(n * d, rng, 3.0), gamma = RandomVector(d, rng), beta = RandomVector(d, rng);
  const auto r = RandomVector(n * d, rng);
  std::vector<double> xhat(n * d), rstd(n), y(n * d);
  auto loss = [&] {
    LayerNormForward(x.data(), n, d, gamma.data(), beta.data(), xhat.data(), rstd.data(), y.data());
    return Dot(y, r);
  };
  loss();
  std::vector<double> naive(x.size());
  for (int i = 0; i < n; ++i) {
    for (int e = 0; e < d; ++e) naive[i * d + e] = rstd[i] * r[i * d + e] * gamma[e];
  }
  EXPECT_GT(WorstGradientError(x, naive, loss), 1e-3);
}

}  // namespace
}  // namespace ariadne::trainer
