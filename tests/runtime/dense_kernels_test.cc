// Each fast kernel of runtime/src/dense_kernels.h, in every instruction set
// this build holds and the CPU runs, against its reference.
#include "dense_kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace ariadne::internal {
namespace {

std::vector<float> Random(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<float> v(n);
  for (float& x : v) x = float(int(rng() % 2001) - 1000) / 1000.0f;
  return v;
}

// The kernel sets to test: those the CPU runs (the others are skipped, and
// the selection test says which the CPU lacks).
std::vector<const DenseKernels*> RunnableKernels() {
  std::vector<const DenseKernels*> out;
  for (const DenseKernels* k : CompiledDenseKernels()) {
    if (FindDenseKernels(k->name) == k) out.push_back(k);
  }
  return out;
}

TEST(DenseKernelsTest, TheBestRunnableSetIsChosen) {
  const auto compiled = CompiledDenseKernels();
  ASSERT_FALSE(compiled.empty());
  const auto runnable = RunnableKernels();
  ASSERT_FALSE(runnable.empty()) << "the last set (baseline or native) always runs";
  EXPECT_EQ(&BestDenseKernels(), runnable.front());
  EXPECT_EQ(runnable.back(), compiled.back());
  EXPECT_EQ(FindDenseKernels("no such set"), nullptr);
  std::string names;
  for (const DenseKernels* k : compiled) {
    names += std::string(k->name) + (FindDenseKernels(k->name) != nullptr ? " " : " (not run) ");
  }
  std::printf("kernel sets: %s\n", names.c_str());
#if defined(__x86_64__) && !defined(ARIADNE_TEST_NATIVE_KERNELS)
  // The portable x86-64 build holds the three sets, best first.
  ASSERT_EQ(compiled.size(), size_t(3));
  EXPECT_STREQ(compiled[0]->name, "avx512");
  EXPECT_STREQ(compiled[1]->name, "avx2");
  EXPECT_STREQ(compiled[2]->name, "baseline");
  EXPECT_EQ(FindDenseKernels("avx512") != nullptr, bool(__builtin_cpu_supports("avx512f") &&
                                                        __builtin_cpu_supports("avx512dq") &&
                                                        __builtin_cpu_supports("avx512bw") &&
                                                        __builtin_cpu_supports("avx512vl")));
  EXPECT_EQ(FindDenseKernels("avx2") != nullptr,
            bool(__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")));
#elif defined(__aarch64__) && !defined(ARIADNE_TEST_NATIVE_KERNELS)
  // NEON is part of ARMv8-A: one set, which every aarch64 CPU runs.
  ASSERT_EQ(compiled.size(), size_t(1));
  EXPECT_STREQ(compiled[0]->name, "neon");
  EXPECT_EQ(FindDenseKernels("neon"), compiled[0]);
#endif
}

struct GemmCase {
  int out, in, cols;
  bool transposed;  // Weights read with (row, column) strides (1, out) instead of (in, 1).
  GemmOutput mode;
};

class GemmTest : public ::testing::TestWithParam<GemmCase> {};

TEST_P(GemmTest, FastMatchesReference) {
  const GemmCase c = GetParam();
  const int ld = PaddedColumns(c.cols);
  const auto w = Random(size_t(c.out) * c.in, 1);
  const auto bias = Random(c.out, 2);
  const auto x = Random(size_t(c.in) * ld, 3);
  const StridedWeights sw = c.transposed ? StridedWeights{w.data(), 1, c.out}
                                         : StridedWeights{w.data(), c.in, 1};
  std::vector<float> reference = Random(size_t(c.out) * ld, 4);
  const std::vector<float> before = reference;
  GemmReference(sw, bias.data(), c.out, c.in, x.data(), ld, c.cols, reference.data(), ld, c.mode);
  for (const DenseKernels* kernels : RunnableKernels()) {
    std::vector<float> fast = before;
    kernels->gemm(sw, bias.data(), c.out, c.in, x.data(), ld, c.cols, fast.data(), ld, c.mode);
    double worst = 0.0;
    for (int o = 0; o < c.out; ++o) {
      for (int col = 0; col < c.cols; ++col) {
        const size_t i = size_t(o) * ld + col;
        worst = std::max(worst, double(std::abs(fast[i] - reference[i])));
      }
    }
    // Float32 accumulation against a double reference over `in` terms of |.| <= 1.
    EXPECT_LE(worst, 2e-6 * c.in) << kernels->name << ": out " << c.out << " in " << c.in
                                  << " cols " << c.cols;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, GemmTest,
    ::testing::Values(GemmCase{16, 128, 37, true, GemmOutput::kStore},         // one head's Q
                      GemmCase{128, 128, 360, true, GemmOutput::kAccumulate},  // w_out
                      GemmCase{512, 128, 50, false, GemmOutput::kStoreRelu},   // feed-forward 0
                      GemmCase{128, 512, 100, false, GemmOutput::kAccumulate}, // feed-forward 2
                      GemmCase{13, 7, 5, false, GemmOutput::kStore}));         // ragged tails

TEST(ProjectHeadsNodeMajorTest, FastMatchesReference) {
  const int heads = 8;
  const int in = 128;
  const int cols = 37;
  const int ld = PaddedColumns(cols);
  const auto w = Random(size_t(heads) * in * 16, 12);
  const auto x = Random(size_t(in) * ld, 13);
  std::vector<float> reference(size_t(ld) * heads * 16);
  ProjectHeadsNodeMajorReference(w.data(), heads, in, x.data(), ld, cols, reference.data(),
                                 heads * 16);
  for (const DenseKernels* kernels : RunnableKernels()) {
    std::vector<float> fast(reference.size());
    kernels->project_heads_node_major(w.data(), heads, in, x.data(), ld, cols, fast.data(),
                                      heads * 16);
    for (int c = 0; c < cols; ++c) {
      for (int o = 0; o < heads * 16; ++o) {
        ASSERT_NEAR(fast[size_t(c) * heads * 16 + o], reference[size_t(c) * heads * 16 + o],
                    2e-6 * in)
            << kernels->name;
      }
    }
  }
}

TEST(LayerNormColumnsTest, FastMatchesReference) {
  const int rows = 128;
  const int cols = 45;
  const int ld = PaddedColumns(cols);
  const auto x = Random(size_t(rows) * ld, 5);
  const auto gamma = Random(rows, 6);
  const auto beta = Random(rows, 7);
  std::vector<float> reference(x.size());
  LayerNormColumnsReference(x.data(), rows, ld, cols, gamma.data(), beta.data(), reference.data());
  for (const DenseKernels* kernels : RunnableKernels()) {
    std::vector<float> fast(x.size());
    kernels->layer_norm_columns(x.data(), rows, ld, cols, gamma.data(), beta.data(), fast.data());
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        ASSERT_NEAR(fast[size_t(r) * ld + c], reference[size_t(r) * ld + c], 1e-5) << kernels->name;
      }
    }
  }
}

TEST(NeighbourAttentionTest, FastMatchesReference) {
  const int d = 128;
  const int heads = 8;
  const int nodes = 50;
  const auto q = Random(size_t(nodes) * d, 9);
  const auto k = Random(size_t(nodes) * d, 10);
  const auto v = Random(size_t(nodes) * d, 11);
  for (const int count : {1, 5, 16, 20, 32, 40}) {
    std::vector<int32_t> list(count);
    for (int j = 0; j < count; ++j) list[j] = (j * 7 + 3) % nodes;
    std::vector<float> reference(d);
    NeighbourAttentionReference(q.data(), k.data(), v.data(), d, heads, list.data(), count, 0.25f,
                                reference.data());
    for (const DenseKernels* kernels : RunnableKernels()) {
      std::vector<float> fast(d);
      kernels->neighbour_attention(q.data(), k.data(), v.data(), d, heads, list.data(), count,
                                   0.25f, fast.data());
      for (int e = 0; e < d; ++e) {
        ASSERT_NEAR(fast[e], reference[e], 1e-5) << kernels->name << " " << count << " " << e;
      }
    }
  }
}

TEST(TransposeTest, RoundTrip) {
  const int rows = 19;
  const int cols = 33;
  for (const DenseKernels* kernels : RunnableKernels()) {
    // Whole 16 x 16 tiles (the gather path) and ragged edges.
    for (const int r : {rows, 32}) {
      std::vector<float> t(size_t(cols) * r);
      std::vector<float> back(size_t(r) * 48, 0.0f);
      const auto xr = Random(size_t(r) * 48, 8);
      kernels->transpose(xr.data(), r, cols, 48, t.data(), r);
      EXPECT_EQ(t[size_t(5) * r + 3], xr[size_t(3) * 48 + 5]) << kernels->name;
      kernels->transpose(t.data(), cols, r, r, back.data(), 48);
      for (int i = 0; i < r; ++i) {
        for (int c = 0; c < cols; ++c) {
          ASSERT_EQ(back[size_t(i) * 48 + c], xr[size_t(i) * 48 + c]) << kernels->name;
        }
      }
    }
  }
}

}  // namespace
}  // namespace ariadne::internal
