#pragma once
// Private to the stereo module: SgmMatcher's aggregation kernels and what they share.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "stereonav/core/image.hpp"
#include "sgm_detail.hpp"
#include "stereonav/stereo/sgm_matcher.hpp"

namespace stereonav::stereo::detail {

/// Bound on one path's L (the largest cost + P2): eight paths' sums stay inside 16 bits.
constexpr int kSgmMaxPathCost = 8000;
/// The value of lanes outside the range: never the minimum, and + P1 still inside 16 bits.
constexpr std::uint16_t kSgmGuard = 0x7FFF;
/// Lanes of the AVX-512 kernel's vectors (16-bit).
constexpr int kSgmAvx512Lanes = 32;

inline int roundUp(int n, int multiple) { return (n + multiple - 1) / multiple * multiple; }

/// One pass's scratch, kept from call to call. A pixel's L of one path is a slot of guard + lanes +
/// guard values (the guards hold kSgmGuard, read as the neighbours of the first and last disparity).
struct PassBuffers {
  std::size_t slot_lanes = 0, guard_lanes = 0;
  std::vector<std::uint16_t> cost;            ///< two rows' costs [row][u][lane]
  std::vector<std::uint64_t> reversed;        ///< the right census row, reversed
  std::vector<std::uint32_t> reversed32;      ///< the same in 32 bits (AVX-512 kernel, windows up to 5x5), padded
  std::vector<BtInterval> left_intervals, right_intervals;  ///< Birchfield-Tomasi's, of the row
  std::vector<std::uint16_t> sums;            ///< two rows' sums (second pass), [v & 1][u][lane]
  std::vector<std::uint16_t> rows;            ///< [path][parity][u] slots of the paths from the previous row
  std::vector<std::uint16_t> row_min;         ///< [path][parity][u]: min_k of those slots
  std::vector<std::uint16_t> horizontal;      ///< two slots: the path along the row
  std::vector<std::uint16_t> start;           ///< a slot of zeros: the previous L of a path's first pixel
  void resize(int w, int lanes, int vertical_paths, int guard);
  std::size_t bytes() const {
    return (cost.capacity() + sums.capacity() + rows.capacity() + row_min.capacity() + horizontal.capacity() +
            start.capacity()) * 2 + reversed.capacity() * 8 + reversed32.capacity() * 4 +
           (left_intervals.capacity() + right_intervals.capacity()) * sizeof(BtInterval);
  }
};

/// One row's winners before the rules: per column the winner k, its sum, the sums at k - 1 and k + 1
/// (any value where those are not candidates), the runner-up outside k - 1..k + 1 (-1: none) and
/// the right view's winner at u - d (-1 when the check is off); finishSgmPixel's rules finish them (16
/// columns a vector).
struct RowWinners {
  std::vector<std::int32_t> k, best, minus, plus, second, right_k;
  void resize(int w) {
    for (auto* v : {&k, &best, &minus, &plus, &second, &right_k}) v->resize(static_cast<std::size_t>(w));
  }
  std::size_t bytes() const { return 6 * k.capacity() * sizeof(std::int32_t); }
};

/// Scratch of the winners of one row.
struct WinnerBuffers {
  std::vector<std::uint16_t> right_cost;
  std::vector<std::int16_t> right_k;
  RowWinners row;  ///< the AVX-512 kernels' winners before the rules
};

struct PassInput {
  const SgmMatcherOptions* options;
  const ImageU8 *left, *right;
  const Image<std::uint64_t> *census_left, *census_right;
  int lanes;  ///< per pixel: the range, rounded up to the kernel's vector
};

/// Where a pass puts each row's sums (target), what they start from (initial: another pass's sums of
/// the row, or null for zeros), and what follows once the row is complete (done).
struct RowSink {
  std::function<std::uint16_t*(int v, PassBuffers&)> target;
  std::function<const std::uint16_t*(int v)> initial;
  std::function<void(int v, const std::uint16_t* sums)> done;
};

/// The matching costs of row v into `cost` ([u][lane], Cmax where u - d < 0, 0 beyond the range).
void costRow(const SgmMatcherOptions& o, const ImageU8& left, const ImageU8& right, const Image<std::uint64_t>& cl,
             const Image<std::uint64_t>& cr, int v, int lanes, PassBuffers& b, std::uint16_t* cost);

/// One pass (forward: top-down and left to right, with the paths from the left and above; backward:
/// the mirror), every row's sums of its paths into sink.target(v). Both kernels give identical sums.
void aggregatePassPortable(const PassInput& in, bool forward, PassBuffers& b, const RowSink& sink);
void aggregatePassAvx512(const PassInput& in, bool forward, PassBuffers& b, const RowSink& sink);
/// The winners of one row from its sums S[u][lane] (both passes added), by the rules of
/// finishSgmPixel; out_int gets the integer winner (-1 = invalid) for the speckle filter.
void winnersRowPortable(const SgmMatcherOptions& o, int w, int lanes, const std::uint16_t* sums, WinnerBuffers& b,
                        std::int16_t* out_int, float* out);
void winnersRowAvx512(const SgmMatcherOptions& o, int w, int lanes, const std::uint16_t* sums, WinnerBuffers& b,
                      std::int16_t* out_int, float* out);
/// True when this build has the AVX-512 kernel.
bool sgmAvx512Usable(const SgmMatcherOptions& o);

/// Lanes of the 8-bit AVX-512 kernel's vectors.
constexpr int kSgmU8Lanes = 64;
/// Rows the 8-bit kernel has in flight: their paths along the row run interleaved.
constexpr int kSgmU8Rows = 4;

/// The census words of an image as bytes: plane p of row v holds 8 of each pixel's m^2 - 1 bits (the
/// window's pixels in the 8-bit kernel's own order, which left and right share; the Hamming distance
/// does not depend on it). Mirrored: column x holds the image's column w - 1 - x. Rows padded by pad_px.
struct CensusPlanes {
  int planes = 0;
  std::size_t stride = 0;
  std::vector<std::uint8_t> data;
  std::vector<std::uint8_t> padded;  ///< censusPlanesU8's scratch: the image's rows, borders replicated
  const std::uint8_t* row(int v, int p) const {
    return data.data() + (static_cast<std::size_t>(v) * planes + p) * stride;
  }
};
void censusPlanesU8(const ImageU8& image, int block_size, bool mirrored, int pad_px, CensusPlanes& out);

struct PassInputU8 {
  const SgmMatcherOptions* options;
  const ImageU8* left;
  const CensusPlanes *left_planes, *right_planes;  ///< right: mirrored, padded by d_min + lanes
  int lanes;  ///< per pixel: the range, rounded up to kSgmU8Lanes
};

/// The 8-bit kernel's scratch of one pass, kept from call to call.
struct PassBuffersU8 {
  std::vector<std::uint8_t> cost;          ///< kSgmU8Rows rows' costs [row][u][lane]
  std::vector<std::uint8_t> vertical;      ///< [parity][u][lane]: L of the path from the previous row
  std::vector<std::uint8_t> vertical_min;  ///< [parity][u]: its min_k
  std::size_t bytes() const;
};

/// Where the 8-bit pass puts each row's sum of its two paths (target: valid until done(v) returns,
/// kSgmU8Rows rows in flight at once), and what follows once the row is complete (done; may be empty).
struct RowSinkU8 {
  std::function<std::uint8_t*(int v)> target;
  std::function<void(int v, const std::uint8_t* sums)> done;
};

/// True when the 8-bit kernel serves these options in this build (AVX-512 BW, VBMI and BITALG): census
/// cost, 4 paths, and Cmax + P2 <= 127, so that every L and a pass's sum of two paths fit in 8 bits.
bool sgmU8Usable(const SgmMatcherOptions& o);
/// One pass with 8-bit path costs (in.lanes: the range rounded up to kSgmU8Lanes); the same sums as
/// the other kernels, a pass's two paths summed in 8 bits.
void aggregatePassAvx512U8(const PassInputU8& in, bool forward, PassBuffersU8& b, const RowSinkU8& sink);
/// winnersRowAvx512 on the sums forward + backward of the 8-bit kernel's two passes (lanes: its own).
void winnersRowAvx512U8(const SgmMatcherOptions& o, int w, int lanes, const std::uint8_t* forward,
                        const std::uint8_t* backward, WinnerBuffers& b, std::int16_t* out_int, float* out);

}  // namespace stereonav::stereo::detail
