// Each fast kernel of runtime/src/dense_kernels.h, in every instruction set
// this build holds and the CPU runs, against its reference.
#include "dense_kernels.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <utility>
#include <vector>

#if defined(__aarch64__)
#include <asm/hwcap.h>
#include <sys/auxv.h>
#endif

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
  // The portable x86-64 build holds the six sets, best first.
  ASSERT_EQ(compiled.size(), size_t(6));
  EXPECT_STREQ(compiled[0]->name, "avx512bf16");
  EXPECT_STREQ(compiled[1]->name, "avx512vnni");
  EXPECT_STREQ(compiled[2]->name, "avx512");
  EXPECT_STREQ(compiled[3]->name, "avxvnni");
  EXPECT_STREQ(compiled[4]->name, "avx2");
  EXPECT_STREQ(compiled[5]->name, "baseline");
  for (const DenseKernels* k : compiled) {
    EXPECT_EQ(k->bf16_native, std::string(k->name) == "avx512bf16") << k->name;
  }
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  const bool avx512 = avx2 && __builtin_cpu_supports("avx512f") &&
                      __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw") &&
                      __builtin_cpu_supports("avx512vl");
  const bool vnni = avx512 && __builtin_cpu_supports("avx512vnni");
  EXPECT_EQ(FindDenseKernels("avx512bf16") != nullptr,
            vnni && __builtin_cpu_supports("avx512bf16"));
  EXPECT_EQ(FindDenseKernels("avx512vnni") != nullptr, vnni);
  EXPECT_EQ(FindDenseKernels("avx512") != nullptr, avx512);
  EXPECT_EQ(FindDenseKernels("avxvnni") != nullptr, avx2 && __builtin_cpu_supports("avxvnni"));
  EXPECT_EQ(FindDenseKernels("avx2") != nullptr, avx2);
#elif defined(__aarch64__) && !defined(ARIADNE_TEST_NATIVE_KERNELS)
  // NEON is part of ARMv8-A, which every aarch64 CPU runs; the dot-product
  // extension where HWCAP_ASIMDDP says so.
  ASSERT_EQ(compiled.size(), size_t(2));
  EXPECT_STREQ(compiled[0]->name, "neondot");
  EXPECT_STREQ(compiled[1]->name, "neon");
  EXPECT_EQ(FindDenseKernels("neon"), compiled[1]);
  EXPECT_EQ(FindDenseKernels("neondot") != nullptr, (getauxval(AT_HWCAP) & HWCAP_ASIMDDP) != 0);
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

// The decoder's shapes (feed-forward in and out, a head's keys, the
// attention-weighted mean over 100 nodes of a wider row), and ragged ones:
// rows not a multiple of four, inputs not of 16, with and without a bias.
TEST(MatVecTest, FastMatchesReference) {
  struct Case {
    int out, in, ld_w;
    bool bias;
  };
  for (const Case c :
       {Case{512, 128, 128, true}, Case{128, 512, 512, true}, Case{128, 16, 16, false},
        Case{128, 100, 112, false}, Case{13, 7, 9, true}, Case{3, 40, 40, false}}) {
    const auto w = Random(size_t(c.out) * c.ld_w, 51);
    const auto x = Random(c.in, 52);
    const auto bias = Random(c.out, 53);
    const float* b = c.bias ? bias.data() : nullptr;
    std::vector<float> reference(c.out);
    MatVecReference(w.data(), c.ld_w, b, c.out, c.in, x.data(), reference.data());
    for (const DenseKernels* kernels : RunnableKernels()) {
      std::vector<float> fast(c.out, -7.0f);
      kernels->mat_vec(w.data(), c.ld_w, b, c.out, c.in, x.data(), fast.data());
      for (int o = 0; o < c.out; ++o) {
        ASSERT_NEAR(fast[o], reference[o], 1e-5 * (1 + c.in))
            << kernels->name << " out " << c.out << " in " << c.in << " row " << o;
      }
    }
  }
}

// Int8 weights in [-128, 127] (the file's range; the quantiser writes +-127).
std::vector<int8_t> RandomS8(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<int8_t> v(n);
  for (int8_t& x : v) x = int8_t(int(rng() % 256) - 128);
  return v;
}

TEST(QuantiseColumnsTest, EachColumnToItsLargestAndThePaddingToZero) {
  const int in = 7, cols = 20, ld = PaddedColumns(cols);
  auto x = Random(size_t(in) * ld, 21);
  for (int p = 0; p < in; ++p) x[size_t(p) * ld + 3] = 0.0f;  // A column of zeros.
  // Columns too small for 127 / max (a subnormal, and one just above
  // kSmallestQuantisedTop's float, still too small to matter): zeros, or
  // the bytes of a finite inverse, the same in every set.
  for (int p = 0; p < in; ++p) x[size_t(p) * ld + 7] = p == 1 ? -1e-39f : 1e-40f;
  for (int p = 0; p < in; ++p) x[size_t(p) * ld + 8] = p == 4 ? 4e-37f : 1e-37f;
  x[size_t(2) * ld + 5] = -2.5f;                              // Column 5's largest.
  std::vector<int8_t> packed(size_t(PaddedDepth(in)) * ld, 99);
  std::vector<float> scales(ld, -1.0f);
  QuantiseColumnsReference(x.data(), in, ld, cols, packed.data(), scales.data());
  // Every set's copy writes the same bytes and scales.
  for (const DenseKernels* kernels : RunnableKernels()) {
    std::vector<int8_t> fast(packed.size(), 99);
    std::vector<float> fast_scales(ld, -1.0f);
    kernels->quantise_columns(x.data(), in, ld, cols, fast.data(), fast_scales.data());
    EXPECT_EQ(fast, packed) << kernels->name;
    EXPECT_EQ(std::memcmp(fast_scales.data(), scales.data(), ld * sizeof(float)), 0)
        << kernels->name;
  }
  const auto q = [&](int p, int c) { return packed[PackedS8Index(p, c, ld)]; };
  EXPECT_EQ(scales[3], 0.0f);
  for (int p = 0; p < in; ++p) EXPECT_EQ(q(p, 7), 0) << p;
  EXPECT_EQ(q(4, 8), 127);
  EXPECT_FLOAT_EQ(scales[5], 2.5f / 127.0f);
  EXPECT_EQ(q(2, 5), -127);
  for (int c = 0; c < ld; ++c) {
    for (int p = 0; p < PaddedDepth(in); ++p) {
      if (p >= in) {
        EXPECT_EQ(q(p, c), 0) << "depth padding at " << p << ", " << c;
        continue;
      }
      EXPECT_GE(q(p, c), -127);
      EXPECT_NEAR(q(p, c) * scales[c], x[size_t(p) * ld + c], 0.5f * scales[c] + 1e-7f)
          << p << ", " << c;
    }
  }
}

// The network's node-major projections: the nodes' groups of four bytes
// turned node by node (transpose, moving 32-bit words as floats) and the
// product taken with the nodes as the weight-side rows and the weights'
// channels as columns give the column product transposed, to the bit. The
// weights are in [-127, 127], as the network takes this path only then:
// AVX2's sign trick cannot negate a -128 on the column side.
TEST(GemmS8Test, SwappedOperandsGiveTheTransposeToTheBit) {
  const int out = 32, in = 64, cols = 40, ld = PaddedColumns(cols), words = in / kDepthGroup;
  auto w = RandomS8(size_t(out) * in, 41);
  for (int8_t& q : w) q = std::max<int8_t>(q, -127);
  std::vector<int32_t> w_sums(out, 0);
  std::vector<int8_t> w_columns(size_t(out) * in);
  for (int o = 0; o < out; ++o) {
    for (int p = 0; p < in; ++p) {
      w_sums[o] += w[size_t(o) * in + p];
      w_columns[PackedS8Index(p, o, out)] = w[size_t(o) * in + p];
    }
  }
  auto w_scales = Random(out, 42);
  for (float& s : w_scales) s = std::abs(s) / 64.0f + 1e-3f;
  const auto x = Random(size_t(in) * ld, 43);
  for (const DenseKernels* kernels : RunnableKernels()) {
    std::vector<int8_t> packed(size_t(in) * ld);
    std::vector<float> x_scales(ld);
    kernels->quantise_columns(x.data(), in, ld, cols, packed.data(), x_scales.data());
    std::vector<float> by_channel(size_t(out) * ld);
    kernels->gemm_s8(w.data(), w_scales.data(), w_sums.data(), nullptr, out, in, packed.data(),
                     x_scales.data(), ld, cols, by_channel.data(), ld, GemmOutput::kStore);
    std::vector<int8_t> rows(size_t(ld) * in);
    kernels->transpose(reinterpret_cast<const float*>(packed.data()), words, ld, ld,
                       reinterpret_cast<float*>(rows.data()), words);
    std::vector<int32_t> row_sums(ld, 0);
    for (int c = 0; c < ld; ++c) {
      for (int p = 0; p < in; ++p) {
        row_sums[c] += rows[size_t(c) * in + p];
        ASSERT_EQ(rows[size_t(c) * in + p], packed[PackedS8Index(p, c, ld)]);
      }
    }
    std::vector<float> by_node(size_t(ld) * out);
    kernels->gemm_s8(rows.data(), x_scales.data(), row_sums.data(), nullptr, ld, in,
                     w_columns.data(), w_scales.data(), out, out, by_node.data(), out,
                     GemmOutput::kStore);
    int differ = 0;
    for (int c = 0; c < cols; ++c) {
      for (int o = 0; o < out; ++o) {
        differ += std::memcmp(&by_node[size_t(c) * out + o], &by_channel[size_t(o) * ld + c],
                              sizeof(float)) != 0;
      }
    }
    EXPECT_EQ(differ, 0) << kernels->name;
  }
}

struct GemmS8Case {
  int out, in, cols;
  GemmOutput mode;
};

class GemmS8Test : public ::testing::TestWithParam<GemmS8Case> {};

// The int8 product of every set is the reference's to the bit (integer sums,
// one fma), and within the quantisation's error of the float product.
TEST_P(GemmS8Test, FastIsTheReferenceToTheBit) {
  const GemmS8Case c = GetParam();
  const int ld = PaddedColumns(c.cols);
  const auto w = RandomS8(size_t(c.out) * c.in, 31);
  std::vector<int32_t> sums(c.out, 0);
  for (int o = 0; o < c.out; ++o) {
    for (int p = 0; p < c.in; ++p) sums[o] += w[size_t(o) * c.in + p];
  }
  auto w_scales = Random(c.out, 32);
  for (float& s : w_scales) s = std::abs(s) / 64.0f + 1e-3f;
  const auto bias = Random(c.out, 33);
  const auto x = Random(size_t(c.in) * ld, 34);
  std::vector<int8_t> packed(size_t(PaddedDepth(c.in)) * ld);
  std::vector<float> x_scales(ld);
  QuantiseColumnsReference(x.data(), c.in, ld, c.cols, packed.data(), x_scales.data());
  std::vector<float> reference = Random(size_t(c.out) * ld, 35);
  const std::vector<float> before = reference;
  GemmS8Reference(w.data(), w_scales.data(), sums.data(), bias.data(), c.out, c.in, packed.data(),
                  x_scales.data(), ld, c.cols, reference.data(), ld, c.mode);
  for (const DenseKernels* kernels : RunnableKernels()) {
    std::vector<int8_t> fast_packed(packed.size());
    std::vector<float> fast_scales(ld);
    kernels->quantise_columns(x.data(), c.in, ld, c.cols, fast_packed.data(), fast_scales.data());
    EXPECT_EQ(fast_packed, packed) << kernels->name;
    EXPECT_EQ(fast_scales, x_scales) << kernels->name;
    std::vector<float> fast = before;
    kernels->gemm_s8(w.data(), w_scales.data(), sums.data(), bias.data(), c.out, c.in,
                     packed.data(), x_scales.data(), ld, c.cols, fast.data(), ld, c.mode);
    int differ = 0;
    for (int o = 0; o < c.out; ++o) {
      for (int col = 0; col < c.cols; ++col) {
        const size_t i = size_t(o) * ld + col;
        differ += std::memcmp(&fast[i], &reference[i], sizeof(float)) != 0;
      }
    }
    EXPECT_EQ(differ, 0) << kernels->name << ": out " << c.out << " in " << c.in << " cols "
                         << c.cols;
  }
  // Against the float product of the dequantised weights and the float x.
  std::vector<float> wf(w.size());
  for (int o = 0; o < c.out; ++o) {
    for (int p = 0; p < c.in; ++p) wf[size_t(o) * c.in + p] = w_scales[o] * w[size_t(o) * c.in + p];
  }
  std::vector<float> exact = before;
  GemmReference({wf.data(), c.in, 1}, bias.data(), c.out, c.in, x.data(), ld, c.cols, exact.data(),
                ld, c.mode);
  for (int o = 0; o < c.out; ++o) {
    double bound = 0.0;  // Each x off by at most half its column's step.
    for (int p = 0; p < c.in; ++p) bound += std::abs(wf[size_t(o) * c.in + p]);
    for (int col = 0; col < c.cols; ++col) {
      const size_t i = size_t(o) * ld + col;
      ASSERT_NEAR(reference[i], exact[i], 0.5 * x_scales[col] * bound + 1e-4) << o << ", " << col;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, GemmS8Test,
    ::testing::Values(GemmS8Case{512, 128, 50, GemmOutput::kStoreRelu},    // feed-forward 0
                      GemmS8Case{128, 512, 100, GemmOutput::kAccumulate},  // feed-forward 2
                      GemmS8Case{256, 64, 360, GemmOutput::kStore},        // fast sizes, full
                      GemmS8Case{13, 8, 5, GemmOutput::kStore}));          // ragged tails

// float32 to bfloat16 bits by truncation, for weights of a test.
std::vector<uint16_t> TruncatedBf16(const std::vector<float>& v) {
  std::vector<uint16_t> out(v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    uint32_t bits;
    std::memcpy(&bits, &v[i], sizeof bits);
    out[i] = uint16_t(bits >> 16);
  }
  return out;
}

float Bf16Value(uint16_t b) {
  const uint32_t bits = uint32_t(b) << 16;
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

class GemmBf16Test : public ::testing::TestWithParam<GemmS8Case> {};

// Every set packs the same bits, and its bfloat16 product is the
// reference's to the bit (with AVX-512 BF16: vdpbf16ps).
TEST_P(GemmBf16Test, FastIsTheReferenceToTheBit) {
  const GemmS8Case c = GetParam();
  const int ld = PaddedColumns(c.cols);
  const std::vector<uint16_t> w = TruncatedBf16(Random(size_t(c.out) * c.in, 41));
  const auto bias = Random(c.out, 42);
  const auto x = Random(size_t(c.in) * ld, 43);
  std::vector<uint16_t> packed(size_t(PaddedPairs(c.in)) * ld, 7);
  PackColumnsBf16Reference(x.data(), c.in, ld, c.cols, packed.data());
  for (int col = 0; col < c.cols; ++col) {
    for (int p = 0; p < c.in; ++p) {
      const float v = x[size_t(p) * ld + col];
      const float b = Bf16Value(packed[(size_t(p / 2) * ld + col) * 2 + p % 2]);
      ASSERT_LE(std::abs(b - v), std::abs(v) / 256.0f) << p << ", " << col;  // 8 bits kept.
    }
  }
  std::vector<float> reference = Random(size_t(c.out) * ld, 44);
  const std::vector<float> before = reference;
  GemmBf16Reference(w.data(), bias.data(), c.out, c.in, packed.data(), ld, c.cols, reference.data(),
                    ld, c.mode);
  for (const DenseKernels* kernels : RunnableKernels()) {
    std::vector<uint16_t> fast_packed(packed.size(), 7);
    kernels->pack_columns_bf16(x.data(), c.in, ld, c.cols, fast_packed.data());
    EXPECT_EQ(fast_packed, packed) << kernels->name;
    std::vector<float> fast = before;
    kernels->gemm_bf16(w.data(), bias.data(), c.out, c.in, packed.data(), ld, c.cols, fast.data(),
                       ld, c.mode);
    double worst = 0.0;
    int differ = 0;
    for (int o = 0; o < c.out; ++o) {
      for (int col = 0; col < c.cols; ++col) {
        const size_t i = size_t(o) * ld + col;
        worst = std::max(worst, double(std::abs(fast[i] - reference[i])));
        differ += fast[i] != reference[i];
      }
    }
    // Exact products, the same order of adds: the same floats.
    EXPECT_EQ(differ, 0) << kernels->name << ": largest difference " << worst;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, GemmBf16Test,
    ::testing::Values(GemmS8Case{512, 128, 50, GemmOutput::kStoreRelu},
                      GemmS8Case{128, 512, 100, GemmOutput::kAccumulate},
                      GemmS8Case{13, 6, 5, GemmOutput::kStore},     // ragged tails
                      GemmS8Case{16, 7, 20, GemmOutput::kStore}));  // an odd depth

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

// The published sizes (d 128, 8 heads), the shipped fast ones (d 64, 4) and
// one the fast paths do not take; lists shorter than, equal to and longer
// than a 16-neighbour chunk, and lists that repeat a node.
TEST(NeighbourAttentionTest, FastMatchesReference) {
  const int nodes = 50;
  for (const auto [d, heads] : {std::pair{128, 8}, std::pair{64, 4}, std::pair{32, 4}}) {
    const auto q = Random(size_t(nodes) * d, 9);
    const auto k = Random(size_t(nodes) * d, 10);
    const auto v = Random(size_t(nodes) * d, 11);
    for (const int count : {1, 5, 16, 17, 20, 32, 40, 70}) {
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
          ASSERT_NEAR(fast[e], reference[e], 1e-5)
              << kernels->name << " d " << d << " count " << count << " " << e;
        }
      }
    }
  }
}

TEST(TransposeTest, RoundTrip) {
  const int rows = 19;
  const int cols = 33;
  for (const DenseKernels* kernels : RunnableKernels()) {
    // Whole 16 x 16 tiles (the register path) and ragged edges.
    for (const int r : {rows, 32}) {
      std::vector<float> t(size_t(cols) * r);
      std::vector<float> back(size_t(r) * 48, 0.0f);
      const auto xr = Random(size_t(r) * 48, 8);
      kernels->transpose(xr.data(), r, cols, 48, t.data(), r);
      for (int i = 0; i < r; ++i) {
        for (int c = 0; c < cols; ++c) {
          ASSERT_EQ(t[size_t(c) * r + i], xr[size_t(i) * 48 + c])
              << kernels->name << ": row " << i << ", column " << c;
        }
      }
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
