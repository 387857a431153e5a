// The reference kernels, and the choice of the fast ones
// (dense_kernels_target.cc) for the CPU at hand.
#include "dense_kernels.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#if defined(ARIADNE_KERNELS_X86)
#include <cpuid.h>
#endif
#if defined(ARIADNE_KERNELS_AARCH64)
#include <asm/hwcap.h>
#include <sys/auxv.h>
#endif

namespace ariadne::internal {

// Each copy's table, from dense_kernels_target.cc.
#define ARIADNE_DECLARE_KERNELS(target) \
  namespace target {                    \
  extern const DenseKernels kKernels;   \
  }
#if defined(ARIADNE_KERNELS_X86)
ARIADNE_DECLARE_KERNELS(baseline)
ARIADNE_DECLARE_KERNELS(avx2)
ARIADNE_DECLARE_KERNELS(avxvnni)
ARIADNE_DECLARE_KERNELS(avx512)
ARIADNE_DECLARE_KERNELS(avx512vnni)
ARIADNE_DECLARE_KERNELS(avx512bf16)
#elif defined(ARIADNE_KERNELS_AARCH64)
ARIADNE_DECLARE_KERNELS(neon)
ARIADNE_DECLARE_KERNELS(neondot)
#elif defined(ARIADNE_KERNELS_NATIVE)
ARIADNE_DECLARE_KERNELS(native)
#else
ARIADNE_DECLARE_KERNELS(baseline)
#endif
#undef ARIADNE_DECLARE_KERNELS

namespace {


// Best first.
const DenseKernels* const kCompiled[] = {
#if defined(ARIADNE_KERNELS_X86)
    &avx512bf16::kKernels,  // Best first.
    &avx512vnni::kKernels, &avx512::kKernels,   &avxvnni::kKernels,
    &avx2::kKernels,       &baseline::kKernels,
#elif defined(ARIADNE_KERNELS_AARCH64)
    &neondot::kKernels,
    &neon::kKernels,
#elif defined(ARIADNE_KERNELS_NATIVE)
    &native::kKernels,
#else
    &baseline::kKernels,
#endif
};

#if defined(ARIADNE_KERNELS_X86)
// CPUID leaf 7, subleaf 1, EAX: AVX-VNNI is bit 4, AVX512_BF16 bit 5. Read
// here because clang 14's __builtin_cpu_supports knows neither name.
bool CpuidLeaf7Subleaf1Eax(int bit) {
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (!__get_cpuid_count(7, 1, &eax, &ebx, &ecx, &edx)) return false;
  return (eax >> bit) & 1u;
}
#endif

bool CpuRuns(const DenseKernels& kernels) {
#if defined(ARIADNE_KERNELS_X86)
  // The instruction sets the copies are compiled for (runtime/CMakeLists.txt);
  // __builtin_cpu_supports also checks that the OS saves the wider registers.
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  const bool avx512 = avx2 && __builtin_cpu_supports("avx512f") &&
                      __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw") &&
                      __builtin_cpu_supports("avx512vl");
  const bool vnni = avx512 && __builtin_cpu_supports("avx512vnni");
  if (std::strcmp(kernels.name, "avx512bf16") == 0) {
    return vnni && CpuidLeaf7Subleaf1Eax(5);
  }
  if (std::strcmp(kernels.name, "avx512vnni") == 0) return vnni;
  if (std::strcmp(kernels.name, "avx512") == 0) return avx512;
  if (std::strcmp(kernels.name, "avxvnni") == 0) return avx2 && CpuidLeaf7Subleaf1Eax(4);
  if (std::strcmp(kernels.name, "avx2") == 0) return avx2;
#endif
#if defined(ARIADNE_KERNELS_AARCH64)
  // The dot-product extension (sdot) is ARMv8.2's, optional before 8.4.
  if (std::strcmp(kernels.name, "neondot") == 0) return (getauxval(AT_HWCAP) & HWCAP_ASIMDDP) != 0;
#endif
  (void)kernels;
  return true;  // Baseline, NEON (every aarch64 CPU), or native: built for this machine.
}

}  // namespace

std::span<const DenseKernels* const> CompiledDenseKernels() { return kCompiled; }

const DenseKernels* FindDenseKernels(const char* name) {
  for (const DenseKernels* k : kCompiled) {
    if (std::strcmp(k->name, name) == 0) return CpuRuns(*k) ? k : nullptr;
  }
  return nullptr;
}

const DenseKernels& BestDenseKernels() {
  // Chosen once; a function-local static is thread-safe and costs nothing after.
  static const DenseKernels* const best = [] {
    for (const DenseKernels* k : kCompiled) {
      if (CpuRuns(*k)) return k;
    }
    return kCompiled[std::size(kCompiled) - 1];
  }();
  return *best;
}

void GemmReference(StridedWeights w, const float* bias, int out, int in, const float* x,
                   int ld_x, int cols, float* y, int ld_y, GemmOutput mode) {
  for (int o = 0; o < out; ++o) {
    for (int c = 0; c < cols; ++c) {
      double acc = bias ? bias[o] : 0.0;
      for (int p = 0; p < in; ++p) {
        acc += double(w.w[size_t(o) * w.row_stride + size_t(p) * w.col_stride]) *
               x[size_t(p) * ld_x + c];
      }
      float& out_value = y[size_t(o) * ld_y + c];
      out_value = FinishGemm(float(acc), mode, out_value);
    }
  }
}

void ProjectHeadsNodeMajorReference(const float* w, int heads, int in, const float* x, int ld_x,
                                    int cols, float* y, int ld_y) {
  for (int c = 0; c < cols; ++c) {
    for (int h = 0; h < heads; ++h) {
      for (int t = 0; t < 16; ++t) {
        double acc = 0.0;
        for (int p = 0; p < in; ++p) acc += double(w[(size_t(h) * in + p) * 16 + t]) * x[size_t(p) * ld_x + c];
        y[size_t(c) * ld_y + h * 16 + t] = float(acc);
      }
    }
  }
}

void LayerNormColumnsReference(const float* x, int rows, int ld, int cols, const float* gamma,
                               const float* beta, float* y) {
  for (int c = 0; c < cols; ++c) {
    double mean = 0.0;
    for (int r = 0; r < rows; ++r) mean += x[size_t(r) * ld + c];
    mean /= rows;
    double var = 0.0;
    for (int r = 0; r < rows; ++r) {
      const double d = x[size_t(r) * ld + c] - mean;
      var += d * d;
    }
    const double inv = 1.0 / std::sqrt(var / rows + kLayerNormEps);
    for (int r = 0; r < rows; ++r) {
      y[size_t(r) * ld + c] = float((x[size_t(r) * ld + c] - mean) * inv * gamma[r] + beta[r]);
    }
  }
}

void MatVecReference(const float* w, int ld_w, const float* bias, int out, int in, const float* x,
                     float* y) {
  for (int o = 0; o < out; ++o) {
    double acc = bias != nullptr ? bias[o] : 0.0;
    for (int p = 0; p < in; ++p) acc += double(w[size_t(o) * ld_w + p]) * x[p];
    y[o] = float(acc);
  }
}

void NeighbourAttentionReference(const float* query, const float* keys, const float* values,
                                 int d, int heads, const int32_t* list, int count, float scale,
                                 float* out) {
  const int dh = d / heads;
  float scores[256];
  for (int h = 0; h < heads; ++h) {
    const float* qh = query + h * dh;
    float top = -INFINITY;
    for (int j = 0; j < count; ++j) {
      const float* kj = keys + size_t(list[j]) * d + h * dh;
      float dot = 0.0f;
      for (int t = 0; t < dh; ++t) dot += qh[t] * kj[t];
      scores[j] = scale * dot;
      top = std::max(top, scores[j]);
    }
    float sum = 0.0f;
    for (int j = 0; j < count; ++j) sum += (scores[j] = std::exp(scores[j] - top));
    float* oh = out + h * dh;
    for (int t = 0; t < dh; ++t) oh[t] = 0.0f;
    for (int j = 0; j < count; ++j) {
      const float p = scores[j] / sum;
      const float* vj = values + size_t(list[j]) * d + h * dh;
      for (int t = 0; t < dh; ++t) oh[t] += p * vj[t];
    }
  }
}

void QuantiseColumnsReference(const float* x, int in, int ld_x, int cols, int8_t* packed,
                              float* scales) {
  // Blocks of 16 columns, so that every loop runs along a row.
  const int padded = PaddedColumns(cols);
  const int groups = PaddedDepth(in) / kDepthGroup;
  for (int c0 = 0; c0 < padded; c0 += kColumnBlock) {
    float top[kColumnBlock] = {};
    for (int p = 0; p < in; ++p) {
      const float* xr = x + size_t(p) * ld_x + c0;
      for (int c = 0; c < kColumnBlock; ++c) top[c] = std::max(top[c], std::fabs(xr[c]));
    }
    float inv[kColumnBlock];
    for (int c = 0; c < kColumnBlock; ++c) {
      inv[c] = top[c] > kSmallestQuantisedTop ? 127.0f / top[c] : 0.0f;
      scales[c0 + c] = top[c] / 127.0f;
    }
    for (int g = 0; g < groups; ++g) {
      int8_t* out = packed + (size_t(g) * ld_x + c0) * kDepthGroup;
      for (int j = 0; j < kDepthGroup; ++j) {
        const int p = g * kDepthGroup + j;
        if (p >= in) {
          for (int c = 0; c < kColumnBlock; ++c) out[c * kDepthGroup + j] = 0;
          continue;
        }
        const float* xr = x + size_t(p) * ld_x + c0;
        for (int c = 0; c < kColumnBlock; ++c) {
          // The product rounded to float, then to an integer (nearest, ties
          // to even): two roundings, as every set's copy makes them, and no
          // add for a compiler to fuse with the product. |q| <= 127 but for
          // the float rounding of inv: the clamp.
          const float product = xr[c] * inv[c];
          const float q = std::rint(product);
          out[c * kDepthGroup + j] = int8_t(std::clamp(q, -127.0f, 127.0f));
        }
      }
    }
  }
}

void GemmS8Reference(const int8_t* w, const float* w_scales, const int32_t* w_sums,
                     const float* bias, int out, int in, const int8_t* packed,
                     const float* x_scales, int ld_x, int cols, float* y, int ld_y,
                     GemmOutput mode) {
  (void)w_sums;
  for (int o = 0; o < out; ++o) {
    for (int c = 0; c < cols; ++c) {
      int32_t acc = 0;
      for (int p = 0; p < in; ++p) {
        acc += int32_t(w[size_t(o) * in + p]) * packed[PackedS8Index(p, c, ld_x)];
      }
      const float value =
          std::fma(float(acc), w_scales[o] * x_scales[c], bias != nullptr ? bias[o] : 0.0f);
      float& out_value = y[size_t(o) * ld_y + c];
      out_value = FinishGemm(value, mode, out_value);
    }
  }
}

namespace {

// float32 to bfloat16 bits: nearest, ties to even; a subnormal becomes zero.
uint16_t ToBf16(float f) {
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  if ((bits & 0x7F800000u) == 0) bits &= 0x80000000u;
  return uint16_t((bits + 0x7FFFu + ((bits >> 16) & 1u)) >> 16);
}

float FromBf16(uint16_t b) {
  const uint32_t bits = uint32_t(b) << 16;
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

}  // namespace

void PackColumnsBf16Reference(const float* x, int in, int ld_x, int cols, uint16_t* packed) {
  const int padded = PaddedColumns(cols);
  for (int p = 0; p < PaddedPairs(in); ++p) {
    for (int c = 0; c < padded; ++c) {
      packed[(size_t(p / 2) * ld_x + c) * 2 + p % 2] = p < in ? ToBf16(x[size_t(p) * ld_x + c]) : 0;
    }
  }
}

void GemmBf16Reference(const uint16_t* w, const float* bias, int out, int in,
                       const uint16_t* packed, int ld_x, int cols, float* y, int ld_y,
                       GemmOutput mode) {
  for (int o = 0; o < out; ++o) {
    for (int c = 0; c < cols; ++c) {
      float acc = 0.0f;
      for (int g = 0; g < in / 2; ++g) {
        const uint16_t* xg = packed + (size_t(g) * ld_x + c) * 2;
        uint16_t wg[2];
        std::memcpy(wg, w + size_t(o) * in + 2 * g, sizeof wg);
        acc += FromBf16(wg[1]) * FromBf16(xg[1]);  // Exact products: one rounding each add.
        acc += FromBf16(wg[0]) * FromBf16(xg[0]);
      }
      const float value = acc + (bias != nullptr ? bias[o] : 0.0f);
      float& out_value = y[size_t(o) * ld_y + c];
      out_value = FinishGemm(value, mode, out_value);
    }
  }
}

}  // namespace ariadne::internal
