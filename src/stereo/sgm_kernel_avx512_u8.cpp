// SgmMatcher's 8-bit AVX-512 kernel: one path's L of one pixel is NV vectors of 64 8-bit lanes, twice
// the disparities per operation of the 16-bit kernel. It is exact where it serves (sgmU8Usable):
// every L is at most Cmax + P2 (eq. 13 adds at most P2 to the cost above the previous minimum) and
// the sum of a pass's two paths at most 2 (Cmax + P2) <= 254. The census costs come from the census
// words' bytes (planes): one xor and one vpopcntb per plane and 64 disparities. L(k - 1) and L(k + 1)
// come from in-register byte shifts (vpermt2b) with the guard value 255 beyond the range. The paths
// along the row are serial chains (each pixel waits for its neighbour's minimum), so four rows' chains
// run interleaved; then each row's path from the previous row, which has no chain within the row.
#include "sgm_kernel.hpp"

#if defined(__AVX512BW__) && defined(__AVX512VBMI__) && defined(__AVX512BITALG__)
#define STEREONAV_SGM_U8 1
#include <immintrin.h>
#endif

#include <algorithm>
#include <array>
#include <cstdlib>

#include "sgm_detail.hpp"

namespace stereonav::stereo::detail {

bool sgmU8Usable(const SgmMatcherOptions& o) {
#if defined(STEREONAV_SGM_U8)
  return o.cost == MatchingCost::kCensus && o.paths == 4 && o.maxCost() + o.p2 <= 127 &&
         o.num_disparities <= 4 * kSgmU8Lanes;
#else
  (void)o;
  return false;
#endif
}

std::size_t PassBuffersU8::bytes() const {
  return cost.capacity() + vertical.capacity() + vertical_min.capacity();
}

#if defined(STEREONAV_SGM_U8)

namespace {

constexpr int kRows = kSgmU8Rows;

/// The minima of four vectors' lanes at once: byte 16 i of the result is the minimum of vector i.
inline __m512i horizontalMin4(__m512i a, __m512i b, __m512i c, __m512i d) {
  const __m512i ab = _mm512_min_epu8(_mm512_shuffle_i64x2(a, b, 0x44), _mm512_shuffle_i64x2(a, b, 0xEE));
  const __m512i cd = _mm512_min_epu8(_mm512_shuffle_i64x2(c, d, 0x44), _mm512_shuffle_i64x2(c, d, 0xEE));
  __m512i m = _mm512_min_epu8(_mm512_shuffle_i64x2(ab, cd, 0x88), _mm512_shuffle_i64x2(ab, cd, 0xDD));
  m = _mm512_min_epu8(m, _mm512_bsrli_epi128(m, 8));
  m = _mm512_min_epu8(m, _mm512_bsrli_epi128(m, 4));
  m = _mm512_min_epu8(m, _mm512_bsrli_epi128(m, 2));
  return _mm512_min_epu8(m, _mm512_bsrli_epi128(m, 1));
}

/// The first n lanes of a vector (n may be <= 0 or >= 64).
inline __mmask64 firstLanes(int n) {
  return n >= 64 ? ~__mmask64{0} : n <= 0 ? __mmask64{0} : (std::uint64_t{1} << n) - 1;
}

struct Constants {
  __m512i guard, below_index, above_index, step1;
  __m512i spread[4];  ///< vpermb indices: byte 16 i into every lane
  __m512i gather;     ///< vpermb indices: bytes 0, 16, 32, 48 into lanes 0..3
  __mmask64 pad;      ///< lanes of the last vector beyond the range
};

Constants makeConstants(const SgmMatcherOptions& o, int nv) {
  Constants k;
  k.guard = _mm512_set1_epi8(static_cast<char>(0xFF));
  alignas(64) std::uint8_t below[64], above[64], gather[64] = {};
  for (int i = 0; i < 64; ++i) below[i] = static_cast<std::uint8_t>(63 + i), above[i] = static_cast<std::uint8_t>(i + 1);
  for (int i = 0; i < 4; ++i) gather[i] = static_cast<std::uint8_t>(16 * i);
  k.below_index = _mm512_load_si512(below);
  k.above_index = _mm512_load_si512(above);
  k.gather = _mm512_load_si512(gather);
  for (int i = 0; i < 4; ++i) k.spread[i] = _mm512_set1_epi8(static_cast<char>(16 * i));
  k.step1 = _mm512_set1_epi8(static_cast<char>(o.p1));
  k.pad = ~firstLanes(o.num_disparities - 64 * (nv - 1));
  return k;
}

/// Eq. 13 for one path at one pixel in 8 bits: `prev` the previous pixel's L, `base` its minimum in
/// every lane, `jump` base + P2, `cost` this pixel's costs; L into `out`. Returns the lanes' minima
/// over the vectors (min_k L is their minimum). Saturation at 255 never reaches a minimum (L <= 127).
template <int NV, bool Pad>
inline __m512i step(const Constants& k, const __m512i (&prev)[NV], __m512i base, __m512i jump,
                    const __m512i (&cost)[NV], __m512i (&out)[NV]) {
  __m512i lowest = k.guard;
  for (int t = 0; t < NV; ++t) {
    const __m512i below = _mm512_permutex2var_epi8(t > 0 ? prev[t - 1] : k.guard, k.below_index, prev[t]);
    const __m512i above = _mm512_permutex2var_epi8(prev[t], k.above_index, t + 1 < NV ? prev[t + 1] : k.guard);
    const __m512i near = _mm512_adds_epu8(_mm512_min_epu8(below, above), k.step1);
    const __m512i best = _mm512_min_epu8(_mm512_min_epu8(prev[t], jump), near);
    __m512i l = _mm512_add_epi8(_mm512_sub_epi8(best, base), cost[t]);
    if (Pad && t == NV - 1) l = _mm512_mask_mov_epi8(l, k.pad, k.guard);
    out[t] = l;
    lowest = _mm512_min_epu8(lowest, l);
  }
  return lowest;
}

template <int NV, int Planes, bool Pad>
void passT(const PassInputU8& in, bool forward, PassBuffersU8& b, const RowSinkU8& sink) {
  const SgmMatcherOptions& o = *in.options;
  const int w = in.left->width(), h = in.left->height(), lanes = in.lanes, d_min = o.min_disparity_px;
  const Constants k = makeConstants(o, NV);
  const __m512i zero = _mm512_setzero_si512();
  const __m512i cmax = _mm512_set1_epi8(static_cast<char>(o.maxCost()));
  std::array<std::uint8_t, 256> p2_at;  // P2 at each intensity step
  for (int step = 0; step < 256; ++step) p2_at[static_cast<std::size_t>(step)] = static_cast<std::uint8_t>(adaptedP2(o, step));

  const std::size_t row_len = static_cast<std::size_t>(w) * static_cast<std::size_t>(lanes);
  b.cost.resize(kRows * row_len);
  b.vertical.resize(2 * row_len);
  b.vertical_min.resize(2 * static_cast<std::size_t>(w + 4));
  const int s = forward ? 1 : -1;
  for (int i = 0; i < h; i += kRows) {
    const int rows = std::min(kRows, h - i);
    int v[kRows];
    std::uint8_t* sums[kRows];
    const std::uint8_t* img[kRows];
    for (int r = 0; r < rows; ++r) {
      v[r] = forward ? i + r : h - 1 - i - r;
      sums[r] = sink.target(v[r]);
      img[r] = in.left->row(v[r]);
    }
    // The paths along the rows: L is the first term of the rows' sums. The four rows' chains run
    // interleaved and share one reduction for their minima.
    __m512i h_l[kRows][NV];
    __m512i h_base[kRows];
    for (int r = 0; r < kRows; ++r) {
      for (auto& x : h_l[r]) x = zero;
      h_base[r] = zero;
    }
    for (int j = 0, u = forward ? 0 : w - 1; j < w; ++j, u += s) {
      const std::size_t at = static_cast<std::size_t>(u) * lanes;
      const int valid = std::clamp(u - d_min + 1, 0, o.num_disparities);
      __m512i lowest[kRows] = {k.guard, k.guard, k.guard, k.guard};
#pragma GCC unroll 4
      for (int r = 0; r < kRows; ++r) {
        if (r >= rows) break;
        __m512i cost[NV];
        for (int t = 0; t < NV; ++t) cost[t] = zero;
        // The right pixels u - d_min - k, k = 0, 1, ...: mirrored columns w - 1 - u + d_min + k.
        for (int p = 0; p < Planes; ++p) {
          const __m512i byte = _mm512_set1_epi8(static_cast<char>(in.left_planes->row(v[r], p)[u]));
          const std::uint8_t* plane = in.right_planes->row(v[r], p) + (w - 1 - u + d_min);
          for (int t = 0; t < NV; ++t)
            cost[t] = _mm512_add_epi8(cost[t], _mm512_popcnt_epi8(_mm512_xor_si512(_mm512_loadu_si512(plane + 64 * t), byte)));
        }
        std::uint8_t* cost_row = b.cost.data() + static_cast<std::size_t>(r) * row_len;
        for (int t = 0; t < NV; ++t) {
          cost[t] = _mm512_mask_mov_epi8(cmax, firstLanes(valid - 64 * t), cost[t]);
          _mm512_storeu_si512(cost_row + at + 64 * t, cost[t]);
        }
        const int p2 = j > 0 ? p2_at[static_cast<std::size_t>(std::abs(img[r][u] - img[r][u - s]))] : o.p2;
        const __m512i jump = _mm512_add_epi8(h_base[r], _mm512_set1_epi8(static_cast<char>(p2)));
        __m512i next[NV];
        lowest[r] = step<NV, Pad>(k, h_l[r], h_base[r], jump, cost, next);
        for (int t = 0; t < NV; ++t) {
          h_l[r][t] = next[t];
          _mm512_storeu_si512(sums[r] + at + 64 * t, next[t]);
        }
      }
      const __m512i minima = horizontalMin4(lowest[0], lowest[1], lowest[2], lowest[3]);
      for (int r = 0; r < kRows; ++r) h_base[r] = _mm512_permutexvar_epi8(k.spread[r], minima);
    }
    // The path from the previous row (column u), added to the sums.
    for (int r = 0; r < rows; ++r) {
      const int row_index = i + r;
      const std::uint8_t* img_prev = row_index > 0 ? in.left->row(v[r] - s) : nullptr;
      const int cur = row_index & 1, prev = cur ^ 1;
      const std::uint8_t* cost_row = b.cost.data() + static_cast<std::size_t>(r) * row_len;
      std::uint8_t* slot_cur = b.vertical.data() + static_cast<std::size_t>(cur) * row_len;
      const std::uint8_t* slot_prev = b.vertical.data() + static_cast<std::size_t>(prev) * row_len;
      std::uint8_t* min_cur = b.vertical_min.data() + static_cast<std::size_t>(cur) * (w + 4);
      const std::uint8_t* min_prev = b.vertical_min.data() + static_cast<std::size_t>(prev) * (w + 4);
      // Four columns at a time, which share one reduction for their minima.
      for (int u0 = 0; u0 < w; u0 += 4) {
        __m512i lowest[4] = {k.guard, k.guard, k.guard, k.guard};
#pragma GCC unroll 4
        for (int q = 0; q < 4; ++q) {
          const int u = u0 + q;
          if (u >= w) break;
          const std::size_t at = static_cast<std::size_t>(u) * lanes;
          __m512i cost[NV], p[NV], out[NV];
          for (int t = 0; t < NV; ++t) {
            cost[t] = _mm512_loadu_si512(cost_row + at + 64 * t);
            p[t] = img_prev ? _mm512_loadu_si512(slot_prev + at + 64 * t) : zero;
          }
          const int p_min = img_prev ? min_prev[u] : 0;
          const int p2 = img_prev ? p2_at[static_cast<std::size_t>(std::abs(img[r][u] - img_prev[u]))] : o.p2;
          const __m512i base = _mm512_set1_epi8(static_cast<char>(p_min));
          const __m512i jump = _mm512_set1_epi8(static_cast<char>(p_min + p2));
          lowest[q] = step<NV, Pad>(k, p, base, jump, cost, out);
          for (int t = 0; t < NV; ++t) {
            _mm512_storeu_si512(slot_cur + at + 64 * t, out[t]);
            const __m512i sum = _mm512_add_epi8(_mm512_loadu_si512(sums[r] + at + 64 * t), out[t]);
            _mm512_storeu_si512(sums[r] + at + 64 * t, sum);
          }
        }
        const __m512i minima = horizontalMin4(lowest[0], lowest[1], lowest[2], lowest[3]);
        _mm_storeu_si32(min_cur + u0, _mm512_castsi512_si128(_mm512_permutexvar_epi8(k.gather, minima)));
      }
      if (sink.done) sink.done(v[r], sums[r]);
    }
  }
}

}  // namespace

void censusPlanesU8(const ImageU8& image, int block_size, bool mirrored, int pad_px, CensusPlanes& out) {
  const int w = image.width(), h = image.height(), r = block_size / 2;
  const int planes = (block_size * block_size - 1 + 7) / 8;
  out.planes = planes;
  out.stride = static_cast<std::size_t>(w + std::max(pad_px, 64));
  out.data.resize(static_cast<std::size_t>(h) * planes * out.stride);
  // The image's rows, mirrored if asked, with replicated borders and room for whole vectors.
  const std::size_t padded_len = static_cast<std::size_t>(w + 2 * r + 64);
  std::vector<std::uint8_t>& padded = out.padded;
  padded.resize(static_cast<std::size_t>(h) * padded_len);
  for (int v = 0; v < h; ++v) {
    const std::uint8_t* __restrict src = image.row(v);
    std::uint8_t* __restrict dst = padded.data() + static_cast<std::size_t>(v) * padded_len + r;
    if (mirrored) {
      for (int x = 0; x < w; ++x) dst[x] = src[w - 1 - x];
    } else {
      std::copy_n(src, w, dst);
    }
    std::fill_n(dst - r, r, dst[0]);
    std::fill_n(dst + w, r, dst[w - 1]);
  }
  const __m512i one = _mm512_set1_epi8(1);
  for (int v = 0; v < h; ++v) {
    const std::uint8_t* window[7];  // the window's rows, borders replicated
    for (int dv = -r; dv <= r; ++dv)
      window[dv + r] = padded.data() + static_cast<std::size_t>(std::clamp(v + dv, 0, h - 1)) * padded_len + r;
    for (int x0 = 0; x0 < w; x0 += 64) {
      const __m512i centre = _mm512_loadu_si512(window[r] + x0);
      __m512i bits[6];
      for (auto& b : bits) b = _mm512_setzero_si512();
      int n = 0;
      for (int dv = -r; dv <= r; ++dv) {
        const std::uint8_t* row = window[dv + r] + x0;
        for (int du = -r; du <= r; ++du) {
          if (du == 0 && dv == 0) continue;
          // The window's pixel (du, dv) lies at -du in a mirrored row: the same bit in both images.
          const __mmask64 darker = _mm512_cmplt_epu8_mask(_mm512_loadu_si512(row + (mirrored ? -du : du)), centre);
          __m512i& b = bits[n / 8];
          b = _mm512_add_epi8(b, b);
          b = _mm512_mask_add_epi8(b, darker, b, one);
          ++n;
        }
      }
      for (int p = 0; p < planes; ++p)
        _mm512_storeu_si512(out.data.data() + (static_cast<std::size_t>(v) * planes + p) * out.stride + x0, bits[p]);
    }
  }
}

template <int NV, bool Pad>
void passPlanes(const PassInputU8& in, bool forward, PassBuffersU8& b, const RowSinkU8& sink) {
  switch (in.left_planes->planes) {
    case 1: return passT<NV, 1, Pad>(in, forward, b, sink);  // census 3x3
    case 3: return passT<NV, 3, Pad>(in, forward, b, sink);  // 5x5
    case 6: return passT<NV, 6, Pad>(in, forward, b, sink);  // 7x7
    default: std::abort();  // censusPlanesU8 makes no other
  }
}

/// Lanes beyond the range (Pad) only where the range is not whole vectors.
template <int NV>
void passPad(const PassInputU8& in, bool forward, PassBuffersU8& b, const RowSinkU8& sink) {
  if (in.options->num_disparities % kSgmU8Lanes != 0) return passPlanes<NV, true>(in, forward, b, sink);
  return passPlanes<NV, false>(in, forward, b, sink);
}

void aggregatePassAvx512U8(const PassInputU8& in, bool forward, PassBuffersU8& b, const RowSinkU8& sink) {
  switch (in.lanes / kSgmU8Lanes) {
    case 1: return passPad<1>(in, forward, b, sink);
    case 2: return passPad<2>(in, forward, b, sink);
    case 3: return passPad<3>(in, forward, b, sink);
    case 4: return passPad<4>(in, forward, b, sink);
    default: std::abort();  // sgmU8Usable() said no
  }
}

#else  // no 8-bit kernel in this build

void censusPlanesU8(const ImageU8&, int, bool, int, CensusPlanes&) { std::abort(); }
void aggregatePassAvx512U8(const PassInputU8&, bool, PassBuffersU8&, const RowSinkU8&) { std::abort(); }

#endif

}  // namespace stereonav::stereo::detail
