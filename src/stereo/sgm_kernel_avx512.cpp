// SgmMatcher's AVX-512 kernel: one path's L of one pixel is NV vectors of 32 16-bit lanes held in
// registers; L(k - 1) and L(k + 1) come from in-register lane shifts (vpermt2w) with the guard value
// beyond the range, min_k from a horizontal minimum (vphminposuw). The path along the row never
// leaves the registers; the paths from the previous row read and write one slot per pixel. Lanes
// beyond the range are forced to the guard, so the sums equal the portable kernel's.
#include "sgm_kernel.hpp"

#if defined(__AVX512BW__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <limits>

#include "sgm_detail.hpp"

namespace stereonav::stereo::detail {

#if defined(__AVX512BW__)

namespace {

inline std::uint16_t horizontalMin(__m512i v) {
  const __m256i a = _mm256_min_epu16(_mm512_castsi512_si256(v), _mm512_extracti64x4_epi64(v, 1));
  const __m128i b = _mm_min_epu16(_mm256_castsi256_si128(a), _mm256_extracti128_si256(a, 1));
  return static_cast<std::uint16_t>(_mm_extract_epi16(_mm_minpos_epu16(b), 0));
}

/// The first n lanes of a vector (n may be <= 0 or >= 32).
inline __mmask32 firstLanes(int n) {
  return n >= 32 ? ~__mmask32{0} : n <= 0 ? __mmask32{0} : static_cast<__mmask32>((1u << n) - 1u);
}

struct Constants {
  __m512i guard, below_index, above_index;
  __mmask32 pad;  ///< lanes of the last vector beyond the range
};

Constants makeConstants(int num_disparities, int nv) {
  Constants k;
  k.guard = _mm512_set1_epi16(static_cast<short>(kSgmGuard));
  alignas(64) std::uint16_t below[32], above[32];
  for (int i = 0; i < 32; ++i) below[i] = static_cast<std::uint16_t>(31 + i), above[i] = static_cast<std::uint16_t>(i + 1);
  k.below_index = _mm512_load_si512(below);
  k.above_index = _mm512_load_si512(above);
  k.pad = static_cast<__mmask32>(~firstLanes(num_disparities - 32 * (nv - 1)));
  return k;
}

/// Eq. 13 for one path at one pixel: `prev` the previous pixel's L, `cost` this pixel's costs; L into
/// `out`, added to `acc`. Returns min_k L.
template <int NV>
inline std::uint16_t step(const Constants& k, const __m512i (&prev)[NV], std::uint16_t prev_min, int p1, int p2,
                          const __m512i (&cost)[NV], __m512i (&out)[NV], __m512i (&acc)[NV]) {
  const __m512i jump = _mm512_set1_epi16(static_cast<short>(prev_min + p2));
  const __m512i step1 = _mm512_set1_epi16(static_cast<short>(p1));
  const __m512i base = _mm512_set1_epi16(static_cast<short>(prev_min));
  __m512i lowest = k.guard;
  for (int t = 0; t < NV; ++t) {
    const __m512i below = _mm512_permutex2var_epi16(t > 0 ? prev[t - 1] : k.guard, k.below_index, prev[t]);
    const __m512i above = _mm512_permutex2var_epi16(prev[t], k.above_index, t + 1 < NV ? prev[t + 1] : k.guard);
    const __m512i near = _mm512_add_epi16(_mm512_min_epu16(below, above), step1);
    const __m512i best = _mm512_min_epu16(_mm512_min_epu16(prev[t], jump), near);
    __m512i l = _mm512_sub_epi16(_mm512_add_epi16(cost[t], best), base);
    if (t == NV - 1) l = _mm512_mask_mov_epi16(l, k.pad, k.guard);
    out[t] = l;
    acc[t] = _mm512_add_epi16(acc[t], l);
    lowest = _mm512_min_epu16(lowest, l);
  }
  return horizontalMin(lowest);
}

template <int NV>
void passT(const PassInput& in, bool forward, PassBuffers& b, const RowSink& sink) {
  const SgmMatcherOptions& o = *in.options;
  const int w = in.left->width(), h = in.left->height(), lanes = in.lanes, d_min = o.min_disparity_px;
  const int vertical_paths = o.paths == 8 ? 3 : 1;
  b.resize(w, lanes, vertical_paths, 0);
  const Constants k = makeConstants(o.num_disparities, NV);
  const __m512i zero = _mm512_setzero_si512();
  const __m512i cmax = _mm512_set1_epi16(static_cast<short>(o.maxCost()));
#if defined(__AVX512VPOPCNTDQ__)
  // Census words of up to 32 bits: the costs of 16 lanes from one xor and one popcount.
  const bool census32 = o.cost == MatchingCost::kCensus && o.block_size <= 5;
#else
  const bool census32 = false;
#endif

  const int s = forward ? 1 : -1;
  const auto slot = [&](int path, int parity, int u) {
    return b.rows.data() + ((static_cast<std::size_t>(path) * 2 + parity) * w + u) * static_cast<std::size_t>(lanes);
  };
  const auto slot_min = [&](int path, int parity, int u) -> std::uint16_t& {
    return b.row_min[(static_cast<std::size_t>(path) * 2 + parity) * w + u];
  };
  // Rows go in pairs: first the two rows' paths along the row, interleaved, so that the two serial
  // chains (each pixel waits for its neighbour's minimum) overlap; then each row's paths from the
  // previous row, which have no chain within the row. Costs and sums wait in row buffers between.
  const std::size_t row_len = static_cast<std::size_t>(w) * static_cast<std::size_t>(lanes);
  const std::size_t rev_len = static_cast<std::size_t>(w + d_min + lanes + 32);
  if (census32) b.reversed32.resize(2 * rev_len, 0);
  for (int i = 0; i < h; i += 2) {
    const int rows = std::min(2, h - i);
    int v[2];
    std::uint16_t* sums[2];
    const std::uint16_t* initial[2];
    const std::uint64_t* census_left[2];
    const std::uint8_t* img[2];
    for (int r = 0; r < rows; ++r) {
      v[r] = forward ? i + r : h - 1 - i - r;
      std::uint16_t* cost_row = b.cost.data() + static_cast<std::size_t>(r) * row_len;
      if (census32) {
        const std::uint64_t* right_row = in.census_right->row(v[r]);
        std::uint32_t* rev = b.reversed32.data() + static_cast<std::size_t>(r) * rev_len;
        for (int x = 0; x < w; ++x) rev[x] = static_cast<std::uint32_t>(right_row[w - 1 - x]);
      } else {
        costRow(o, *in.left, *in.right, *in.census_left, *in.census_right, v[r], lanes, b, cost_row);
      }
      sums[r] = sink.target(v[r], b);
      initial[r] = sink.initial ? sink.initial(v[r]) : nullptr;
      census_left[r] = in.census_left->row(v[r]);
      img[r] = in.left->row(v[r]);
    }
    // The paths along the rows.
    __m512i h_l[2][NV];
    std::uint16_t h_min[2] = {0, 0};
    for (auto& row : h_l)
      for (auto& x : row) x = zero;
    for (int j = 0, u = forward ? 0 : w - 1; j < w; ++j, u += s) {
      const std::size_t at = static_cast<std::size_t>(u) * lanes;
      for (int r = 0; r < rows; ++r) {
        std::uint16_t* cost_row = b.cost.data() + static_cast<std::size_t>(r) * row_len;
        __m512i cost[NV], acc[NV];
        if (census32) {
#if defined(__AVX512VPOPCNTDQ__)
          const __m512i code = _mm512_set1_epi32(static_cast<int>(census_left[r][u]));
          const std::uint32_t* rev = b.reversed32.data() + static_cast<std::size_t>(r) * rev_len + (w - 1 - u + d_min);
          const int valid = std::clamp(u - d_min + 1, 0, o.num_disparities);
          for (int t = 0; t < NV; ++t) {
            const __m512i lo = _mm512_popcnt_epi32(_mm512_xor_si512(_mm512_loadu_si512(rev + 32 * t), code));
            const __m512i hi = _mm512_popcnt_epi32(_mm512_xor_si512(_mm512_loadu_si512(rev + 32 * t + 16), code));
            const __m512i c =
                _mm512_inserti64x4(_mm512_castsi256_si512(_mm512_cvtepi32_epi16(lo)), _mm512_cvtepi32_epi16(hi), 1);
            cost[t] = _mm512_mask_mov_epi16(cmax, firstLanes(valid - 32 * t), c);
            _mm512_storeu_si512(cost_row + at + 32 * t, cost[t]);
          }
#endif
        } else {
          for (int t = 0; t < NV; ++t) cost[t] = _mm512_loadu_si512(cost_row + at + 32 * t);
        }
        for (int t = 0; t < NV; ++t) acc[t] = initial[r] ? _mm512_loadu_si512(initial[r] + at + 32 * t) : zero;
        const int h_p2 = j > 0 ? adaptedP2(o, std::abs(img[r][u] - img[r][u - s])) : o.p2;
        __m512i h_next[NV];
        h_min[r] = step<NV>(k, h_l[r], h_min[r], o.p1, h_p2, cost, h_next, acc);
        for (int t = 0; t < NV; ++t) {
          h_l[r][t] = h_next[t];
          _mm512_storeu_si512(sums[r] + at + 32 * t, acc[t]);
        }
      }
    }
    // The paths from the previous row: straight (column u) and the diagonals (u - 1, u + 1).
    for (int r = 0; r < rows; ++r) {
      const int row_index = i + r;
      const std::uint8_t* img_prev = row_index > 0 ? in.left->row(v[r] - s) : nullptr;
      const int cur = row_index & 1, prev = cur ^ 1;
      const std::uint16_t* cost_row = b.cost.data() + static_cast<std::size_t>(r) * row_len;
      for (int u = 0; u < w; ++u) {
        const std::size_t at = static_cast<std::size_t>(u) * lanes;
        __m512i cost[NV], acc[NV];
        for (int t = 0; t < NV; ++t) {
          cost[t] = _mm512_loadu_si512(cost_row + at + 32 * t);
          acc[t] = _mm512_loadu_si512(sums[r] + at + 32 * t);
        }
        for (int path = 0; path < vertical_paths; ++path) {
          const int pu = path == 0 ? u : path == 1 ? u - 1 : u + 1;
          const bool inside = img_prev != nullptr && pu >= 0 && pu < w;
          __m512i p[NV], out[NV];
          if (inside) {
            const std::uint16_t* src = slot(path, prev, pu);
            for (int t = 0; t < NV; ++t) p[t] = _mm512_loadu_si512(src + 32 * t);
          } else {
            for (int t = 0; t < NV; ++t) p[t] = zero;
          }
          const std::uint16_t p_min = inside ? slot_min(path, prev, pu) : 0;
          const int p2 = inside ? adaptedP2(o, std::abs(img[r][u] - img_prev[pu])) : o.p2;
          slot_min(path, cur, u) = step<NV>(k, p, p_min, o.p1, p2, cost, out, acc);
          std::uint16_t* dst = slot(path, cur, u);
          for (int t = 0; t < NV; ++t) _mm512_storeu_si512(dst + 32 * t, out[t]);
        }
        for (int t = 0; t < NV; ++t) _mm512_storeu_si512(sums[r] + at + 32 * t, acc[t]);
      }
      sink.done(v[r], sums[r]);
    }
  }
}

/// A row's sums S[u][lane] in 16 bits.
struct Sums16 {
  const std::uint16_t* s;
  int lanes;
  template <int NV>
  void load(int u, __m512i (&x)[NV]) const {
    for (int t = 0; t < NV; ++t) x[t] = _mm512_loadu_si512(s + static_cast<std::size_t>(u) * lanes + 32 * t);
  }
  long at(int u, int k) const { return s[static_cast<std::size_t>(u) * lanes + k]; }
};

/// A row's sums as the 8-bit kernel's two passes left them: S = forward + backward, widened here.
struct SumsU8 {
  const std::uint8_t *forward, *backward;
  int lanes;
  template <int NV>
  void load(int u, __m512i (&x)[NV]) const {
    const std::uint8_t* f = forward + static_cast<std::size_t>(u) * lanes;
    const std::uint8_t* g = backward + static_cast<std::size_t>(u) * lanes;
    for (int t = 0; t < NV; ++t) {
      const __m256i a = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(f + 32 * t));
      const __m256i c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(g + 32 * t));
      x[t] = _mm512_add_epi16(_mm512_cvtepu8_epi16(a), _mm512_cvtepu8_epi16(c));
    }
  }
  long at(int u, int k) const {
    const std::size_t i = static_cast<std::size_t>(u) * lanes + k;
    return forward[i] + backward[i];
  }
};

/// finishSgmPixel's rules (and storeSgmPixel's integer winner) in vectors of 16 columns: the same
/// operations in the same order, so the same results.
void finishRow(const SgmMatcherOptions& o, int w, const RowWinners& r, std::int16_t* out_int, float* out) {
  const int nd = o.num_disparities, d_min = o.min_disparity_px;
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512i zero = _mm512_setzero_si512(), one = _mm512_set1_epi32(1), minus_one = _mm512_set1_epi32(-1);
  const __m512i last = _mm512_set1_epi32(nd - 1), hundred = _mm512_set1_epi32(100);
  const __m512i ratio = _mm512_set1_epi32(100 + o.uniqueness_ratio_pct), d_min_v = _mm512_set1_epi32(d_min);
  const __m512i lr_max = _mm512_set1_epi32(o.lr_max_diff_px);
  const __m512 nan = _mm512_set1_ps(std::numeric_limits<float>::quiet_NaN());
  for (int u0 = 0; u0 < w; u0 += 16) {
    const __mmask16 in = static_cast<__mmask16>(w - u0 >= 16 ? 0xFFFF : (1u << (w - u0)) - 1u);
    const auto load = [&](const std::vector<std::int32_t>& v) { return _mm512_maskz_loadu_epi32(in, v.data() + u0); };
    const __m512i k = load(r.k), best = load(r.best), minus = load(r.minus), plus = load(r.plus);
    const __m512i u = _mm512_add_epi32(_mm512_set1_epi32(u0), lane);
    const __m512i k_max = _mm512_min_epi32(last, _mm512_sub_epi32(u, d_min_v));
    __mmask16 ok = _mm512_cmpge_epi32_mask(k_max, zero);
    if (o.uniqueness_ratio_pct > 0) {
      const __m512i second = load(r.second);
      const __mmask16 has = _mm512_cmpge_epi32_mask(second, zero);
      const __mmask16 beats = _mm512_cmpgt_epi32_mask(_mm512_mullo_epi32(hundred, second), _mm512_mullo_epi32(best, ratio));
      ok &= static_cast<__mmask16>(~(has & ~beats));
    }
    if (o.lr_max_diff_px >= 0) {
      const __m512i diff = _mm512_abs_epi32(_mm512_sub_epi32(load(r.right_k), k));
      ok &= _mm512_cmple_epi32_mask(diff, lr_max);
    }
    const __m512i denom = _mm512_sub_epi32(_mm512_add_epi32(minus, plus), _mm512_add_epi32(best, best));
    __mmask16 fit = o.subpixel ? _mm512_cmpgt_epi32_mask(k, zero) & _mm512_cmplt_epi32_mask(k, k_max) &
                                     _mm512_cmpgt_epi32_mask(denom, zero)
                               : __mmask16{0};
    const __m512 d = _mm512_cvtepi32_ps(_mm512_add_epi32(d_min_v, k));
    const __m512 fraction = _mm512_div_ps(_mm512_cvtepi32_ps(_mm512_sub_epi32(minus, plus)),
                                          _mm512_cvtepi32_ps(_mm512_mask_mov_epi32(one, fit, _mm512_add_epi32(denom, denom))));
    const __m512 value = _mm512_mask_add_ps(d, fit, d, fraction);
    _mm512_mask_storeu_ps(out + u0, in, _mm512_mask_mov_ps(nan, ok, value));
    const __m512i integer = _mm512_mask_mov_epi32(minus_one, ok, _mm512_add_epi32(d_min_v, k));
    _mm256_mask_storeu_epi16(out_int + u0, in, _mm512_cvtepi32_epi16(integer));
  }
}

template <int NV, typename Sums>
void winnersT(const SgmMatcherOptions& o, int w, const Sums& sums, WinnerBuffers& b, std::int16_t* out_int,
              float* out) {
  const int nd = o.num_disparities, d_min = o.min_disparity_px;
  const __m512i none = _mm512_set1_epi16(-1);
  __m512i index[NV];
  for (int t = 0; t < NV; ++t) {
    alignas(64) std::uint16_t lane[32];
    for (int i = 0; i < 32; ++i) lane[i] = static_cast<std::uint16_t>(32 * t + i);
    index[t] = _mm512_load_si512(lane);
  }
  const bool lr = o.lr_max_diff_px >= 0;
  if (lr) {
    // The right view's winners, indexed by w - 1 - j (see winnersRowPortable).
    b.right_cost.assign(static_cast<std::size_t>(w + 32 * NV + 32), std::numeric_limits<std::uint16_t>::max());
    b.right_k.assign(static_cast<std::size_t>(w + 32 * NV + 32), 0);
    for (int u = d_min; u < w; ++u) {
      __m512i s[NV];
      sums.load(u, s);
      std::uint16_t* rc = b.right_cost.data() + (w - 1 - u + d_min);
      std::int16_t* rk = b.right_k.data() + (w - 1 - u + d_min);
      const int valid = std::min(u - d_min + 1, nd);
      for (int t = 0; t < NV && valid - 32 * t > 0; ++t) {
        const __m512i x = s[t], c = _mm512_loadu_si512(rc + 32 * t);
        const __mmask32 better = _mm512_mask_cmplt_epu16_mask(firstLanes(valid - 32 * t), x, c);
        _mm512_storeu_si512(rc + 32 * t, _mm512_mask_mov_epi16(c, better, x));
        _mm512_storeu_si512(rk + 32 * t, _mm512_mask_mov_epi16(_mm512_loadu_si512(rk + 32 * t), better, index[t]));
      }
    }
  }
  RowWinners& row = b.row;
  row.resize(w);
  for (int u = 0; u < w; ++u) {
    const int k_max = std::min(nd - 1, u - d_min);
    if (k_max < 0) {
      row.k[u] = row.best[u] = row.minus[u] = row.plus[u] = 0;
      row.second[u] = row.right_k[u] = -1;
      continue;
    }
    __m512i x[NV];
    sums.load(u, x);
    __m512i lowest = none;
    for (int t = 0; t < NV; ++t) {
      x[t] = _mm512_mask_mov_epi16(none, firstLanes(k_max + 1 - 32 * t), x[t]);
      lowest = _mm512_min_epu16(lowest, x[t]);
    }
    const int best = horizontalMin(lowest);
    const __m512i best_v = _mm512_set1_epi16(static_cast<short>(best));
    int k_best = 0;
    for (int t = 0; t < NV; ++t) {
      const __mmask32 eq = _mm512_cmpeq_epi16_mask(x[t], best_v);
      if (eq) {
        k_best = 32 * t + std::countr_zero(static_cast<std::uint32_t>(eq));
        break;
      }
    }
    int second = -1;
    if (o.uniqueness_ratio_pct > 0) {
      __m512i rest = none;
      for (int t = 0; t < NV; ++t) {
        const int first = k_best - 1 - 32 * t;  // the winner's neighbourhood [first, first + 3) in vector t
        const __mmask32 around = firstLanes(first + 3) & ~firstLanes(first);
        rest = _mm512_min_epu16(rest, _mm512_mask_mov_epi16(x[t], around, none));
      }
      const int m = horizontalMin(rest);
      second = m == 0xFFFF ? -1 : m;
    }
    row.k[u] = k_best;
    row.best[u] = best;
    row.minus[u] = static_cast<std::int32_t>(sums.at(u, std::max(k_best - 1, 0)));
    row.plus[u] = static_cast<std::int32_t>(sums.at(u, std::min(k_best + 1, k_max)));
    row.second[u] = second;
    row.right_k[u] = lr ? b.right_k[static_cast<std::size_t>(w - 1 - (u - d_min - k_best))] : -1;
  }
  finishRow(o, w, row, out_int, out);
}

}  // namespace

bool sgmAvx512Usable(const SgmMatcherOptions& o) { return o.num_disparities <= 8 * kSgmAvx512Lanes; }

#define STEREONAV_SGM_DISPATCH(fn, ...)          \
  switch (lanes / kSgmAvx512Lanes) {             \
    case 1: return fn<1>(__VA_ARGS__);           \
    case 2: return fn<2>(__VA_ARGS__);           \
    case 3: return fn<3>(__VA_ARGS__);           \
    case 4: return fn<4>(__VA_ARGS__);           \
    case 5: return fn<5>(__VA_ARGS__);           \
    case 6: return fn<6>(__VA_ARGS__);           \
    case 7: return fn<7>(__VA_ARGS__);           \
    case 8: return fn<8>(__VA_ARGS__);           \
    default: std::abort(); /* sgmAvx512Usable() said no */ \
  }

void aggregatePassAvx512(const PassInput& in, bool forward, PassBuffers& b, const RowSink& sink) {
  const int lanes = in.lanes;
  STEREONAV_SGM_DISPATCH(passT, in, forward, b, sink)
}

void winnersRowAvx512(const SgmMatcherOptions& o, int w, int lanes, const std::uint16_t* sums, WinnerBuffers& b,
                      std::int16_t* out_int, float* out) {
  const Sums16 s{sums, lanes};
  STEREONAV_SGM_DISPATCH(winnersT, o, w, s, b, out_int, out)
}

void winnersRowAvx512U8(const SgmMatcherOptions& o, int w, int lanes, const std::uint8_t* forward,
                        const std::uint8_t* backward, WinnerBuffers& b, std::int16_t* out_int, float* out) {
  const SumsU8 s{forward, backward, lanes};
  STEREONAV_SGM_DISPATCH(winnersT, o, w, s, b, out_int, out)
}

#else  // no AVX-512 in this build: the portable kernel serves every case

bool sgmAvx512Usable(const SgmMatcherOptions&) { return false; }
void aggregatePassAvx512(const PassInput&, bool, PassBuffers&, const RowSink&) { std::abort(); }
void winnersRowAvx512(const SgmMatcherOptions&, int, int, const std::uint16_t*, WinnerBuffers&, std::int16_t*, float*) {
  std::abort();
}
void winnersRowAvx512U8(const SgmMatcherOptions&, int, int, const std::uint8_t*, const std::uint8_t*, WinnerBuffers&,
                        std::int16_t*, float*) {
  std::abort();
}

#endif

}  // namespace stereonav::stereo::detail
