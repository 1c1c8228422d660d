#include "core/detect/perspective_warp.hpp"

#include <algorithm>
#include <atomic>
#include <climits>
#include <cstdint>
#include <cstring>

#include <opencv2/core/hal/intrin.hpp>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace aw {
namespace {

std::atomic<WarpIsa> g_isa_limit{WarpIsa::kAvx512};

// OpenCV's bilinear warp maps destination pixels in blocks of 16 rows by 1024 / 16 columns;
// each pixel's source position is computed from its block's left column, so the rounding can
// depend on the block width (the test's homographies do not show it; kept to be safe).
constexpr int kBlockArea = 32 * 32;
constexpr int kSubBits = 5;  // INTER_BITS: 1/32 px sub-pixel positions
constexpr int kSubMask = (1 << kSubBits) - 1;
constexpr double kSubScale = 1 << kSubBits;

// The SSE semantics of min/max/round OpenCV's vector map code has (a NaN position rounds to
// INT_MIN, i.e. far outside): the scalar tail must give what the vector lanes give.
inline int ClampRound(double v) {
  const double lo = INT_MIN, hi = INT_MAX;
  v = hi < v ? hi : v;
  v = lo > v ? lo : v;
  return cvRound(v);
}

inline int SaturateShort(int v) {
  return std::clamp(v, -32768, 32767);
}

#if defined(__x86_64__)
// The vector loop of Coords with 4 doubles a lane group instead of 2: the same IEEE operations
// in the same order (AVX only: no FMA in the target, so no contraction), the same min/max
// operand order (a NaN position passes through and rounds to INT_MIN) and the same
// round-to-nearest-even conversion; so each lane's result is the SSE2 loop's. Returns how many
// of the n pixels it did (a multiple of 4).
__attribute__((target("avx"))) int CoordsAvx(const double* M, double X0, double Y0, double W0,
                                             int x1_begin, int n, int* fx, int* fy) {
  const __m256d vm0 = _mm256_set1_pd(M[0]), vm3 = _mm256_set1_pd(M[3]), vm6 = _mm256_set1_pd(M[6]),
                vx0 = _mm256_set1_pd(X0), vy0 = _mm256_set1_pd(Y0), vw0 = _mm256_set1_pd(W0),
                vscale = _mm256_set1_pd(kSubScale), vzero = _mm256_setzero_pd(),
                vlo = _mm256_set1_pd(INT_MIN), vhi = _mm256_set1_pd(INT_MAX),
                vfour = _mm256_set1_pd(4.0);
  const double b = x1_begin;
  __m256d xa = _mm256_set_pd(b + 3.0, b + 2.0, b + 1.0, b);
  int k = 0;
  for (; k + 4 <= n; k += 4) {
    __m256d w = _mm256_add_pd(vw0, _mm256_mul_pd(vm6, xa));
    const __m256d is_zero = _mm256_cmp_pd(w, vzero, _CMP_EQ_OQ);
    // 0 where w == 0 (the bits of +0.0, as the select gives), as a mask: a blend with a
    // constant zero lets GCC split the lanes into branches.
    w = _mm256_andnot_pd(is_zero, _mm256_div_pd(vscale, w));
    const __m256d px = _mm256_max_pd(
        vlo, _mm256_min_pd(vhi, _mm256_mul_pd(_mm256_add_pd(vx0, _mm256_mul_pd(vm0, xa)), w)));
    const __m256d py = _mm256_max_pd(
        vlo, _mm256_min_pd(vhi, _mm256_mul_pd(_mm256_add_pd(vy0, _mm256_mul_pd(vm3, xa)), w)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(fx + k), _mm256_cvtpd_epi32(px));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(fy + k), _mm256_cvtpd_epi32(py));
    xa = _mm256_add_pd(xa, vfour);
  }
  return k;
}

// CoordsAvx with 8 doubles a lane group (AVX-512F): the same IEEE operations in the same
// order, the same min/max operand order and rounding, a zero w masked to +0.0 as the select
// gives; so each lane's result is the SSE2 loop's. Returns how many of the n pixels it did (a
// multiple of 8).
__attribute__((target("avx512f"))) int CoordsAvx512(const double* M, double X0, double Y0,
                                                    double W0, int x1_begin, int n, int* fx,
                                                    int* fy) {
  const __m512d vm0 = _mm512_set1_pd(M[0]), vm3 = _mm512_set1_pd(M[3]), vm6 = _mm512_set1_pd(M[6]),
                vx0 = _mm512_set1_pd(X0), vy0 = _mm512_set1_pd(Y0), vw0 = _mm512_set1_pd(W0),
                vscale = _mm512_set1_pd(kSubScale), vzero = _mm512_setzero_pd(),
                vlo = _mm512_set1_pd(INT_MIN), vhi = _mm512_set1_pd(INT_MAX),
                veight = _mm512_set1_pd(8.0);
  const __m256i izero = _mm256_setzero_si256();
  const __mmask8 kAll = 0xFF;
  const double b = x1_begin;
  __m512d xa = _mm512_set_pd(b + 7.0, b + 6.0, b + 5.0, b + 4.0, b + 3.0, b + 2.0, b + 1.0, b);
  int k = 0;
  for (; k + 8 <= n; k += 8) {
    const __m512d w0 = _mm512_add_pd(vw0, _mm512_mul_pd(vm6, xa));
    const __mmask8 nonzero = _mm512_cmp_pd_mask(w0, vzero, _CMP_NEQ_UQ);
    const __m512d w = _mm512_maskz_div_pd(nonzero, vscale, w0);
    // The all-lanes masked forms: GCC 12's unmasked ones pass an undefined vector through,
    // which -Wmaybe-uninitialized reports.
    const __m512d px = _mm512_mask_max_pd(
        vzero, kAll, vlo,
        _mm512_mask_min_pd(vzero, kAll, vhi,
                           _mm512_mul_pd(_mm512_add_pd(vx0, _mm512_mul_pd(vm0, xa)), w)));
    const __m512d py = _mm512_mask_max_pd(
        vzero, kAll, vlo,
        _mm512_mask_min_pd(vzero, kAll, vhi,
                           _mm512_mul_pd(_mm512_add_pd(vy0, _mm512_mul_pd(vm3, xa)), w)));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(fx + k),
                        _mm512_mask_cvtpd_epi32(izero, kAll, px));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(fy + k),
                        _mm512_mask_cvtpd_epi32(izero, kAll, py));
    xa = _mm512_add_pd(xa, veight);
  }
  return k;
}

// Static initialisation may run before libgcc's CPU probe: run it first.
const bool kHaveAvx = [] {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx") != 0;
}();
const bool kHaveAvx512 = [] {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") != 0;
}();
#endif

}  // namespace

PerspectiveWarp::PerspectiveWarp(const cv::Mat& src, const cv::Matx33d& curr_from_prev,
                                 cv::Size dst_size)
    : src_(src), dst_size_(dst_size) {
  CV_Assert(src.type() == CV_8UC1);
  // As warpPerspective: the destination-to-source map is the inverse (LU, in place).
  cv::Mat m(3, 3, CV_64F, m_);
  cv::Mat(curr_from_prev).copyTo(m);
  cv::invert(m, m);
  const int bh = std::min(16, dst_size.height);
  const int bw = std::min(kBlockArea / std::max(bh, 1), dst_size.width);
  block_w_ = std::max(bw, 1);
}

void PerspectiveWarp::Coords(int y, int x, int n, int* fx, int* fy) const {
  const int xb = x / block_w_ * block_w_;
  const double* M = m_;
  // Evaluated exactly as OpenCV does (left to right, no contraction on the x86-64 baseline).
  const double X0 = M[0] * xb + M[1] * y + M[2];
  const double Y0 = M[3] * xb + M[4] * y + M[5];
  const double W0 = M[6] * xb + M[7] * y + M[8];
  const int x1_begin = x - xb;
  int k = 0;
#if defined(__x86_64__)
  const WarpIsa isa = g_isa_limit.load(std::memory_order_relaxed);
  if (kHaveAvx512 && isa >= WarpIsa::kAvx512)
    k = CoordsAvx512(M, X0, Y0, W0, x1_begin, n, fx, fy);
  else if (kHaveAvx && isa >= WarpIsa::kAvx)
    k = CoordsAvx(M, X0, Y0, W0, x1_begin, n, fx, fy);
#endif
#if CV_SIMD128_64F
  const cv::v_float64x2 vm0 = cv::v_setall_f64(M[0]), vm3 = cv::v_setall_f64(M[3]),
                        vm6 = cv::v_setall_f64(M[6]), vx0 = cv::v_setall_f64(X0),
                        vy0 = cv::v_setall_f64(Y0), vw0 = cv::v_setall_f64(W0),
                        vscale = cv::v_setall_f64(kSubScale), vzero = cv::v_setzero_f64(),
                        vlo = cv::v_setall_f64(INT_MIN), vhi = cv::v_setall_f64(INT_MAX),
                        vtwo = cv::v_setall_f64(2.0), vfour = cv::v_setall_f64(4.0);
  cv::v_float64x2 xa(x1_begin + k, x1_begin + k + 1.0);
  cv::v_float64x2 xc = xa + vtwo;
  for (; k + 4 <= n; k += 4) {
    cv::v_float64x2 wa = vw0 + vm6 * xa, wc = vw0 + vm6 * xc;
    wa = cv::v_select(wa == vzero, vzero, vscale / wa);
    wc = cv::v_select(wc == vzero, vzero, vscale / wc);
    const cv::v_float64x2 pxa = cv::v_max(vlo, cv::v_min(vhi, (vx0 + vm0 * xa) * wa));
    const cv::v_float64x2 pxc = cv::v_max(vlo, cv::v_min(vhi, (vx0 + vm0 * xc) * wc));
    const cv::v_float64x2 pya = cv::v_max(vlo, cv::v_min(vhi, (vy0 + vm3 * xa) * wa));
    const cv::v_float64x2 pyc = cv::v_max(vlo, cv::v_min(vhi, (vy0 + vm3 * xc) * wc));
    cv::v_store(fx + k, cv::v_round(pxa, pxc));
    cv::v_store(fy + k, cv::v_round(pya, pyc));
    xa = xa + vfour;
    xc = xc + vfour;
  }
#endif
  for (; k < n; ++k) {
    const double x1 = x1_begin + k;
    double w = W0 + M[6] * x1;
    w = w != 0.0 ? kSubScale / w : 0.0;
    fx[k] = ClampRound((X0 + M[0] * x1) * w);
    fy[k] = ClampRound((Y0 + M[3] * x1) * w);
  }
}

uchar PerspectiveWarp::Sample(int fx, int fy) const {
  // remap's fixed point: source pixel as a short, weights (32 - a) and a per axis; the 15-bit
  // weight table's products are these exactly (its (0, 0) entry, 32767 + 1 at the far corner,
  // rounds to the same value), so the sum is taken in two exact integer steps.
  const int sx = SaturateShort(fx >> kSubBits), sy = SaturateShort(fy >> kSubBits);
  const int ax = fx & kSubMask, ay = fy & kSubMask;
  const int w = src_.cols, h = src_.rows;
  int v00, v01, v10, v11;
  if (static_cast<unsigned>(sx) < static_cast<unsigned>(w - 1) &&
      static_cast<unsigned>(sy) < static_cast<unsigned>(h - 1)) {
    const uchar* p = src_.ptr<uchar>(sy) + sx;
    const size_t step = src_.step[0];
    v00 = p[0];
    v01 = p[1];
    v10 = p[step];
    v11 = p[step + 1];
  } else {
    // Constant border 0: a neighbour outside the source contributes 0.
    const auto at = [&](int cx, int cy) {
      return cx >= 0 && cy >= 0 && cx < w && cy < h ? src_.ptr<uchar>(cy)[cx] : 0;
    };
    v00 = at(sx, sy);
    v01 = at(sx + 1, sy);
    v10 = at(sx, sy + 1);
    v11 = at(sx + 1, sy + 1);
  }
  const int top = (v00 << kSubBits) + ax * (v01 - v00);
  const int bottom = (v10 << kSubBits) + ax * (v11 - v10);
  const int sum = (top << kSubBits) + ay * (bottom - top);  // weights x 1024
  return static_cast<uchar>((sum + 512) >> 10);
}

namespace {

// Sample for n pixels in three loops the compiler vectorises around the gather. Pixels whose
// 2 x 2 neighbourhood is not inside the source read a clamped (safe) position here and are
// marked in `border` for the caller to redo exactly; returns whether there is any.
// Integer only (exact in any instruction set): cloned for AVX2, picked at load time.
__attribute__((target_clones("avx2", "default"))) bool SampleBlock(
    const uchar* __restrict src, size_t step, int max_sx, int max_sy, const int* __restrict fx,
    const int* __restrict fy, int n, uchar* __restrict border, uchar* __restrict out) {
  int ofs[1024];
  int16_t ax[1024], ay[1024];
  int any_border = 0;
  for (int k = 0; k < n; ++k) {
    const int sx = fx[k] >> kSubBits, sy = fy[k] >> kSubBits;
    const int cx = std::clamp(sx, 0, max_sx), cy = std::clamp(sy, 0, max_sy);
    const uchar b = (cx != sx) | (cy != sy);
    border[k] = b;
    any_border |= b;
    ofs[k] = cy * static_cast<int>(step) + cx;
    ax[k] = static_cast<int16_t>(fx[k] & kSubMask);
    ay[k] = static_cast<int16_t>(fy[k] & kSubMask);
  }
  int16_t v00[1024], v01[1024], v10[1024], v11[1024];
  for (int k = 0; k < n; ++k) {
    const uchar* p = src + ofs[k];
    v00[k] = p[0];
    v01[k] = p[1];
    v10[k] = p[step];
    v11[k] = p[step + 1];
  }
  for (int k = 0; k < n; ++k) {
    const int16_t top = static_cast<int16_t>((v00[k] << kSubBits) + ax[k] * (v01[k] - v00[k]));
    const int16_t bottom = static_cast<int16_t>((v10[k] << kSubBits) + ax[k] * (v11[k] - v10[k]));
    const int sum = (top << kSubBits) + ay[k] * (bottom - top);
    out[k] = static_cast<uchar>((sum + 512) >> 10);
  }
  return any_border != 0;
}

#if defined(__x86_64__)
// SampleBlock's interior case, 8 pixels at a time with AVX2 gathers, for the first n / 8 x 8
// pixels: the same clamp, border flags and integer arithmetic (exact), so the same bytes. Each
// pixel's 2 x 2 neighbourhood comes from two 4-byte gathers: at (cx, cy), whose low bytes are
// v00 v01, and at (cx - 2, cy + 1), whose high bytes are v10 v11. Both reads stay inside the
// image's rows cy and cy + 1 (cy <= rows - 2, step >= 2), so never outside the buffer.
// Returns how many pixels it did; *any_border is set when one of them is a border pixel.
__attribute__((target("avx2"))) int SampleBlockAvx2(const uchar* src, size_t step, int max_sx,
                                                    int max_sy, const int* fx, const int* fy, int n,
                                                    uchar* border, uchar* out, bool* any_border) {
  const __m256i vzero = _mm256_setzero_si256(), vmax_sx = _mm256_set1_epi32(max_sx),
                vmax_sy = _mm256_set1_epi32(max_sy),
                vstep = _mm256_set1_epi32(static_cast<int>(step)),
                vmask = _mm256_set1_epi32(kSubMask), v255 = _mm256_set1_epi32(255),
                vone = _mm256_set1_epi32(1), vhalf = _mm256_set1_epi32(512);
  const uchar* below = src + step - 2;
  __m256i any = vzero;
  int k = 0;
  for (; k + 8 <= n; k += 8) {
    const __m256i vfx = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(fx + k));
    const __m256i vfy = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(fy + k));
    const __m256i sx = _mm256_srai_epi32(vfx, kSubBits), sy = _mm256_srai_epi32(vfy, kSubBits);
    const __m256i cx = _mm256_min_epi32(_mm256_max_epi32(sx, vzero), vmax_sx);
    const __m256i cy = _mm256_min_epi32(_mm256_max_epi32(sy, vzero), vmax_sy);
    const __m256i same = _mm256_and_si256(_mm256_cmpeq_epi32(cx, sx), _mm256_cmpeq_epi32(cy, sy));
    const __m256i b = _mm256_andnot_si256(same, vone);  // 1 at a border pixel
    any = _mm256_or_si256(any, b);
    const __m256i ofs = _mm256_add_epi32(_mm256_mullo_epi32(cy, vstep), cx);
    const __m256i up = _mm256_i32gather_epi32(reinterpret_cast<const int*>(src), ofs, 1);
    const __m256i down = _mm256_i32gather_epi32(reinterpret_cast<const int*>(below), ofs, 1);
    const __m256i v00 = _mm256_and_si256(up, v255);
    const __m256i v01 = _mm256_and_si256(_mm256_srli_epi32(up, 8), v255);
    const __m256i v10 = _mm256_and_si256(_mm256_srli_epi32(down, 16), v255);
    const __m256i v11 = _mm256_srli_epi32(down, 24);
    const __m256i ax = _mm256_and_si256(vfx, vmask), ay = _mm256_and_si256(vfy, vmask);
    const __m256i top = _mm256_add_epi32(_mm256_slli_epi32(v00, kSubBits),
                                         _mm256_mullo_epi32(ax, _mm256_sub_epi32(v01, v00)));
    const __m256i bottom = _mm256_add_epi32(_mm256_slli_epi32(v10, kSubBits),
                                            _mm256_mullo_epi32(ax, _mm256_sub_epi32(v11, v10)));
    const __m256i sum = _mm256_add_epi32(_mm256_slli_epi32(top, kSubBits),
                                         _mm256_mullo_epi32(ay, _mm256_sub_epi32(bottom, top)));
    const __m256i res = _mm256_srai_epi32(_mm256_add_epi32(sum, vhalf), 10);
    // 8 x int32 (0..255) -> 8 bytes: per 128-bit lane the low 4 bytes after two packs.
    const __m256i r8 = _mm256_packus_epi16(_mm256_packus_epi32(res, res), vzero);
    const __m256i b8 = _mm256_packus_epi16(_mm256_packus_epi32(b, b), vzero);
    const int r_lo = _mm_cvtsi128_si32(_mm256_castsi256_si128(r8));
    const int r_hi = _mm_cvtsi128_si32(_mm256_extracti128_si256(r8, 1));
    const int b_lo = _mm_cvtsi128_si32(_mm256_castsi256_si128(b8));
    const int b_hi = _mm_cvtsi128_si32(_mm256_extracti128_si256(b8, 1));
    std::memcpy(out + k, &r_lo, 4);
    std::memcpy(out + k + 4, &r_hi, 4);
    std::memcpy(border + k, &b_lo, 4);
    std::memcpy(border + k + 4, &b_hi, 4);
  }
  *any_border = !_mm256_testz_si256(any, any);
  return k;
}

// The interior case again, 16 pixels at a time, without gathers, for maps that are locally
// near a translation (every camera-motion homography between consecutive frames). Each half of
// 8 pixels qualifies when its pixels share one source row and their source columns lie within
// 15 bytes of the half's first one: then one 16-byte load of each of the two source rows holds
// all their 2 x 2 neighbourhoods, and byte shuffles pick them out (one 128-bit lane per half).
// The same integer arithmetic as SampleBlock (the two-step sum written as
// top * (32 - ay) + bottom * ay, the same integer), so the same bytes. A group of 16 with a half
// that does not qualify goes through SampleBlockAvx2. Returns how many pixels it did
// (n / 16 x 16); *any_border is set when one of them is a border pixel.
__attribute__((target("avx2"))) inline __m256i Pack16(__m256i a, __m256i b) {
  // 2 x 8 int32 (each in int16's range) -> 16 int16 in order: a in the low lane.
  return _mm256_permute4x64_epi64(_mm256_packs_epi32(a, b), 0xD8);
}

__attribute__((target("avx2"))) int SampleBlockShuffleAvx2(const uchar* src, size_t step, int cols,
                                                           int max_sy, const int* fx, const int* fy,
                                                           int n, uchar* border, uchar* out,
                                                           bool* any_border) {
  const __m256i v14 = _mm256_set1_epi32(14), vmask = _mm256_set1_epi32(kSubMask),
                v32 = _mm256_set1_epi16(1 << kSubBits), vone = _mm256_set1_epi16(1),
                vzero_high = _mm256_set1_epi16(static_cast<short>(0x8000)),  // shuffle: a 0 byte
      vhalf = _mm256_set1_epi32(512);
  const int max_base = cols - 16;  // the 16-byte loads stay inside the row
  bool any = false;
  int k = 0;
  for (; k + 16 <= n; k += 16) {
    const __m256i fx_a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(fx + k));
    const __m256i fx_b = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(fx + k + 8));
    const __m256i fy_a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(fy + k));
    const __m256i fy_b = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(fy + k + 8));
    const __m256i sx_a = _mm256_srai_epi32(fx_a, kSubBits);
    const __m256i sx_b = _mm256_srai_epi32(fx_b, kSubBits);
    const __m256i sy_a = _mm256_srai_epi32(fy_a, kSubBits);
    const __m256i sy_b = _mm256_srai_epi32(fy_b, kSubBits);
    const int base_a = _mm_cvtsi128_si32(_mm256_castsi256_si128(sx_a));
    const int base_b = _mm_cvtsi128_si32(_mm256_castsi256_si128(sx_b));
    const int row_a = _mm_cvtsi128_si32(_mm256_castsi256_si128(sy_a));
    const int row_b = _mm_cvtsi128_si32(_mm256_castsi256_si128(sy_b));
    const __m256i d_a = _mm256_sub_epi32(sx_a, _mm256_set1_epi32(base_a));
    const __m256i d_b = _mm256_sub_epi32(sx_b, _mm256_set1_epi32(base_b));
    const __m256i ok = _mm256_and_si256(  // per half: 0 <= d <= 14 and one source row
        _mm256_and_si256(_mm256_cmpeq_epi32(_mm256_max_epu32(d_a, v14), v14),
                         _mm256_cmpeq_epi32(sy_a, _mm256_set1_epi32(row_a))),
        _mm256_and_si256(_mm256_cmpeq_epi32(_mm256_max_epu32(d_b, v14), v14),
                         _mm256_cmpeq_epi32(sy_b, _mm256_set1_epi32(row_b))));
    if (base_a < 0 || base_a > max_base || base_b < 0 || base_b > max_base || row_a < 0 ||
        row_a > max_sy || row_b < 0 || row_b > max_sy || _mm256_movemask_epi8(ok) != -1) {
      bool b = false;
      SampleBlockAvx2(src, step, cols - 2, max_sy, fx + k, fy + k, 16, border + k, out + k, &b);
      any |= b;
      continue;
    }
    const uchar* pa = src + static_cast<size_t>(row_a) * step + base_a;
    const uchar* pb = src + static_cast<size_t>(row_b) * step + base_b;
    const __m256i r0 = _mm256_inserti128_si256(
        _mm256_castsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(pa))),
        _mm_loadu_si128(reinterpret_cast<const __m128i*>(pb)), 1);
    const __m256i r1 = _mm256_inserti128_si256(
        _mm256_castsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(pa + step))),
        _mm_loadu_si128(reinterpret_cast<const __m128i*>(pb + step)), 1);
    const __m256i i0 = _mm256_or_si256(Pack16(d_a, d_b), vzero_high);
    const __m256i i1 = _mm256_add_epi16(i0, vone);
    const __m256i v00 = _mm256_shuffle_epi8(r0, i0), v01 = _mm256_shuffle_epi8(r0, i1);
    const __m256i v10 = _mm256_shuffle_epi8(r1, i0), v11 = _mm256_shuffle_epi8(r1, i1);
    const __m256i ax = Pack16(_mm256_and_si256(fx_a, vmask), _mm256_and_si256(fx_b, vmask));
    const __m256i ay = Pack16(_mm256_and_si256(fy_a, vmask), _mm256_and_si256(fy_b, vmask));
    const __m256i top = _mm256_add_epi16(_mm256_slli_epi16(v00, kSubBits),
                                         _mm256_mullo_epi16(ax, _mm256_sub_epi16(v01, v00)));
    const __m256i bottom = _mm256_add_epi16(_mm256_slli_epi16(v10, kSubBits),
                                            _mm256_mullo_epi16(ax, _mm256_sub_epi16(v11, v10)));
    const __m256i wy = _mm256_sub_epi16(v32, ay);
    // Per lane: pixels 0-3 of the half from the low unpack, 4-7 from the high one.
    const __m256i s_lo =
        _mm256_madd_epi16(_mm256_unpacklo_epi16(top, bottom), _mm256_unpacklo_epi16(wy, ay));
    const __m256i s_hi =
        _mm256_madd_epi16(_mm256_unpackhi_epi16(top, bottom), _mm256_unpackhi_epi16(wy, ay));
    const __m256i res = _mm256_packs_epi32(_mm256_srai_epi32(_mm256_add_epi32(s_lo, vhalf), 10),
                                           _mm256_srai_epi32(_mm256_add_epi32(s_hi, vhalf), 10));
    const __m256i r8 = _mm256_permute4x64_epi64(_mm256_packus_epi16(res, res), 0x08);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + k), _mm256_castsi256_si128(r8));
    std::memset(border + k, 0, 16);
  }
  *any_border = any;
  return k;
}

// Static initialisation may run before libgcc's CPU probe: run it first.
const bool kHaveAvx2 = [] {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") != 0;
}();
#endif

}  // namespace

void PerspectiveWarp::Row(int y, int x_begin, int x_end, uchar* out) const {
  int fx[kBlockArea], fy[kBlockArea];
  const int max_sx = src_.cols - 2, max_sy = src_.rows - 2;
  for (int x = x_begin; x < x_end;) {
    const int block_end = std::min(x / block_w_ * block_w_ + block_w_, x_end);
    const int n = block_end - x;
    Coords(y, x, n, fx, fy);
    uchar* o = out + (x - x_begin);
    uchar border[kBlockArea];
    if (max_sx < 0 || max_sy < 0) {  // a source under 2 x 2 px: no interior at all
      for (int k = 0; k < n; ++k) o[k] = Sample(fx[k], fy[k]);
    } else {
      int done = 0;
      bool any_border = false;
#if defined(__x86_64__)
      if (kHaveAvx2 && g_isa_limit.load(std::memory_order_relaxed) >= WarpIsa::kAvx2)
        done = SampleBlockShuffleAvx2(src_.data, src_.step[0], src_.cols, max_sy, fx, fy, n, border,
                                      o, &any_border);
#endif
      if (done < n)
        any_border |= SampleBlock(src_.data, src_.step[0], max_sx, max_sy, fx + done, fy + done,
                                  n - done, border + done, o + done);
      if (any_border)
        for (int k = 0; k < n; ++k)
          if (border[k]) o[k] = Sample(fx[k], fy[k]);
    }
    x = block_end;
  }
}

uchar PerspectiveWarp::At(int x, int y) const {
  int fx, fy;
  Coords(y, x, 1, &fx, &fy);
  return Sample(fx, fy);
}

WarpIsa LimitWarpIsa(WarpIsa isa) {
  return g_isa_limit.exchange(isa);
}

void WarpPerspectiveExact(const cv::Mat& src, const cv::Matx33d& curr_from_prev, cv::Size size,
                          cv::Mat* dst) {
  dst->create(size, CV_8UC1);
  const PerspectiveWarp warp(src, curr_from_prev, size);
  for (int y = 0; y < size.height; ++y) warp.Row(y, 0, size.width, dst->ptr<uchar>(y));
}

}  // namespace aw
