// The fast dense kernels (dense_kernels.h), compiled once per instruction
// set into namespace ariadne::internal::ARIADNE_KERNEL_TARGET (baseline,
// avx2, avx512, native; runtime/CMakeLists.txt sets the flags) and chosen
// at run time by dense_kernels.cc. Everything here has internal linkage or a
// name of its own target: an inline function shared with another target's
// copy (a std:: template, say) could be linked from the wrong instruction
// set, which is why this file uses builtins, not <algorithm> or <cmath>.
#include "dense_kernels.h"

#if defined(__AVX512F__) || defined(__AVX2__)
#include <immintrin.h>
#endif

#ifndef ARIADNE_KERNEL_TARGET
#error "ARIADNE_KERNEL_TARGET names the instruction set this copy is compiled for"
#endif

namespace ariadne::internal::ARIADNE_KERNEL_TARGET {
namespace {

// A tile of kRowBlock weight rows by kWideTiles x 16 node columns: 16 zmm
// accumulators with AVX-512, 8 of the 16 ymm registers with AVX2; the
// portable tile's size is the one that measured fastest.
#if defined(__AVX2__) && defined(__FMA__) && !defined(__AVX512F__)
constexpr int kRowBlock = 4;
constexpr int kWideTiles = 1;
#else
constexpr int kRowBlock = 8;
constexpr int kWideTiles = 2;
#endif

constexpr int kWideColumns = kWideTiles * kColumnBlock;

#if defined(__AVX512F__)
// One register tile: R weight rows by 16 V node columns, accumulated over
// `in` in R V zmm registers; each weight is broadcast once per step.
template <int R, int V>
inline void Tile(StridedWeights w, const float* bias, int o, int in, const float* x, int ld_x,
                 int c0, float* y, int ld_y, GemmOutput mode) {
  __m512 acc[R][V];
  for (int r = 0; r < R; ++r) {
    for (int v = 0; v < V; ++v) acc[r][v] = _mm512_set1_ps(bias ? bias[o + r] : 0.0f);
  }
  const float* wp = w.w + size_t(o) * w.row_stride;
  for (int p = 0; p < in; ++p) {
    const float* xr = x + size_t(p) * ld_x + c0;
    __m512 xv[V];
    for (int v = 0; v < V; ++v) xv[v] = _mm512_loadu_ps(xr + 16 * v);
    const float* wc = wp + size_t(p) * w.col_stride;
    for (int r = 0; r < R; ++r) {
      const __m512 wv = _mm512_set1_ps(wc[size_t(r) * w.row_stride]);
      for (int v = 0; v < V; ++v) acc[r][v] = _mm512_fmadd_ps(wv, xv[v], acc[r][v]);
    }
  }
  const __m512 zero = _mm512_setzero_ps();
  for (int r = 0; r < R; ++r) {
    float* yr = y + size_t(o + r) * ld_y + c0;
    for (int v = 0; v < V; ++v) {
      __m512 out = acc[r][v];
      if (mode == GemmOutput::kStoreRelu) {
        out = _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(out, zero, _CMP_GT_OQ), out);
      }
      if (mode == GemmOutput::kAccumulate) out = _mm512_add_ps(out, _mm512_loadu_ps(yr + 16 * v));
      _mm512_storeu_ps(yr + 16 * v, out);
    }
  }
}
#elif defined(__AVX2__) && defined(__FMA__)
// One register tile: R weight rows by 16 V node columns in R 2V ymm registers.
template <int R, int V>
inline void Tile(StridedWeights w, const float* bias, int o, int in, const float* x, int ld_x,
                 int c0, float* y, int ld_y, GemmOutput mode) {
  constexpr int kVectors = 2 * V;
  __m256 acc[R][kVectors];
  for (int r = 0; r < R; ++r) {
    for (int v = 0; v < kVectors; ++v) acc[r][v] = _mm256_set1_ps(bias ? bias[o + r] : 0.0f);
  }
  const float* wp = w.w + size_t(o) * w.row_stride;
  for (int p = 0; p < in; ++p) {
    const float* xr = x + size_t(p) * ld_x + c0;
    __m256 xv[kVectors];
    for (int v = 0; v < kVectors; ++v) xv[v] = _mm256_loadu_ps(xr + 8 * v);
    const float* wc = wp + size_t(p) * w.col_stride;
    for (int r = 0; r < R; ++r) {
      const __m256 wv = _mm256_set1_ps(wc[size_t(r) * w.row_stride]);
      for (int v = 0; v < kVectors; ++v) acc[r][v] = _mm256_fmadd_ps(wv, xv[v], acc[r][v]);
    }
  }
  const __m256 zero = _mm256_setzero_ps();
  for (int r = 0; r < R; ++r) {
    float* yr = y + size_t(o + r) * ld_y + c0;
    for (int v = 0; v < kVectors; ++v) {
      __m256 out = acc[r][v];
      if (mode == GemmOutput::kStoreRelu) out = _mm256_max_ps(out, zero);
      if (mode == GemmOutput::kAccumulate) out = _mm256_add_ps(out, _mm256_loadu_ps(yr + 8 * v));
      _mm256_storeu_ps(yr + 8 * v, out);
    }
  }
}
#else
// Portable tile: R weight rows by 16 V node columns.
template <int R, int V>
inline void Tile(StridedWeights w, const float* bias, int o, int in, const float* x, int ld_x,
                 int c0, float* y, int ld_y, GemmOutput mode) {
  constexpr int kColumns = 16 * V;
  float acc[R][kColumns];
  for (int r = 0; r < R; ++r) {
    for (int c = 0; c < kColumns; ++c) acc[r][c] = bias ? bias[o + r] : 0.0f;
  }
  for (int p = 0; p < in; ++p) {
    const float* xr = x + size_t(p) * ld_x + c0;
    for (int r = 0; r < R; ++r) {
      const float wv = w.w[size_t(o + r) * w.row_stride + size_t(p) * w.col_stride];
      for (int c = 0; c < kColumns; ++c) acc[r][c] += wv * xr[c];
    }
  }
  for (int r = 0; r < R; ++r) {
    float* yr = y + size_t(o + r) * ld_y + c0;
    for (int c = 0; c < kColumns; ++c) yr[c] = FinishGemm(acc[r][c], mode, yr[c]);
  }
}
#endif

#if defined(__AVX512F__)
// exp(x) for x <= 0 on 16 lanes (x = -inf gives 0): 2^n e^r with
// |r| <= ln2 / 2 and a degree-6 polynomial, about 2 ulp from expf.
inline __m512 Exp16(__m512 x) {
  x = _mm512_max_ps(x, _mm512_set1_ps(-87.0f));
  const __m512 n = _mm512_roundscale_ps(_mm512_mul_ps(x, _mm512_set1_ps(1.44269504f)),
                                        _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m512 r = _mm512_fnmadd_ps(n, _mm512_set1_ps(0.693359375f), x);
  r = _mm512_fnmadd_ps(n, _mm512_set1_ps(-2.12194440e-4f), r);
  __m512 p = _mm512_set1_ps(1.9875691500e-4f);
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.3981999507e-3f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(8.3334519073e-3f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(4.1665795894e-2f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.6666665459e-1f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(5.0000001201e-1f));
  p = _mm512_fmadd_ps(p, _mm512_mul_ps(r, r), _mm512_add_ps(r, _mm512_set1_ps(1.0f)));
  return _mm512_scalef_ps(p, n);
}

// Lane h of the result (h < 8) is the sum of the 16 lanes of p[h]; lanes 8..15
// hold copies. About 20 shuffles and adds instead of eight full reductions.
inline __m512 HorizontalSums8(const __m512 p[8]) {
  // Within each 128-bit chunk: [p0, p1, p0, p1] partial sums, and so on.
  const __m512 t0 = _mm512_add_ps(_mm512_unpacklo_ps(p[0], p[1]), _mm512_unpackhi_ps(p[0], p[1]));
  const __m512 t1 = _mm512_add_ps(_mm512_unpacklo_ps(p[2], p[3]), _mm512_unpackhi_ps(p[2], p[3]));
  const __m512 t2 = _mm512_add_ps(_mm512_unpacklo_ps(p[4], p[5]), _mm512_unpackhi_ps(p[4], p[5]));
  const __m512 t3 = _mm512_add_ps(_mm512_unpacklo_ps(p[6], p[7]), _mm512_unpackhi_ps(p[6], p[7]));
  // Each chunk: [p0, p1, p2, p3] (u0) and [p4, p5, p6, p7] (u1), one partial per chunk.
  const __m512 u0 = _mm512_add_ps(_mm512_shuffle_ps(t0, t1, 0x44), _mm512_shuffle_ps(t0, t1, 0xEE));
  const __m512 u1 = _mm512_add_ps(_mm512_shuffle_ps(t2, t3, 0x44), _mm512_shuffle_ps(t2, t3, 0xEE));
  // Chunks: [u0c0 + u0c2, u0c1 + u0c3, u1c0 + u1c2, u1c1 + u1c3].
  const __m512 w = _mm512_add_ps(_mm512_shuffle_f32x4(u0, u1, 0x88),
                                 _mm512_shuffle_f32x4(u0, u1, 0xDD));
  // Adjacent chunks summed: chunk 0 = p0..p3, chunk 2 = p4..p7.
  const __m512 r = _mm512_add_ps(w, _mm512_shuffle_f32x4(w, w, 0xB1));
  // Gather chunks 0 and 2 into lanes 0..7.
  return _mm512_shuffle_f32x4(r, r, 0x88);
}
#endif

}  // namespace

void Gemm(StridedWeights w, const float* bias, int out, int in, const float* x, int ld_x,
          int cols, float* y, int ld_y, GemmOutput mode) {
  // Tiles cover 32 columns, then 16: the callers' buffers hold
  // PaddedColumns(cols) columns, so the last tile may run into the padding.
  const int wide = cols / kWideColumns * kWideColumns;
  int o = 0;
  for (; o + kRowBlock <= out; o += kRowBlock) {
    for (int c = 0; c < wide; c += kWideColumns) {
      Tile<kRowBlock, kWideTiles>(w, bias, o, in, x, ld_x, c, y, ld_y, mode);
    }
    for (int c = wide; c < cols; c += kColumnBlock) {
      Tile<kRowBlock, 1>(w, bias, o, in, x, ld_x, c, y, ld_y, mode);
    }
  }
  for (; o < out; ++o) {
    for (int c = 0; c < wide; c += kWideColumns) {
      Tile<1, kWideTiles>(w, bias, o, in, x, ld_x, c, y, ld_y, mode);
    }
    for (int c = wide; c < cols; c += kColumnBlock) {
      Tile<1, 1>(w, bias, o, in, x, ld_x, c, y, ld_y, mode);
    }
  }
}

void ProjectHeadsNodeMajor(const float* w, int heads, int in, const float* x, int ld_x, int cols,
                           float* y, int ld_y) {
  const int padded = PaddedColumns(cols);
#if defined(__AVX512F__)
  if (heads % 4 == 0) {
    // Tiles of 4 heads by 4 nodes in 16 zmm accumulators; one head's 16
    // weights for input p are one vector.
    for (int h0 = 0; h0 < heads; h0 += 4) {
      for (int c0 = 0; c0 < padded; c0 += 4) {
        __m512 acc[4][4];
        for (auto& row : acc) {
          for (__m512& a : row) a = _mm512_setzero_ps();
        }
        for (int p = 0; p < in; ++p) {
          __m512 wv[4];
          for (int h = 0; h < 4; ++h) wv[h] = _mm512_loadu_ps(w + (size_t(h0 + h) * in + p) * 16);
          const float* xr = x + size_t(p) * ld_x + c0;
          for (int c = 0; c < 4; ++c) {
            const __m512 xv = _mm512_set1_ps(xr[c]);
            for (int h = 0; h < 4; ++h) acc[c][h] = _mm512_fmadd_ps(wv[h], xv, acc[c][h]);
          }
        }
        for (int c = 0; c < 4; ++c) {
          for (int h = 0; h < 4; ++h) {
            _mm512_storeu_ps(y + size_t(c0 + c) * ld_y + (h0 + h) * 16, acc[c][h]);
          }
        }
      }
    }
    return;
  }
#elif defined(__AVX2__) && defined(__FMA__)
  // Tiles of one head by 4 nodes in 8 ymm accumulators; one head's 16
  // weights for input p are two vectors.
  for (int h = 0; h < heads; ++h) {
    for (int c0 = 0; c0 < padded; c0 += 4) {
      __m256 acc[4][2];
      for (auto& node : acc) node[0] = node[1] = _mm256_setzero_ps();
      for (int p = 0; p < in; ++p) {
        const float* wp = w + (size_t(h) * in + p) * 16;
        const __m256 w0 = _mm256_loadu_ps(wp);
        const __m256 w1 = _mm256_loadu_ps(wp + 8);
        const float* xr = x + size_t(p) * ld_x + c0;
        for (int c = 0; c < 4; ++c) {
          const __m256 xv = _mm256_set1_ps(xr[c]);
          acc[c][0] = _mm256_fmadd_ps(w0, xv, acc[c][0]);
          acc[c][1] = _mm256_fmadd_ps(w1, xv, acc[c][1]);
        }
      }
      for (int c = 0; c < 4; ++c) {
        float* yc = y + size_t(c0 + c) * ld_y + h * 16;
        _mm256_storeu_ps(yc, acc[c][0]);
        _mm256_storeu_ps(yc + 8, acc[c][1]);
      }
    }
  }
  return;
#endif
  // Portable: tiles of 4 nodes by one head's 16 outputs, which the compiler
  // vectorises over the 16.
  for (int h = 0; h < heads; ++h) {
    for (int c0 = 0; c0 < padded; c0 += 4) {
      float acc[4][16] = {};
      for (int p = 0; p < in; ++p) {
        const float* wp = w + (size_t(h) * in + p) * 16;
        const float* xr = x + size_t(p) * ld_x + c0;
        for (int c = 0; c < 4; ++c) {
          const float xv = xr[c];
          for (int t = 0; t < 16; ++t) acc[c][t] += wp[t] * xv;
        }
      }
      for (int c = 0; c < 4; ++c) {
        for (int t = 0; t < 16; ++t) y[size_t(c0 + c) * ld_y + h * 16 + t] = acc[c][t];
      }
    }
  }
}

void LayerNormColumns(const float* x, int rows, int ld, int cols, const float* gamma,
                      const float* beta, float* y) {
  const int padded = PaddedColumns(cols);
  for (int c0 = 0; c0 < padded; c0 += kColumnBlock) {
    float mean[kColumnBlock] = {};
    float var[kColumnBlock] = {};
    for (int r = 0; r < rows; ++r) {
      const float* xr = x + size_t(r) * ld + c0;
      for (int c = 0; c < kColumnBlock; ++c) mean[c] += xr[c];
    }
    for (int c = 0; c < kColumnBlock; ++c) mean[c] /= float(rows);
    for (int r = 0; r < rows; ++r) {
      const float* xr = x + size_t(r) * ld + c0;
      for (int c = 0; c < kColumnBlock; ++c) {
        const float d = xr[c] - mean[c];
        var[c] += d * d;
      }
    }
    float inv[kColumnBlock];
    for (int c = 0; c < kColumnBlock; ++c) inv[c] = 1.0f / __builtin_sqrtf(var[c] / float(rows) + kLayerNormEps);
    for (int r = 0; r < rows; ++r) {
      const float* xr = x + size_t(r) * ld + c0;
      float* yr = y + size_t(r) * ld + c0;
      for (int c = 0; c < kColumnBlock; ++c) yr[c] = (xr[c] - mean[c]) * inv[c] * gamma[r] + beta[r];
    }
  }
}

void Transpose(const float* x, int rows, int cols, int ld_x, float* y, int ld_y) {
  constexpr int kTile = 16;
  for (int r0 = 0; r0 < rows; r0 += kTile) {
    const int r1 = r0 + kTile < rows ? r0 + kTile : rows;
    for (int c0 = 0; c0 < cols; c0 += kTile) {
      const int c1 = c0 + kTile < cols ? c0 + kTile : cols;
#if defined(__AVX512F__)
      if (r1 - r0 == kTile && c1 - c0 == kTile) {
        // Gather one source column per output row: 16 strided loads become
        // one 16-lane gather.
        const __m512i offsets = _mm512_mullo_epi32(
            _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15),
            _mm512_set1_epi32(ld_x));
        for (int c = c0; c < c1; ++c) {
          const __m512 column = _mm512_i32gather_ps(offsets, x + size_t(r0) * ld_x + c, 4);
          _mm512_storeu_ps(y + size_t(c) * ld_y + r0, column);
        }
        continue;
      }
#endif
      for (int r = r0; r < r1; ++r) {
        for (int c = c0; c < c1; ++c) y[size_t(c) * ld_y + r] = x[size_t(r) * ld_x + c];
      }
    }
  }
}

void NeighbourAttention(const float* query, const float* keys, const float* values, int d,
                        int heads, const int32_t* list, int count, float scale, float* out) {
#if defined(__AVX512F__)
  if (d == 128 && heads == 8) {
    // Eight heads of 16: the eight dot products with one neighbour are reduced
    // together, then the softmax runs on the eight heads at once, online (a
    // running maximum rescales what is summed so far), so that no score is
    // kept: the stack holds registers' worth, not a list's.
    __m512 q[8];
    for (int h = 0; h < 8; ++h) q[h] = _mm512_loadu_ps(query + h * 16);
    __m512 top = _mm512_set1_ps(-__builtin_inff());
    __m512 sum = _mm512_setzero_ps();
    __m512 acc[8];
    for (int h = 0; h < 8; ++h) acc[h] = _mm512_setzero_ps();
    alignas(64) float rescale[16];
    alignas(64) float weight[16];
    for (int j = 0; j < count; ++j) {
      const float* k = keys + size_t(list[j]) * d;
      __m512 p[8];
      for (int h = 0; h < 8; ++h) p[h] = _mm512_mul_ps(q[h], _mm512_loadu_ps(k + h * 16));
      const __m512 s = _mm512_mul_ps(_mm512_set1_ps(scale), HorizontalSums8(p));
      const __m512 next_top = _mm512_max_ps(top, s);
      // exp(-inf) on the first neighbour: Exp16 clamps it to about 1e-38,
      // which multiplies sums of 0.
      const __m512 r = Exp16(_mm512_sub_ps(top, next_top));
      const __m512 e = Exp16(_mm512_sub_ps(s, next_top));
      sum = _mm512_fmadd_ps(sum, r, e);
      top = next_top;
      _mm512_store_ps(rescale, r);
      _mm512_store_ps(weight, e);
      const float* v = values + size_t(list[j]) * d;
      for (int h = 0; h < 8; ++h) {
        acc[h] = _mm512_fmadd_ps(_mm512_set1_ps(weight[h]), _mm512_loadu_ps(v + h * 16),
                                 _mm512_mul_ps(acc[h], _mm512_set1_ps(rescale[h])));
      }
    }
    alignas(64) float inv[16];
    _mm512_store_ps(inv, _mm512_div_ps(_mm512_set1_ps(1.0f), sum));
    for (int h = 0; h < 8; ++h) acc[h] = _mm512_mul_ps(acc[h], _mm512_set1_ps(inv[h]));
    for (int h = 0; h < 8; ++h) _mm512_storeu_ps(out + h * 16, acc[h]);
    return;
  }
#endif
  NeighbourAttentionReference(query, keys, values, d, heads, list, count, scale, out);
}

#define ARIADNE_STRINGIFY_(x) #x
#define ARIADNE_STRINGIFY(x) ARIADNE_STRINGIFY_(x)

extern const DenseKernels kKernels = {
    ARIADNE_STRINGIFY(ARIADNE_KERNEL_TARGET), Gemm, ProjectHeadsNodeMajor, LayerNormColumns,
    NeighbourAttention, Transpose,
};

}  // namespace ariadne::internal::ARIADNE_KERNEL_TARGET
