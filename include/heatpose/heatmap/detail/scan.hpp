// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file heatmap/detail/scan.hpp
/// Internals of heatmap/decode.hpp: the single read pass over a map (max, argmax, min,
/// finiteness; SSE2 where the compiler targets it, portable scalar code otherwise) and the
/// Gaussian-modulated 3x3 stencil DARK's Newton step needs. Elements are read as
/// core/half.hpp's load_as_float does (its to_float(Float16) is the one fp16 reader).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#if defined(__SSE2__) && (defined(__x86_64__) || defined(_M_X64) || defined(__i386__))
#include <emmintrin.h>
#define HEATPOSE_DETAIL_HEATMAP_SSE2 1
#else
#define HEATPOSE_DETAIL_HEATMAP_SSE2 0
#endif

// fp16 maps: F16C converts 4 halves per instruction. Selected at run time (CPUID, once), so
// users get it without -mf16c; GCC and Clang on x86-64 only, the portable path otherwise.
// The conversion is the compiler's builtin (what _mm_cvtph_ps expands to), so that this
// header does not pay for <immintrin.h> (~10x the parse time of <emmintrin.h>).
#if HEATPOSE_DETAIL_HEATMAP_SSE2 && defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <cpuid.h>
#define HEATPOSE_DETAIL_HEATMAP_F16C 1
#else
#define HEATPOSE_DETAIL_HEATMAP_F16C 0
#endif

#include "heatpose/core/half.hpp"
#include "heatpose/core/tensor_view.hpp"

namespace heatpose {
namespace detail {
namespace heatmap {

/// One [H, W] map: base pointer and strides in elements.
template <typename T>
struct Plane {
  const T* data = nullptr;
  TensorIndex height = 0;
  TensorIndex width = 0;
  TensorIndex stride_y = 0;
  TensorIndex stride_x = 0;
  float at(TensorIndex y, TensorIndex x) const { return load_as_float(data[y * stride_y + x * stride_x]); }
};

struct ScanResult {
  float max_value = -std::numeric_limits<float>::infinity();
  /// The minimum when any element is negative; otherwise a lower bound in [0, min] (the
  /// vector path does not compute it: nothing downstream needs more).
  float min_value = std::numeric_limits<float>::infinity();
  TensorIndex peak_x = -1;
  TensorIndex peak_y = -1;
  bool non_finite = false;
};

/// Finds the first position of `best` in row `y` (row-major first maximum, as numpy).
template <typename T>
void locate_peak(const Plane<T>& plane, TensorIndex y, float best, ScanResult& result) {
  result.max_value = best;
  if (y < 0) return;
  result.peak_y = y;
  for (TensorIndex x = 0; x < plane.width; ++x) {
    if (plane.at(y, x) == best) {
      result.peak_x = x;
      return;
    }
  }
}

/// Exact min and finiteness by reading every element (only when a fast probe fired).
template <typename T>
void exact_min_and_finite(const Plane<T>& plane, ScanResult& result) {
  result.min_value = std::numeric_limits<float>::infinity();
  for (TensorIndex y = 0; y < plane.height; ++y)
    for (TensorIndex x = 0; x < plane.width; ++x) {
      const float v = plane.at(y, x);
      result.non_finite = result.non_finite || !std::isfinite(v);
      result.min_value = v < result.min_value ? v : result.min_value;
    }
}

/// Any layout, one element at a time.
template <typename T>
ScanResult scan_scalar(const Plane<T>& plane) {
  ScanResult result;
  float best = -std::numeric_limits<float>::infinity();
  TensorIndex best_row = -1;
  float sum = 0.0f;
  for (TensorIndex y = 0; y < plane.height; ++y) {
    const T* row = plane.data + y * plane.stride_y;
    float row_max = -std::numeric_limits<float>::infinity();
    for (TensorIndex x = 0; x < plane.width; ++x) {
      const float v = load_as_float(row[x * plane.stride_x]);
      row_max = v > row_max ? v : row_max;
      result.min_value = v < result.min_value ? v : result.min_value;
      sum += v;
    }
    if (row_max > best) {
      best = row_max;
      best_row = y;
    }
  }
  if (!(sum - sum == 0.0f)) heatmap::exact_min_and_finite(plane, result);
  heatmap::locate_peak(plane, best_row, best, result);
  return result;
}

#if HEATPOSE_DETAIL_HEATMAP_SSE2
inline void load8(const float* p, __m128& lo, __m128& hi) {
  lo = _mm_loadu_ps(p);
  hi = _mm_loadu_ps(p + 4);
}

/// Four binary16 values (zero-extended to 32 bits) -> floats: core/half.hpp's to_float(Float16),
/// lane by lane (the same arithmetic, so bit-identical; tested over all 65536 halves).
inline __m128 half4_to_float(__m128i w) {
  const __m128i exp_mask = _mm_set1_epi32(0x0F800000);
  const __m128i rebias = _mm_set1_epi32(0x38000000);
  const __m128i magnitude = _mm_slli_epi32(_mm_and_si128(w, _mm_set1_epi32(0x7FFF)), 13);
  const __m128i exponent = _mm_and_si128(magnitude, exp_mask);
  __m128i bits = _mm_add_epi32(magnitude, rebias);
  bits = _mm_add_epi32(bits, _mm_and_si128(_mm_cmpeq_epi32(exponent, exp_mask), rebias));
  const __m128 subnormal = _mm_sub_ps(_mm_castsi128_ps(_mm_add_epi32(bits, _mm_set1_epi32(0x00800000))),
                                      _mm_castsi128_ps(_mm_set1_epi32(113 << 23)));
  const __m128i tiny = _mm_cmpeq_epi32(exponent, _mm_setzero_si128());
  bits = _mm_or_si128(_mm_andnot_si128(tiny, bits), _mm_and_si128(tiny, _mm_castps_si128(subnormal)));
  bits = _mm_or_si128(bits, _mm_slli_epi32(_mm_and_si128(w, _mm_set1_epi32(0x8000)), 16));
  return _mm_castsi128_ps(bits);
}

inline void load8(const Float16* p, __m128& lo, __m128& hi) {
  const __m128i h = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  lo = heatmap::half4_to_float(_mm_unpacklo_epi16(h, _mm_setzero_si128()));
  hi = heatmap::half4_to_float(_mm_unpackhi_epi16(h, _mm_setzero_si128()));
}

inline void load8(const BFloat16* p, __m128& lo, __m128& hi) {
  const __m128i h = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  const __m128i zero = _mm_setzero_si128();
  lo = _mm_castsi128_ps(_mm_unpacklo_epi16(zero, h));  // bits << 16
  hi = _mm_castsi128_ps(_mm_unpackhi_epi16(zero, h));
}

/// heatmap::exact_min_and_finite for rows of contiguous elements, width a multiple of 8: the
/// same minimum (minps ignores NaN as the scalar `v < m ? v : m` does; only the sign of a zero
/// minimum may differ, which no check can see) and the same finiteness (v - v is NaN exactly
/// for Inf and NaN). Signed maps (MSE heads) take this re-read every time: with it, 50 signed
/// 64x64 maps decode in 1.6-2.1x the time of 50 clean ones, 3.3-3.9x with the scalar re-read
/// (benchmarks/README.md).
template <typename T>
void exact_min_and_finite_sse(const Plane<T>& plane, ScanResult& result) {
  __m128 min0 = _mm_set1_ps(std::numeric_limits<float>::infinity()), min1 = min0;
  __m128 bad = _mm_setzero_ps();
  for (TensorIndex y = 0; y < plane.height; ++y) {
    const T* row = plane.data + y * plane.stride_y;
    for (TensorIndex x = 0; x < plane.width; x += 8) {
      __m128 lo, hi;
      heatmap::load8(row + x, lo, hi);
      min0 = _mm_min_ps(lo, min0);
      min1 = _mm_min_ps(hi, min1);
      bad = _mm_or_ps(bad, _mm_cmpunord_ps(_mm_sub_ps(lo, lo), _mm_sub_ps(hi, hi)));
    }
  }
  alignas(16) float lanes[8];
  _mm_store_ps(lanes, min0);
  _mm_store_ps(lanes + 4, min1);
  float lowest = std::numeric_limits<float>::infinity();
  for (const float v : lanes) lowest = v < lowest ? v : lowest;
  result.min_value = lowest;
  result.non_finite = result.non_finite || _mm_movemask_ps(bad) != 0;
}

/// The state of the vector scan (see heatmap::scan_sse): lane-wise running max, the row where
/// each lane last rose, and the byte-wise max of the raw bits.
struct SseScan {
  __m128 best = _mm_set1_ps(-std::numeric_limits<float>::infinity());
  __m128i best_row = _mm_set1_epi32(-1);
  __m128i bytes0 = _mm_setzero_si128(), bytes1 = _mm_setzero_si128();
  __m128 max0 = best, max1 = best;

  void begin_row() { max0 = max1 = _mm_set1_ps(-std::numeric_limits<float>::infinity()); }
  void add(__m128 lo, __m128 hi) {
    max0 = _mm_max_ps(lo, max0);
    max1 = _mm_max_ps(hi, max1);
    bytes0 = _mm_max_epu8(bytes0, _mm_castps_si128(lo));
    bytes1 = _mm_max_epu8(bytes1, _mm_castps_si128(hi));
  }
  void end_row(TensorIndex y) {
    const __m128 row_max = _mm_max_ps(max0, max1);
    const __m128i rose = _mm_castps_si128(_mm_cmpgt_ps(row_max, best));
    best = _mm_max_ps(row_max, best);
    best_row = _mm_or_si128(_mm_and_si128(rose, _mm_set1_epi32(static_cast<int>(y))), _mm_andnot_si128(rose, best_row));
  }
  template <typename T>
  ScanResult finish(const Plane<T>& plane) const {
    ScanResult result;
    alignas(16) float lane_best[4];
    alignas(16) std::int32_t lane_row[4];
    alignas(16) std::uint8_t bytes[16];
    _mm_store_ps(lane_best, best);
    _mm_store_si128(reinterpret_cast<__m128i*>(lane_row), best_row);
    _mm_store_si128(reinterpret_cast<__m128i*>(bytes), _mm_max_epu8(bytes0, bytes1));
    float top = -std::numeric_limits<float>::infinity();
    bool suspicious = false;
    for (int l = 0; l < 4; ++l) {
      top = lane_best[l] > top ? lane_best[l] : top;
      suspicious = suspicious || bytes[4 * l + 3] > 0x7E;  // little-endian: byte 3 is the top
    }
    TensorIndex row = -1;
    for (int l = 0; l < 4; ++l)
      if (lane_row[l] >= 0 && lane_best[l] == top && (row < 0 || lane_row[l] < row)) row = lane_row[l];
    if (suspicious)
      heatmap::exact_min_and_finite_sse(plane, result);
    else
      result.min_value = 0.0f;  // every element is finite and >= +0
    heatmap::locate_peak(plane, row, top, result);
    return result;
  }
};

/// Rows of contiguous elements, width a multiple of 8. Lane-wise running max, with the row
/// where each lane last rose (strictly, so the earliest row wins ties). maxps(v, m) is
/// v > m ? v : m, so NaN never wins. Everything else is one byte-wise unsigned max of the
/// raw bits: a float's top byte is sign << 7 | exponent >> 1, so a top byte above 0x7E
/// means a negative value (incl. -0), Inf, NaN or a value >= 2^127. Only then is the map
/// re-read exactly (vectorised too); clean maps cost two instructions per four elements.
template <typename T>
ScanResult scan_sse(const Plane<T>& plane) {
  SseScan scan;
  for (TensorIndex y = 0; y < plane.height; ++y) {
    const T* row = plane.data + y * plane.stride_y;
    scan.begin_row();
    for (TensorIndex x = 0; x < plane.width; x += 8) {
      __m128 lo, hi;
      heatmap::load8(row + x, lo, hi);
      scan.add(lo, hi);
    }
    scan.end_row(y);
  }
  return scan.finish(plane);
}
#endif

#if HEATPOSE_DETAIL_HEATMAP_F16C
/// heatmap::scan_sse for fp16 with F16C: eight halves -> floats in two instructions (exact
/// for every non-NaN half, like to_float(Float16); NaNs stay NaN, and any NaN sends the
/// scan to its exact re-read either way).
__attribute__((target("avx,f16c"))) inline ScanResult scan_f16c(const Plane<Float16>& plane) {
  SseScan scan;
  for (TensorIndex y = 0; y < plane.height; ++y) {
    const Float16* row = plane.data + y * plane.stride_y;
    scan.begin_row();
    for (TensorIndex x = 0; x < plane.width; x += 8) {
      const __m128i h = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x));
      scan.add(reinterpret_cast<__m128>(__builtin_ia32_vcvtph2ps(reinterpret_cast<__v8hi>(h))),
               reinterpret_cast<__m128>(__builtin_ia32_vcvtph2ps(reinterpret_cast<__v8hi>(_mm_unpackhi_epi64(h, h)))));
    }
    scan.end_row(y);
  }
  return scan.finish(plane);
}

/// Whether fp16 scans use F16C: the CPU has it (checked once), unless a test turned it off
/// (heatmap::f16c_override: -1 = auto, 0 = off, 1 = on when supported).
inline int& f16c_override() {
  static int mode = -1;
  return mode;
}
/// CPUID.1: ECX bit 29 F16C, 28 AVX, 27 OSXSAVE; XCR0 bits 1-2: the OS saves XMM/YMM state
/// (F16C instructions are VEX-encoded).
inline bool cpu_has_f16c() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d)) return false;
  if ((c & (7u << 27)) != (7u << 27)) return false;
  unsigned lo = 0, hi = 0;
  __asm__("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
  return (lo & 6u) == 6u;
}
inline bool use_f16c() {
  static const bool supported = heatmap::cpu_has_f16c();
  return supported && heatmap::f16c_override() != 0;
}
#endif

/// Converts the window [x0, x0 + w) x [y0, y0 + h) of a map to floats, row-major in `out`
/// (the fp16 refinement reads this instead of converting each stencil tap again). F16C for
/// full blocks of 8 inside the row (never reading past it), the exact scalar reader otherwise.
template <typename T>
void window_to_float(const Plane<T>& plane, TensorIndex x0, TensorIndex y0, TensorIndex w, TensorIndex h, float* out) {
  for (TensorIndex y = 0; y < h; ++y)
    for (TensorIndex x = 0; x < w; ++x) out[y * w + x] = plane.at(y0 + y, x0 + x);
}

#if HEATPOSE_DETAIL_HEATMAP_F16C
__attribute__((target("avx,f16c"))) inline void window_to_float_f16c(const Plane<Float16>& plane, TensorIndex x0,
                                                                     TensorIndex y0, TensorIndex w, TensorIndex h,
                                                                     float* out) {
  for (TensorIndex y = 0; y < h; ++y) {
    const Float16* row = plane.data + (y0 + y) * plane.stride_y + x0;
    float* dst = out + y * w;
    TensorIndex x = 0;
    for (; x + 8 <= w; x += 8) {
      const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x));
      _mm_storeu_ps(dst + x, reinterpret_cast<__m128>(__builtin_ia32_vcvtph2ps(reinterpret_cast<__v8hi>(v))));
      _mm_storeu_ps(dst + x + 4, reinterpret_cast<__m128>(
                                     __builtin_ia32_vcvtph2ps(reinterpret_cast<__v8hi>(_mm_unpackhi_epi64(v, v)))));
    }
    for (; x < w; ++x) dst[x] = to_float(row[x]);
  }
}

inline void window_to_float(const Plane<Float16>& plane, TensorIndex x0, TensorIndex y0, TensorIndex w, TensorIndex h,
                            float* out) {
  if (plane.stride_x == 1 && heatmap::use_f16c()) {
    window_to_float_f16c(plane, x0, y0, w, h, out);
    return;
  }
  heatmap::window_to_float<Float16>(plane, x0, y0, w, h, out);  // the portable reader
}
#endif

/// Reads every element once: max, first argmax in row-major order (as numpy), whether any
/// element is NaN or +-Inf, and the min when it is negative. A cheap probe (the sum in the
/// scalar path, the top bytes in the vector path) decides whether the map must be re-read
/// exactly; clean maps never are.
template <typename T>
ScanResult scan(const Plane<T>& plane) {
#if HEATPOSE_DETAIL_HEATMAP_SSE2
  if (plane.stride_x == 1 && plane.width % 8 == 0) {
#if HEATPOSE_DETAIL_HEATMAP_F16C
    if constexpr (std::is_same<T, Float16>::value)
      if (heatmap::use_f16c()) return scan_f16c(plane);
#endif
    return heatmap::scan_sse(plane);
  }
#endif
  return heatmap::scan_scalar(plane);
}

/// Largest blur radius handled (kernel of 2 * 32 + 1 taps): keeps the stencil on the stack.
constexpr int kMaxBlurRadius = 32;

/// Normalised 1-D Gaussian taps w[0..2r] for standard deviation `sigma` (r = 0: {1}).
template <typename Scalar>
void gaussian_taps(Scalar sigma, int radius, Scalar* taps) {
  if (radius <= 0) {
    taps[0] = Scalar(1);
    return;
  }
  const Scalar inv_two_var = Scalar(1) / (Scalar(2) * sigma * sigma);
  Scalar sum = 0;
  for (int i = -radius; i <= radius; ++i) {
    const Scalar d = static_cast<Scalar>(i);
    taps[i + radius] = std::exp(-d * d * inv_two_var);
    sum += taps[i + radius];
  }
  for (int i = 0; i <= 2 * radius; ++i) taps[i] /= sum;
}

/// The blurred map B = (wy wx^T) * map at the 3x3 stencil around (cx, cy), out[dy + 1][dx + 1].
/// Precondition: the stencil and both kernels stay on the map (the caller sizes rx, ry).
/// Only the 3 x (3 + 2 rx) column sums and the 9 row sums are computed: the Newton step needs
/// nothing else, and rescaling B (DARK rescales it to the raw maximum) only adds a constant
/// to log B, which leaves its gradient and Hessian unchanged.
template <typename Scalar, typename T>
void blurred_stencil(const Plane<T>& plane, TensorIndex cx, TensorIndex cy, int rx, int ry, const Scalar* wx,
                     const Scalar* wy, Scalar out[3][3]) {
  constexpr int kColumns = 3 + 2 * kMaxBlurRadius;
  Scalar column_sums[3][kColumns];
  const int columns = 3 + 2 * rx;
  const TensorIndex x_first = cx - 1 - rx;
  for (int dy = 0; dy < 3; ++dy) {
    const TensorIndex y_first = cy - 1 + dy - ry;
    for (int j = 0; j < columns; ++j) {
      Scalar sum = 0;
      for (int i = 0; i <= 2 * ry; ++i) sum += wy[i] * static_cast<Scalar>(plane.at(y_first + i, x_first + j));
      column_sums[dy][j] = sum;
    }
  }
  for (int dy = 0; dy < 3; ++dy)
    for (int dx = 0; dx < 3; ++dx) {
      Scalar sum = 0;
      for (int j = 0; j <= 2 * rx; ++j) sum += wx[j] * column_sums[dy][dx + j];
      out[dy][dx] = sum;
    }
}

}  // namespace heatmap
}  // namespace detail
}  // namespace heatpose
