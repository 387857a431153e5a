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
#if defined(__ARM_FEATURE_DOTPROD)
#include <arm_neon.h>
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

// Lane h of the result (h < 4) is the sum of the 16 lanes of p[h]; every
// 128-bit chunk holds the same four sums.
inline __m512 HorizontalSums4(const __m512 p[4]) {
  const __m512 t0 = _mm512_add_ps(_mm512_unpacklo_ps(p[0], p[1]), _mm512_unpackhi_ps(p[0], p[1]));
  const __m512 t1 = _mm512_add_ps(_mm512_unpacklo_ps(p[2], p[3]), _mm512_unpackhi_ps(p[2], p[3]));
  // Each chunk: [p0, p1, p2, p3], one partial per chunk.
  const __m512 u = _mm512_add_ps(_mm512_shuffle_ps(t0, t1, 0x44), _mm512_shuffle_ps(t0, t1, 0xEE));
  // Chunks swapped by halves, then by neighbours: every chunk holds the total.
  const __m512 w = _mm512_add_ps(u, _mm512_shuffle_f32x4(u, u, 0x4E));
  return _mm512_add_ps(w, _mm512_shuffle_f32x4(w, w, 0xB1));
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

namespace {

// Sixteen floats, one column block, in as many registers as the target has
// for them (one zmm, two ymm, four xmm or NEON q): the vector extension of
// GCC and clang, so that one loop serves every instruction set.
typedef float Lanes16 __attribute__((vector_size(64)));
static_assert(sizeof(Lanes16) == kColumnBlock * sizeof(float));

inline Lanes16 LoadLanes(const float* p) {
  Lanes16 v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}

inline void StoreLanes(float* p, Lanes16 v) { __builtin_memcpy(p, &v, sizeof v); }

// The sum of v's lanes, halves added in turn (a lane extraction is a shuffle
// each; this is three vector adds and three scalar ones).
inline float SumOfLanes(Lanes16 v) {
  typedef float Lanes8 __attribute__((vector_size(32)));
  typedef float Lanes4 __attribute__((vector_size(16)));
  Lanes8 lo8, hi8;
  __builtin_memcpy(&lo8, &v, sizeof lo8);
  __builtin_memcpy(&hi8, reinterpret_cast<const char*>(&v) + sizeof lo8, sizeof hi8);
  const Lanes8 s8 = lo8 + hi8;
  Lanes4 lo4, hi4;
  __builtin_memcpy(&lo4, &s8, sizeof lo4);
  __builtin_memcpy(&hi4, reinterpret_cast<const char*>(&s8) + sizeof lo4, sizeof hi4);
  const Lanes4 s4 = lo4 + hi4;
  return (s4[0] + s4[2]) + (s4[1] + s4[3]);
}

}  // namespace

void MatVec(const float* w, int ld_w, const float* bias, int out, int in, const float* x,
            float* y) {
  // Four rows at a time, 16 inputs a step in 16-lane partial sums: four
  // independent chains, one load of x for four rows.
  constexpr int kRows = 4;
  const int whole = in / kColumnBlock * kColumnBlock;
  for (int o0 = 0; o0 < out; o0 += kRows) {
    const int rows = out - o0 < kRows ? out - o0 : kRows;
    Lanes16 acc[kRows] = {};
    for (int p = 0; p < whole; p += kColumnBlock) {
      const Lanes16 xv = LoadLanes(x + p);
      for (int r = 0; r < rows; ++r) acc[r] += LoadLanes(w + size_t(o0 + r) * ld_w + p) * xv;
    }
    for (int r = 0; r < rows; ++r) {
      const float* wr = w + size_t(o0 + r) * ld_w;
      float sum = bias != nullptr ? bias[o0 + r] : 0.0f;
      for (int p = whole; p < in; ++p) sum += wr[p] * x[p];
      y[o0 + r] = sum + SumOfLanes(acc[r]);
    }
  }
}

void LayerNormColumns(const float* x, int rows, int ld, int cols, const float* gamma,
                      const float* beta, float* y) {
  const int padded = PaddedColumns(cols);
  const float count = float(rows);
  for (int c0 = 0; c0 < padded; c0 += kColumnBlock) {
    Lanes16 mean = {};
    for (int r = 0; r < rows; ++r) mean += LoadLanes(x + size_t(r) * ld + c0);
    mean /= count;
    Lanes16 var = {};
    for (int r = 0; r < rows; ++r) {
      const Lanes16 d = LoadLanes(x + size_t(r) * ld + c0) - mean;
      var += d * d;
    }
    var = var / count + kLayerNormEps;
    Lanes16 inv;
    for (int c = 0; c < kColumnBlock; ++c) inv[c] = 1.0f / __builtin_sqrtf(var[c]);
    for (int r = 0; r < rows; ++r) {
      const Lanes16 normed = (LoadLanes(x + size_t(r) * ld + c0) - mean) * inv;
      StoreLanes(y + size_t(r) * ld + c0, normed * gamma[r] + beta[r]);
    }
  }
}

#if defined(__AVX512F__)
namespace {

// y[c][r] = x[r][c] for a 16 x 16 tile in registers: pairs of rows
// interleaved, then pairs of pairs, then 128-bit lanes twice.
inline void Transpose16x16(const float* x, int ld_x, float* y, int ld_y) {
  __m512 r[16], t[16];
  for (int i = 0; i < 16; ++i) r[i] = _mm512_loadu_ps(x + size_t(i) * ld_x);
  for (int i = 0; i < 16; i += 2) {
    t[i] = _mm512_unpacklo_ps(r[i], r[i + 1]);
    t[i + 1] = _mm512_unpackhi_ps(r[i], r[i + 1]);
  }
  for (int i = 0; i < 16; i += 4) {
    r[i] = _mm512_shuffle_ps(t[i], t[i + 2], 0x44);
    r[i + 1] = _mm512_shuffle_ps(t[i], t[i + 2], 0xEE);
    r[i + 2] = _mm512_shuffle_ps(t[i + 1], t[i + 3], 0x44);
    r[i + 3] = _mm512_shuffle_ps(t[i + 1], t[i + 3], 0xEE);
  }
  for (int half = 0; half < 16; half += 8) {
    for (int i = 0; i < 4; ++i) {
      t[half + i] = _mm512_shuffle_f32x4(r[half + i], r[half + i + 4], 0x88);
      t[half + i + 4] = _mm512_shuffle_f32x4(r[half + i], r[half + i + 4], 0xDD);
    }
  }
  for (int i = 0; i < 8; ++i) {
    r[i] = _mm512_shuffle_f32x4(t[i], t[i + 8], 0x88);
    r[i + 8] = _mm512_shuffle_f32x4(t[i], t[i + 8], 0xDD);
  }
  for (int i = 0; i < 16; ++i) _mm512_storeu_ps(y + size_t(i) * ld_y, r[i]);
}

}  // namespace
#endif

void Transpose(const float* x, int rows, int cols, int ld_x, float* y, int ld_y) {
  constexpr int kTile = 16;
  for (int r0 = 0; r0 < rows; r0 += kTile) {
    const int r1 = r0 + kTile < rows ? r0 + kTile : rows;
    for (int c0 = 0; c0 < cols; c0 += kTile) {
      const int c1 = c0 + kTile < cols ? c0 + kTile : cols;
#if defined(__AVX512F__)
      if (r1 - r0 == kTile && c1 - c0 == kTile) {
        Transpose16x16(x + size_t(r0) * ld_x + c0, ld_x, y + size_t(c0) * ld_y + r0, ld_y);
        continue;
      }
#endif
      for (int r = r0; r < r1; ++r) {
        for (int c = c0; c < c1; ++c) y[size_t(c) * ld_y + r] = x[size_t(r) * ld_x + c];
      }
    }
  }
}

#if defined(__AVX512F__)
namespace {

// Lane `lane` of v in all 16 lanes.
inline __m512 BroadcastLane(__m512 v, int lane) {
  return _mm512_permutexvar_ps(_mm512_set1_epi32(lane), v);
}

template <int kHeads>
__m512 HorizontalSums(const __m512 p[kHeads]) {
  static_assert(kHeads == 4 || kHeads == 8);
  if constexpr (kHeads == 8) {
    return HorizontalSums8(p);
  } else {
    return HorizontalSums4(p);
  }
}

// One node's attention over its neighbour list, for heads of 16 lanes. The
// list is taken in chunks of 16: the chunk's scores are independent of one
// another, so they pipeline, and the online softmax (a new maximum rescales
// what is summed so far) then runs once a chunk, not once a neighbour. The
// stack holds one chunk's scores, whatever the list's length.
template <int kHeads>
void NeighbourAttentionHeadsOf16(const float* query, const float* keys, const float* values,
                                 const int32_t* list, int count, float scale, float* out) {
  constexpr int d = 16 * kHeads;
  constexpr int kChunk = 16;
  // The query is read from memory at each neighbour, which leaves the
  // registers to the accumulators and the reductions.
  __m512 acc[kHeads];
  for (__m512& a : acc) a = _mm512_setzero_ps();
  __m512 top = _mm512_set1_ps(-__builtin_inff());
  __m512 sum = _mm512_setzero_ps();
  // A chunk's scores, then (in place) its softmax weights.
  alignas(64) float scores[kChunk][16];
  for (int j0 = 0; j0 < count; j0 += kChunk) {
    const int m = count - j0 < kChunk ? count - j0 : kChunk;
    __m512 chunk_top = top;
    for (int j = 0; j < m; ++j) {
      const float* k = keys + size_t(list[j0 + j]) * d;
      __m512 p[kHeads];
      for (int h = 0; h < kHeads; ++h) {
        p[h] = _mm512_mul_ps(_mm512_loadu_ps(query + h * 16), _mm512_loadu_ps(k + h * 16));
      }
      const __m512 score = _mm512_mul_ps(_mm512_set1_ps(scale), HorizontalSums<kHeads>(p));
      _mm512_store_ps(scores[j], score);
      chunk_top = _mm512_max_ps(chunk_top, score);
    }
    // exp(-inf) on the first chunk: Exp16 clamps it to about 1e-38, which
    // multiplies sums of 0.
    const __m512 rescale = Exp16(_mm512_sub_ps(top, chunk_top));
    __m512 chunk_sum = _mm512_setzero_ps();
    for (int j = 0; j < m; ++j) {
      const __m512 e = Exp16(_mm512_sub_ps(_mm512_load_ps(scores[j]), chunk_top));
      chunk_sum = _mm512_add_ps(chunk_sum, e);
      _mm512_store_ps(scores[j], e);
    }
    sum = _mm512_fmadd_ps(sum, rescale, chunk_sum);
    top = chunk_top;
    for (int h = 0; h < kHeads; ++h) acc[h] = _mm512_mul_ps(acc[h], BroadcastLane(rescale, h));
    for (int j = 0; j < m; ++j) {
      const float* v = values + size_t(list[j0 + j]) * d;
      for (int h = 0; h < kHeads; ++h) {
        acc[h] = _mm512_fmadd_ps(_mm512_set1_ps(scores[j][h]), _mm512_loadu_ps(v + h * 16), acc[h]);
      }
    }
  }
  const __m512 inv = _mm512_div_ps(_mm512_set1_ps(1.0f), sum);
  for (int h = 0; h < kHeads; ++h) {
    _mm512_storeu_ps(out + h * 16, _mm512_mul_ps(acc[h], BroadcastLane(inv, h)));
  }
}

}  // namespace
#endif

void NeighbourAttention(const float* query, const float* keys, const float* values, int d,
                        int heads, const int32_t* list, int count, float scale, float* out) {
#if defined(__AVX512F__)
  // The published sizes (d 128, 8 heads) and the shipped fast ones (d 64, 4).
  if (d == 128 && heads == 8) {
    NeighbourAttentionHeadsOf16<8>(query, keys, values, list, count, scale, out);
    return;
  }
  if (d == 64 && heads == 4) {
    NeighbourAttentionHeadsOf16<4>(query, keys, values, list, count, scale, out);
    return;
  }
#endif
  NeighbourAttentionReference(query, keys, values, d, heads, list, count, scale, out);
}

namespace {

#if defined(__AVX512VNNI__)
// R weight rows by 16 V node columns in R V zmm accumulators. vpdpbusd
// multiplies unsigned by signed bytes: the activations go in as q + 128 (a
// flipped sign bit), and 128 sum_p W[o][p] comes off at the end.
template <int R, int V>
inline void TileS8(const int8_t* w, const float* w_scales, const int32_t* w_sums, const float* bias,
                   int o, int in, const int8_t* packed, const float* x_scales, int ld_x, int c0,
                   float* y, int ld_y, GemmOutput mode) {
  __m512i acc[R][V];
  for (auto& row : acc) {
    for (__m512i& a : row) a = _mm512_setzero_si512();
  }
  const __m512i flip = _mm512_set1_epi8(char(0x80));
  for (int g = 0; g < in / kDepthGroup; ++g) {
    const int8_t* xg = packed + (size_t(g) * ld_x + c0) * kDepthGroup;
    __m512i xv[V];
    for (int v = 0; v < V; ++v) xv[v] = _mm512_xor_si512(_mm512_loadu_si512(xg + 64 * v), flip);
    for (int r = 0; r < R; ++r) {
      int32_t group;
      __builtin_memcpy(&group, w + size_t(o + r) * in + size_t(g) * kDepthGroup, sizeof group);
      const __m512i wv = _mm512_set1_epi32(group);
      for (int v = 0; v < V; ++v) acc[r][v] = _mm512_dpbusd_epi32(acc[r][v], xv[v], wv);
    }
  }
  const __m512 zero = _mm512_setzero_ps();
  for (int r = 0; r < R; ++r) {
    const __m512i offset = _mm512_set1_epi32(128 * w_sums[o + r]);
    const __m512 ws = _mm512_set1_ps(w_scales[o + r]);
    const __m512 b = _mm512_set1_ps(bias != nullptr ? bias[o + r] : 0.0f);
    float* yr = y + size_t(o + r) * ld_y + c0;
    for (int v = 0; v < V; ++v) {
      const __m512 sums = _mm512_cvtepi32_ps(_mm512_sub_epi32(acc[r][v], offset));
      const __m512 scale = _mm512_mul_ps(ws, _mm512_loadu_ps(x_scales + c0 + 16 * v));
      __m512 out = _mm512_fmadd_ps(sums, scale, b);
      if (mode == GemmOutput::kStoreRelu) {
        out = _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(out, zero, _CMP_GT_OQ), out);
      }
      if (mode == GemmOutput::kAccumulate) out = _mm512_add_ps(out, _mm512_loadu_ps(yr + 16 * v));
      _mm512_storeu_ps(yr + 16 * v, out);
    }
  }
}
constexpr int kRowBlockS8 = 8, kWideTilesS8 = 2;
#elif defined(__AVX2__)
// R weight rows by 16 node columns (two ymm of 8) in 2R ymm accumulators.
// With AVX-VNNI one vpdpbusd a step (as the AVX-512 tile); without it the
// exact pair: |w| times q with w's sign, whose pair sums stay below
// vpmaddubsw's int16 saturation (2 x 128 x 127), then vpmaddwd by ones.
template <int R, int V>
inline void TileS8(const int8_t* w, const float* w_scales, const int32_t* w_sums, const float* bias,
                   int o, int in, const int8_t* packed, const float* x_scales, int ld_x, int c0,
                   float* y, int ld_y, GemmOutput mode) {
  constexpr int kVectors = 2 * V;
  __m256i acc[R][kVectors];
  for (auto& row : acc) {
    for (__m256i& a : row) a = _mm256_setzero_si256();
  }
#if defined(__AVXVNNI__)
  const __m256i flip = _mm256_set1_epi8(char(0x80));
#else
  const __m256i ones = _mm256_set1_epi16(1);
#endif
  for (int g = 0; g < in / kDepthGroup; ++g) {
    const int8_t* xg = packed + (size_t(g) * ld_x + c0) * kDepthGroup;
    __m256i xv[kVectors];
    for (int v = 0; v < kVectors; ++v) {
      xv[v] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(xg + 32 * v));
#if defined(__AVXVNNI__)
      xv[v] = _mm256_xor_si256(xv[v], flip);
#endif
    }
    for (int r = 0; r < R; ++r) {
      int32_t group;
      __builtin_memcpy(&group, w + size_t(o + r) * in + size_t(g) * kDepthGroup, sizeof group);
      const __m256i wv = _mm256_set1_epi32(group);
#if defined(__AVXVNNI__)
      for (int v = 0; v < kVectors; ++v) acc[r][v] = _mm256_dpbusd_avx_epi32(acc[r][v], xv[v], wv);
#else
      const __m256i magnitude = _mm256_abs_epi8(wv);
      for (int v = 0; v < kVectors; ++v) {
        const __m256i pairs = _mm256_maddubs_epi16(magnitude, _mm256_sign_epi8(xv[v], wv));
        acc[r][v] = _mm256_add_epi32(acc[r][v], _mm256_madd_epi16(pairs, ones));
      }
#endif
    }
  }
  const __m256 zero = _mm256_setzero_ps();
  for (int r = 0; r < R; ++r) {
#if defined(__AVXVNNI__)
    const __m256i offset = _mm256_set1_epi32(128 * w_sums[o + r]);
#else
    const __m256i offset = _mm256_setzero_si256();
    (void)w_sums;
#endif
    const __m256 ws = _mm256_set1_ps(w_scales[o + r]);
    const __m256 b = _mm256_set1_ps(bias != nullptr ? bias[o + r] : 0.0f);
    float* yr = y + size_t(o + r) * ld_y + c0;
    for (int v = 0; v < kVectors; ++v) {
      const __m256 sums = _mm256_cvtepi32_ps(_mm256_sub_epi32(acc[r][v], offset));
      const __m256 scale = _mm256_mul_ps(ws, _mm256_loadu_ps(x_scales + c0 + 8 * v));
      __m256 out = _mm256_fmadd_ps(sums, scale, b);
      if (mode == GemmOutput::kStoreRelu) {
        out = _mm256_and_ps(out, _mm256_cmp_ps(out, zero, _CMP_GT_OQ));
      }
      if (mode == GemmOutput::kAccumulate) out = _mm256_add_ps(out, _mm256_loadu_ps(yr + 8 * v));
      _mm256_storeu_ps(yr + 8 * v, out);
    }
  }
}
constexpr int kRowBlockS8 = 4, kWideTilesS8 = 1;
#elif defined(__ARM_FEATURE_DOTPROD)
// R weight rows by 16 V node columns in 4 R V int32x4 accumulators: sdot
// multiplies signed by signed bytes, four inputs of a node a lane.
template <int R, int V>
inline void TileS8(const int8_t* w, const float* w_scales, const int32_t* w_sums, const float* bias,
                   int o, int in, const int8_t* packed, const float* x_scales, int ld_x, int c0,
                   float* y, int ld_y, GemmOutput mode) {
  (void)w_sums;
  constexpr int kVectors = 4 * V;  // Four nodes a vector.
  int32x4_t acc[R][kVectors];
  for (auto& row : acc) {
    for (int32x4_t& a : row) a = vdupq_n_s32(0);
  }
  for (int g = 0; g < in / kDepthGroup; ++g) {
    const int8_t* xg = packed + (size_t(g) * ld_x + c0) * kDepthGroup;
    int8x16_t xv[kVectors];
    for (int v = 0; v < kVectors; ++v) xv[v] = vld1q_s8(xg + 16 * v);
    for (int r = 0; r < R; ++r) {
      int32_t group;
      __builtin_memcpy(&group, w + size_t(o + r) * in + size_t(g) * kDepthGroup, sizeof group);
      const int8x16_t wv = vreinterpretq_s8_s32(vdupq_n_s32(group));
      for (int v = 0; v < kVectors; ++v) acc[r][v] = vdotq_s32(acc[r][v], xv[v], wv);
    }
  }
  const float32x4_t zero = vdupq_n_f32(0.0f);
  for (int r = 0; r < R; ++r) {
    const float32x4_t b = vdupq_n_f32(bias != nullptr ? bias[o + r] : 0.0f);
    float* yr = y + size_t(o + r) * ld_y + c0;
    for (int v = 0; v < kVectors; ++v) {
      const float32x4_t scale = vmulq_n_f32(vld1q_f32(x_scales + c0 + 4 * v), w_scales[o + r]);
      float32x4_t out = vfmaq_f32(b, vcvtq_f32_s32(acc[r][v]), scale);
      if (mode == GemmOutput::kStoreRelu) {
        out = vreinterpretq_f32_u32(vandq_u32(vreinterpretq_u32_f32(out), vcgtq_f32(out, zero)));
      }
      if (mode == GemmOutput::kAccumulate) out = vaddq_f32(out, vld1q_f32(yr + 4 * v));
      vst1q_f32(yr + 4 * v, out);
    }
  }
}
constexpr int kRowBlockS8 = 4, kWideTilesS8 = 1;
#else
// The int8 products' epilogue for one accumulator: dense_kernels.h's fma.
inline float FinishS8(int32_t acc, float scale, float bias, GemmOutput mode, float old) {
  return FinishGemm(__builtin_fmaf(float(acc), scale, bias), mode, old);
}

// Portable: R weight rows by 16 V node columns of int32 sums, which the
// compiler vectorises over the columns.
template <int R, int V>
inline void TileS8(const int8_t* w, const float* w_scales, const int32_t* w_sums, const float* bias,
                   int o, int in, const int8_t* packed, const float* x_scales, int ld_x, int c0,
                   float* y, int ld_y, GemmOutput mode) {
  (void)w_sums;
  constexpr int kColumns = 16 * V;
  int32_t acc[R][kColumns] = {};
  for (int g = 0; g < in / kDepthGroup; ++g) {
    const int8_t* xg = packed + (size_t(g) * ld_x + c0) * kDepthGroup;
    for (int r = 0; r < R; ++r) {
      const int8_t* wg = w + size_t(o + r) * in + size_t(g) * kDepthGroup;
      for (int c = 0; c < kColumns; ++c) {
        int32_t sum = 0;
        for (int j = 0; j < kDepthGroup; ++j) sum += int32_t(wg[j]) * xg[c * kDepthGroup + j];
        acc[r][c] += sum;
      }
    }
  }
  for (int r = 0; r < R; ++r) {
    float* yr = y + size_t(o + r) * ld_y + c0;
    const float b = bias != nullptr ? bias[o + r] : 0.0f;
    for (int c = 0; c < kColumns; ++c) {
      yr[c] = FinishS8(acc[r][c], w_scales[o + r] * x_scales[c0 + c], b, mode, yr[c]);
    }
  }
}
constexpr int kRowBlockS8 = 4, kWideTilesS8 = 1;
#endif

}  // namespace

void QuantiseColumns(const float* x, int in, int ld_x, int cols, int8_t* packed, float* scales) {
  const int padded = PaddedColumns(cols);
  const int groups = PaddedDepth(in) / kDepthGroup;
  for (int c0 = 0; c0 < padded; c0 += kColumnBlock) {
    int8_t* block = packed + size_t(c0) * kDepthGroup;
#if defined(__AVX512F__)
    // 16 columns a register; a group's four rows of bytes packed into each
    // column's 32-bit word by shifts, then stored in one go.
    __m512 top = _mm512_setzero_ps();
    for (int p = 0; p < in; ++p) {
      top = _mm512_max_ps(top, _mm512_abs_ps(_mm512_loadu_ps(x + size_t(p) * ld_x + c0)));
    }
    const __mmask16 known =
        _mm512_cmp_ps_mask(top, _mm512_set1_ps(kSmallestQuantisedTop), _CMP_GT_OQ);
    const __m512 inv = _mm512_maskz_div_ps(known, _mm512_set1_ps(127.0f), top);
    _mm512_storeu_ps(scales + c0, _mm512_div_ps(top, _mm512_set1_ps(127.0f)));
    // inv is finite, so |x inv| <= 127 (1 + 2^-23)^2 < 127.5 rounds into
    // [-127, 127]: the reference's clamp never bites, and is left out.
    const __m512i byte = _mm512_set1_epi32(0xFF);
    for (int g = 0; g < groups; ++g) {
      __m512i word = _mm512_setzero_si512();
      for (int j = 0; j < kDepthGroup; ++j) {
        const int p = g * kDepthGroup + j;
        if (p >= in) break;
        // cvtps rounds to nearest, ties to even (the default MXCSR mode).
        __m512i q =
            _mm512_cvtps_epi32(_mm512_mul_ps(_mm512_loadu_ps(x + size_t(p) * ld_x + c0), inv));
        q = _mm512_and_si512(q, byte);
        word = _mm512_or_si512(word, _mm512_slli_epi32(q, 8 * j));
      }
      _mm512_storeu_si512(block + size_t(g) * ld_x * kDepthGroup, word);
    }
#else
    // Portable: rintf rounds to nearest, ties to even, as the reference.
    float top[kColumnBlock] = {};
    for (int p = 0; p < in; ++p) {
      const float* xr = x + size_t(p) * ld_x + c0;
      for (int c = 0; c < kColumnBlock; ++c) {
        const float a = __builtin_fabsf(xr[c]);
        top[c] = a > top[c] ? a : top[c];
      }
    }
    float inv[kColumnBlock];
    for (int c = 0; c < kColumnBlock; ++c) {
      inv[c] = top[c] > kSmallestQuantisedTop ? 127.0f / top[c] : 0.0f;
      scales[c0 + c] = top[c] / 127.0f;
    }
    for (int g = 0; g < groups; ++g) {
      int8_t* out = block + size_t(g) * ld_x * kDepthGroup;
      for (int j = 0; j < kDepthGroup; ++j) {
        const int p = g * kDepthGroup + j;
        if (p >= in) {
          for (int c = 0; c < kColumnBlock; ++c) out[c * kDepthGroup + j] = 0;
          continue;
        }
        const float* xr = x + size_t(p) * ld_x + c0;
        for (int c = 0; c < kColumnBlock; ++c) {
          float q = __builtin_rintf(xr[c] * inv[c]);
          q = q < -127.0f ? -127.0f : q > 127.0f ? 127.0f : q;
          out[c * kDepthGroup + j] = int8_t(q);
        }
      }
    }
#endif
  }
}

void GemmS8(const int8_t* w, const float* w_scales, const int32_t* w_sums, const float* bias,
            int out, int in, const int8_t* packed, const float* x_scales, int ld_x, int cols,
            float* y, int ld_y, GemmOutput mode) {
  // As Gemm: tiles of 16 kWideTilesS8 columns, then 16, into the padding.
  constexpr int kWide = kWideTilesS8 * kColumnBlock;
  const int wide = cols / kWide * kWide;
  const auto tiles = [&]<int R>(int o) {
    for (int c = 0; c < wide; c += kWide) {
      TileS8<R, kWideTilesS8>(w, w_scales, w_sums, bias, o, in, packed, x_scales, ld_x, c, y, ld_y,
                              mode);
    }
    for (int c = wide; c < cols; c += kColumnBlock) {
      TileS8<R, 1>(w, w_scales, w_sums, bias, o, in, packed, x_scales, ld_x, c, y, ld_y, mode);
    }
  };
  int o = 0;
  for (; o + kRowBlockS8 <= out; o += kRowBlockS8) tiles.template operator()<kRowBlockS8>(o);
  for (; o < out; ++o) tiles.template operator()<1>(o);
}

namespace {

#if defined(__AVX512BF16__)
// R weight rows by 16 V node columns in R V zmm accumulators; each step one
// pair of inputs: vdpbf16ps adds both products.
template <int R, int V>
inline void TileBf16(const uint16_t* w, const float* bias, int o, int in, const uint16_t* packed,
                     int ld_x, int c0, float* y, int ld_y, GemmOutput mode) {
  __m512 acc[R][V];
  for (auto& row : acc) {
    for (__m512& a : row) a = _mm512_setzero_ps();
  }
  for (int g = 0; g < in / 2; ++g) {
    const uint16_t* xg = packed + (size_t(g) * ld_x + c0) * 2;
    __m512bh xv[V];
    for (int v = 0; v < V; ++v) xv[v] = (__m512bh)_mm512_loadu_si512(xg + 32 * v);
    for (int r = 0; r < R; ++r) {
      int32_t pair;
      __builtin_memcpy(&pair, w + size_t(o + r) * in + 2 * size_t(g), sizeof pair);
      const __m512bh wv = (__m512bh)_mm512_set1_epi32(pair);
      for (int v = 0; v < V; ++v) acc[r][v] = _mm512_dpbf16_ps(acc[r][v], wv, xv[v]);
    }
  }
  const __m512 zero = _mm512_setzero_ps();
  for (int r = 0; r < R; ++r) {
    const __m512 b = _mm512_set1_ps(bias != nullptr ? bias[o + r] : 0.0f);
    float* yr = y + size_t(o + r) * ld_y + c0;
    for (int v = 0; v < V; ++v) {
      __m512 out = _mm512_add_ps(acc[r][v], b);
      if (mode == GemmOutput::kStoreRelu) {
        out = _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(out, zero, _CMP_GT_OQ), out);
      }
      if (mode == GemmOutput::kAccumulate) out = _mm512_add_ps(out, _mm512_loadu_ps(yr + 16 * v));
      _mm512_storeu_ps(yr + 16 * v, out);
    }
  }
}
constexpr bool kBf16Native = true;
#else
inline float FromBf16(uint16_t b) {
  const uint32_t bits = uint32_t(b) << 16;
  float f;
  __builtin_memcpy(&f, &bits, sizeof f);
  return f;
}

// Without bfloat16 instructions: the reference's sum in float32 (a network
// widens bfloat16 weights instead; this serves a set chosen after Init).
template <int R, int V>
inline void TileBf16(const uint16_t* w, const float* bias, int o, int in, const uint16_t* packed,
                     int ld_x, int c0, float* y, int ld_y, GemmOutput mode) {
  constexpr int kColumns = 16 * V;
  for (int r = 0; r < R; ++r) {
    float acc[kColumns] = {};
    for (int g = 0; g < in / 2; ++g) {
      uint16_t wg[2];
      __builtin_memcpy(wg, w + size_t(o + r) * in + 2 * size_t(g), sizeof wg);
      const float w1 = FromBf16(wg[1]), w0 = FromBf16(wg[0]);
      const uint16_t* xg = packed + (size_t(g) * ld_x + c0) * 2;
      for (int c = 0; c < kColumns; ++c) {
        acc[c] += w1 * FromBf16(xg[2 * c + 1]);
        acc[c] += w0 * FromBf16(xg[2 * c]);
      }
    }
    float* yr = y + size_t(o + r) * ld_y + c0;
    const float b = bias != nullptr ? bias[o + r] : 0.0f;
    for (int c = 0; c < kColumns; ++c) yr[c] = FinishGemm(acc[c] + b, mode, yr[c]);
  }
}
constexpr bool kBf16Native = false;
#endif

}  // namespace

void PackColumnsBf16(const float* x, int in, int ld_x, int cols, uint16_t* packed) {
  const int padded = PaddedColumns(cols);
  const int pairs = PaddedPairs(in) / 2;
  for (int c0 = 0; c0 < padded; c0 += kColumnBlock) {
    for (int g = 0; g < pairs; ++g) {
      uint16_t* out = packed + (size_t(g) * ld_x + c0) * 2;
#if defined(__AVX512BF16__)
      // Two rows of 16 columns to bfloat16, interleaved column by column.
      const __m512 zero = _mm512_setzero_ps();
      const __m512 even = _mm512_loadu_ps(x + size_t(2 * g) * ld_x + c0);
      const __m512 odd = 2 * g + 1 < in ? _mm512_loadu_ps(x + size_t(2 * g + 1) * ld_x + c0) : zero;
      const __m512i both =
          _mm512_inserti64x4(_mm512_castsi256_si512((__m256i)_mm512_cvtneps_pbh(even)),
                             (__m256i)_mm512_cvtneps_pbh(odd), 1);
      // Lane i takes element i / 2 of `even` (i even) or of `odd` (i odd).
      const __m512i order =
          _mm512_set_epi16(31, 15, 30, 14, 29, 13, 28, 12, 27, 11, 26, 10, 25, 9, 24, 8, 23, 7, 22,
                           6, 21, 5, 20, 4, 19, 3, 18, 2, 17, 1, 16, 0);
      _mm512_storeu_si512(out, _mm512_permutexvar_epi16(order, both));
#else
      for (int j = 0; j < 2; ++j) {
        const int p = 2 * g + j;
        for (int c = 0; c < kColumnBlock; ++c) {
          uint16_t b = 0;
          if (p < in) {
            uint32_t bits;
            __builtin_memcpy(&bits, x + size_t(p) * ld_x + c0 + c, sizeof bits);
            if ((bits & 0x7F800000u) == 0) bits &= 0x80000000u;
            b = uint16_t((bits + 0x7FFFu + ((bits >> 16) & 1u)) >> 16);
          }
          out[2 * c + j] = b;
        }
      }
#endif
    }
  }
}

void GemmBf16(const uint16_t* w, const float* bias, int out, int in, const uint16_t* packed,
              int ld_x, int cols, float* y, int ld_y, GemmOutput mode) {
  // As Gemm: tiles of 32 columns, then 16, into the padding.
  const int wide = cols / (2 * kColumnBlock) * (2 * kColumnBlock);
  const auto tiles = [&]<int R>(int o) {
    for (int c = 0; c < wide; c += 2 * kColumnBlock) {
      TileBf16<R, 2>(w, bias, o, in, packed, ld_x, c, y, ld_y, mode);
    }
    for (int c = wide; c < cols; c += kColumnBlock) {
      TileBf16<R, 1>(w, bias, o, in, packed, ld_x, c, y, ld_y, mode);
    }
  };
  int o = 0;
  for (; o + 8 <= out; o += 8) tiles.template operator()<8>(o);
  for (; o < out; ++o) tiles.template operator()<1>(o);
}

#define ARIADNE_STRINGIFY_(x) #x
#define ARIADNE_STRINGIFY(x) ARIADNE_STRINGIFY_(x)

extern const DenseKernels kKernels = {
    ARIADNE_STRINGIFY(ARIADNE_KERNEL_TARGET),
    Gemm,
    MatVec,
    ProjectHeadsNodeMajor,
    LayerNormColumns,
    NeighbourAttention,
    Transpose,
    QuantiseColumns,
    GemmS8,
    PackColumnsBf16,
    GemmBf16,
    kBf16Native,
};

}  // namespace ariadne::internal::ARIADNE_KERNEL_TARGET
