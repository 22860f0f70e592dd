// §III.A, eq. 9, the AVX-512 kernel. Layout [column][disparity]: lane k of a pixel's vectors holds
// disparity d = d_top - k (d_top: the range rounded up to whole vectors, extra lanes never win), so
// that the right-image pixels u - d of all lanes are contiguous and one unaligned load feeds 32 of them.
//   column sums C_u   vertical window sums for every lane, updated row to row (entering - leaving row);
//   window sum  S_u = S_(u-1) + C_(u+r) - C_(u-r-1): O(1) per pixel whatever the block size;
//   winners     the horizontal minimum of S_u (ties to the smaller disparity), the runner-up outside
//               the winner's neighbours (uniqueness), and the right view's winners from the same sums.
// Results equal SadMatcher's portable kernel and the plain-loop reference (tests/stereo).
#include "sad_detail.hpp"

#if defined(__AVX512BW__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <cstdlib>
#include <limits>

namespace stereonav::stereo::detail {

#if defined(__AVX512BW__)

namespace {

constexpr std::uint16_t kMax = std::numeric_limits<std::uint16_t>::max();

inline std::uint16_t horizontalMin(__m512i v) {
  const __m256i a = _mm256_min_epu16(_mm512_castsi512_si256(v), _mm512_extracti64x4_epi64(v, 1));
  const __m128i b = _mm_min_epu16(_mm256_castsi256_si128(a), _mm256_extracti128_si256(a, 1));
  return static_cast<std::uint16_t>(_mm_extract_epi16(_mm_minpos_epu16(b), 0));
}

/// Lanes of vector t that are neighbours (|k - k_best| <= 1) of lane k_best.
inline __mmask32 neighbourLanes(int k_best, int t) {
  const int s = k_best - 1 - t * kAvx512Lanes;
  if (s >= kAvx512Lanes || s < -2) return 0;
  const std::uint64_t three = 7;
  return static_cast<__mmask32>((s >= 0 ? three << s : three >> -s) & 0xFFFFFFFFull);
}

template <int kVectors>
void matchBandT(const PaddedImage& left, const PaddedImage& right, const PaddedImage* texture, const BandParams& p,
                int v_begin, int v_end, Avx512Buffers& buf, std::int16_t* disp_int, float* disp_sub) {
  constexpr int L = kAvx512Lanes, Dp = kVectors * L;
  const int w = p.width, r = p.radius, m = p.block;
  const int d_top = topLaneDisparity(p);
  const int d_max = p.min_disp + p.num_disp - 1;
  const int pad_lanes = d_top - d_max;  // lanes k < pad_lanes are beyond the range
  const int wc = w + 2 * r;
  const auto W = static_cast<std::size_t>(w), WC = static_cast<std::size_t>(wc);
  buf.colsum.assign(WC * Dp, 0);
  buf.right_disp.resize(W + Dp);
  for (auto* v : {&buf.best_cost, &buf.second_cost, &buf.cost_minus, &buf.cost_plus}) v->resize(W);
  buf.best_disp.resize(W);
  buf.tex_colsum.assign(WC, 0);
  buf.tex_sum.resize(W);
  buf.tex_levels.resize(8);
  for (auto& l : buf.tex_levels) l.resize(WC);

  alignas(64) std::uint16_t lane_disp[Dp];
  for (int k = 0; k < Dp; ++k) lane_disp[k] = static_cast<std::uint16_t>(std::max(d_top - k, 0));
  __m512i disp_vec[kVectors];
  for (int t = 0; t < kVectors; ++t) disp_vec[t] = _mm512_load_si512(lane_disp + t * L);
  const __m512i max_vec = _mm512_set1_epi16(static_cast<short>(kMax));
  alignas(64) std::uint16_t shift_lanes[L];  // out[j] = a[j + 1], out[31] = b[0]
  for (int j = 0; j < L; ++j) shift_lanes[j] = static_cast<std::uint16_t>(j + 1);
  const __m512i shift_one = _mm512_load_si512(shift_lanes);

  // Slides the window down: row v_in enters, row v_out leaves (v_out < v_begin - r: nothing leaves).
  const auto slide = [&](int v_in, int v_out) {
    const bool leaving = v_out >= v_begin - r;
    const std::uint8_t* l_in = left.row(v_in) - r;
    const std::uint8_t* r_in = right.row(v_in) - r - d_top;  // lane k of column i: right column i - r - d_top + k
    const std::uint8_t* l_out = leaving ? left.row(v_out) - r : nullptr;
    const std::uint8_t* r_out = leaving ? right.row(v_out) - r - d_top : nullptr;
    for (int i = 0; i < wc; ++i) {
      std::uint16_t* cs = buf.colsum.data() + static_cast<std::size_t>(i) * Dp;
      const __m512i li = _mm512_set1_epi16(l_in[i]);
      const __m512i lo = leaving ? _mm512_set1_epi16(l_out[i]) : _mm512_setzero_si512();
      for (int t = 0; t < kVectors; ++t) {
        const __m512i ri = _mm512_cvtepu8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(r_in + i + t * L)));
        __m512i c = _mm512_add_epi16(_mm512_loadu_si512(cs + t * L), _mm512_abs_epi16(_mm512_sub_epi16(ri, li)));
        if (leaving) {
          const __m512i ro =
              _mm512_cvtepu8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(r_out + i + t * L)));
          c = _mm512_sub_epi16(c, _mm512_abs_epi16(_mm512_sub_epi16(ro, lo)));
        }
        _mm512_storeu_si512(cs + t * L, c);
      }
    }
    if (texture) {
      const std::uint8_t* t_in = texture->row(v_in) - r;
      const std::uint8_t* t_out = leaving ? texture->row(v_out) - r : nullptr;
      for (int i = 0; i < wc; ++i) buf.tex_colsum[static_cast<std::size_t>(i)] += t_in[i] - (t_out ? t_out[i] : 0);
    }
  };
  for (int v = v_begin - r; v <= v_begin + r; ++v) slide(v, v_begin - 2 * r - 2);

  alignas(64) std::uint16_t lanes[Dp];
  for (int v = v_begin; v < v_end; ++v) {
    if (v > v_begin) slide(v + r, v - r - 1);
    __m512i right_cost[kVectors], right_disp[kVectors];
    for (int t = 0; t < kVectors; ++t) {
      right_cost[t] = max_vec;
      right_disp[t] = _mm512_setzero_si512();
    }

    __m512i S[kVectors];
    for (int t = 0; t < kVectors; ++t) {
      S[t] = _mm512_setzero_si512();
      for (int i = 0; i < m; ++i)
        S[t] = _mm512_add_epi16(S[t], _mm512_loadu_si512(buf.colsum.data() + static_cast<std::size_t>(i) * Dp + t * L));
    }
    for (int u = 0; u < w; ++u) {
      if (u > 0) {
        const std::uint16_t* in = buf.colsum.data() + static_cast<std::size_t>(u + 2 * r) * Dp;
        const std::uint16_t* out = buf.colsum.data() + static_cast<std::size_t>(u - 1) * Dp;
        for (int t = 0; t < kVectors; ++t)
          S[t] = _mm512_sub_epi16(_mm512_add_epi16(S[t], _mm512_loadu_si512(in + t * L)), _mm512_loadu_si512(out + t * L));
      }
      // Lanes that are no candidate: beyond the range, or matches that would leave the right image (d > u).
      const int invalid_below = std::max(pad_lanes, d_top - u);
      __m512i Sm[kVectors];
      __m512i low = max_vec;
      for (int t = 0; t < kVectors; ++t) {
        const int n = std::clamp(invalid_below - t * L, 0, L);
        const __mmask32 bad = n >= L ? ~__mmask32{0} : static_cast<__mmask32>((1u << n) - 1u);
        Sm[t] = _mm512_mask_mov_epi16(S[t], bad, max_vec);
        low = _mm512_min_epu16(low, Sm[t]);
      }
      const std::uint16_t best = horizontalMin(low);
      // The winner's lane: the highest lane holding the minimum (= the smaller disparity on ties).
      int k_best = 0;
      const __m512i best_vec = _mm512_set1_epi16(static_cast<short>(best));
      for (int t = kVectors - 1; t >= 0; --t) {
        const __mmask32 eq = _mm512_cmpeq_epu16_mask(Sm[t], best_vec);
        if (eq) {
          k_best = t * L + 31 - __builtin_clz(eq);
          break;
        }
      }
      const auto U = static_cast<std::size_t>(u);
      buf.best_cost[U] = best;
      buf.best_disp[U] = static_cast<std::int16_t>(d_top - k_best);
      if (p.uniqueness_pct > 0) {
        __m512i rest = max_vec;
        for (int t = 0; t < kVectors; ++t)
          rest = _mm512_min_epu16(rest, _mm512_mask_mov_epi16(Sm[t], neighbourLanes(k_best, t), max_vec));
        buf.second_cost[U] = horizontalMin(rest);
      }
      if (p.subpixel) {
        for (int t = 0; t < kVectors; ++t) _mm512_store_si512(lanes + t * L, Sm[t]);
        buf.cost_minus[U] = k_best + 1 < Dp ? lanes[k_best + 1] : kMax;  // disparity d - 1
        buf.cost_plus[U] = k_best - 1 >= 0 ? lanes[k_best - 1] : kMax;   // disparity d + 1
      }
      if (p.lr_max_diff >= 0) {
        // Right-view winners, held in registers: lane k of R* is right column u - d_top + k. Visiting u
        // in increasing order offers each right column its candidates in increasing d, so a strict <
        // keeps the smaller disparity on ties. Column u - d_top gets no candidate after this pixel:
        // it is emitted, and the window of right columns moves on by one lane.
        for (int t = 0; t < kVectors; ++t) {
          const __mmask32 lt = _mm512_cmplt_epu16_mask(Sm[t], right_cost[t]);
          right_cost[t] = _mm512_mask_mov_epi16(right_cost[t], lt, Sm[t]);
          right_disp[t] = _mm512_mask_mov_epi16(right_disp[t], lt, disp_vec[t]);
        }
        buf.right_disp[U] = static_cast<std::uint16_t>(_mm_extract_epi16(_mm512_castsi512_si128(right_disp[0]), 0));
        for (int t = 0; t < kVectors; ++t) {
          const __m512i next_cost = t + 1 < kVectors ? right_cost[t + 1] : max_vec;
          const __m512i next_disp = t + 1 < kVectors ? right_disp[t + 1] : max_vec;
          right_cost[t] = _mm512_permutex2var_epi16(right_cost[t], shift_one, next_cost);
          right_disp[t] = _mm512_permutex2var_epi16(right_disp[t], shift_one, next_disp);
        }
      }
    }
    if (p.lr_max_diff >= 0) {  // the right columns no pixel of this row emitted
      for (int t = 0; t < kVectors; ++t) _mm512_storeu_si512(buf.right_disp.data() + W + t * L, right_disp[t]);
    }
    if (texture) windowSums<std::int32_t>(buf.tex_colsum.data(), w, m, buf.tex_levels, buf.tex_sum.data());

    std::int16_t* out_int = disp_int + static_cast<std::size_t>(v) * W;
    float* out_sub = disp_sub + static_cast<std::size_t>(v) * W;
    for (int u = 0; u < w; ++u) {
      const auto U = static_cast<std::size_t>(u);
      const int d = buf.best_disp[U];
      const int right_disp = p.lr_max_diff >= 0 ? buf.right_disp[static_cast<std::size_t>(u - d + d_top)] : 0;
      const auto around = [&] { return std::pair{buf.cost_minus[U], buf.cost_plus[U]}; };
      finishPixel<std::uint16_t>(p, buf.best_cost[U], d, texture ? buf.tex_sum[U] : 0, buf.second_cost[U],
                                 right_disp, around, out_int[u], out_sub[u]);
    }
  }
}

}  // namespace

bool avx512KernelUsable(const BandParams& p, long long max_cost) {
  return max_cost < std::numeric_limits<std::uint16_t>::max() && p.num_disp <= kAvx512MaxDisparities;
}

void matchBandAvx512(const PaddedImage& left, const PaddedImage& right, const PaddedImage* texture,
                     const BandParams& p, int v_begin, int v_end, Avx512Buffers& buf, std::int16_t* disp_int,
                     float* disp_sub) {
  switch ((p.num_disp + kAvx512Lanes - 1) / kAvx512Lanes) {
    case 1: return matchBandT<1>(left, right, texture, p, v_begin, v_end, buf, disp_int, disp_sub);
    case 2: return matchBandT<2>(left, right, texture, p, v_begin, v_end, buf, disp_int, disp_sub);
    case 3: return matchBandT<3>(left, right, texture, p, v_begin, v_end, buf, disp_int, disp_sub);
    case 4: return matchBandT<4>(left, right, texture, p, v_begin, v_end, buf, disp_int, disp_sub);
    case 5: return matchBandT<5>(left, right, texture, p, v_begin, v_end, buf, disp_int, disp_sub);
    case 6: return matchBandT<6>(left, right, texture, p, v_begin, v_end, buf, disp_int, disp_sub);
    case 7: return matchBandT<7>(left, right, texture, p, v_begin, v_end, buf, disp_int, disp_sub);
    case 8: return matchBandT<8>(left, right, texture, p, v_begin, v_end, buf, disp_int, disp_sub);
    default: std::abort();  // avx512KernelUsable() said no
  }
}

#else  // no AVX-512 in this build: the portable kernel serves every case

bool avx512KernelUsable(const BandParams&, long long) { return false; }
void matchBandAvx512(const PaddedImage&, const PaddedImage&, const PaddedImage*, const BandParams&, int, int,
                     Avx512Buffers&, std::int16_t*, float*) {
  std::abort();
}

#endif

}  // namespace stereonav::stereo::detail
