#pragma once
// Semi-global matching (Hirschmüller, PAMI 2008) beside the SAD block matcher of eq. 9: the same
// interface and output (float disparity of the left image, NaN = invalid, never guessed).
//   cost        census transform of an odd m x m window, Hamming distance (robust to the two cameras'
//               gain difference), or Birchfield-Tomasi's pixel dissimilarity on the intensities;
//   aggregation L_r(p, d) = C(p, d) + min(L_r(p-r, d), L_r(p-r, d±1) + P1, min_i L_r(p-r, i) + P2)
//                           - min_k L_r(p-r, k), summed over 4 or 8 directions r (Hirschmüller's eq. 13);
//               P2 falls with the intensity step between p-r and p (P2 * T / max(T, |dI|)), so that
//               depth may jump at image edges;
//   winners     winner takes all, uniqueness, parabola sub-pixel fit, the right view's winners from the
//               same aggregated volume for the left-right check, then speckle removal.
// Memory: two passes over the image (top-down with the paths from the left and above, bottom-up with
// the others); the first keeps its sums for every pixel (w h D bytes with the defaults, 2 w h D with
// 8 paths, D the range rounded up to the kernel's vector), the second only row buffers (docs/sgm.md
// states the figures).
// Disparities whose match would leave the right image (u - d < 0) are not candidates, as in SadMatcher.
#include <cstddef>
#include <memory>
#include <optional>
#include <string_view>

#include "stereonav/core/image.hpp"
#include "stereonav/stereo/sad_matcher.hpp"

namespace stereonav::stereo {

enum class MatchingCost { kCensus, kBirchfieldTomasi };
std::string_view toString(MatchingCost c);
std::optional<MatchingCost> matchingCostFromString(std::string_view s);

struct SgmMatcherOptions {
  int min_disparity_px = 0;  ///< >= 0
  int num_disparities = 64;  ///< > 0
  MatchingCost cost = MatchingCost::kCensus;
  int block_size = 5;        ///< the census window m (odd, 3..7: m^2 - 1 <= 48 bits); BT is per pixel
  int paths = 4;             ///< 4 (left, right, up, down) or 8 (and the diagonals)
  int p1 = 7;                ///< penalty for a disparity step of 1 px, in cost units
  int p2 = 86;               ///< penalty for larger steps, in cost units, >= p1
  int p2_intensity_step = 8; ///< T: P2 * T / max(T, |dI|) at an intensity step dI; 0 = a constant P2
  int uniqueness_ratio_pct = 0;  ///< the best sum must beat every non-neighbouring disparity by this; 0 = off
  int lr_max_diff_px = -1;       ///< max left-right disagreement; < 0 = off
  bool subpixel = true;          ///< parabola fit through the sums at d - 1, d, d + 1
  int speckle_window_px = 0;     ///< max area of a speckle region to remove; 0 = off
  int speckle_range_px = 2;      ///< max disparity step inside one region
  int threads = 1;               ///< 1 = single-threaded; 0 = all hardware threads; N = N threads
  MatcherKernel kernel = MatcherKernel::kAuto;

  // Defaults: docs/matcher.md says how they were chosen. Dense by default (no uniqueness, no LR check),
  // as cv::StereoSGBM; the robust preset is what a robot runs.
  /// The robust preset, as SadMatcherOptions::makeRobust(): left-right check 1 px, speckles 100 px / 2 px.
  SgmMatcherOptions& makeRobust() {
    lr_max_diff_px = 1;
    speckle_window_px = 100;
    speckle_range_px = 2;
    return *this;
  }
  /// The largest matching cost of one pixel and disparity (census: m^2 - 1 bits; BT: 255).
  int maxCost() const { return cost == MatchingCost::kCensus ? block_size * block_size - 1 : 255; }

  /// Throws Error naming the field, its value and the rule.
  void validate() const;
  /// validate() plus the rules that depend on the image (the range must fit in its width).
  void validateFor(int width_px, int height_px) const;
};

namespace detail {
struct SgmWorkspace;
}

class SgmMatcher {
 public:
  /// Validates the options (throws Error).
  explicit SgmMatcher(SgmMatcherOptions options);
  ~SgmMatcher();
  SgmMatcher(SgmMatcher&&) noexcept;
  SgmMatcher& operator=(SgmMatcher&&) noexcept;
  const SgmMatcherOptions& options() const { return options_; }

  /// Disparity of the left image in pixels, NaN = invalid; both images grey, same size (Error
  /// otherwise). Buffers are kept from call to call: one instance must not be used by two threads at
  /// once; options.threads parallelises inside the call. `timings`: prefilter_ms = census,
  /// matching_ms = costs, aggregation and winners, speckle_ms = speckle removal.
  DisparityImage compute(const ImageU8& left, const ImageU8& right, MatchTimings* timings = nullptr);
  void compute(const ImageU8& left, const ImageU8& right, DisparityImage& disparity, MatchTimings* timings = nullptr);
  /// Bytes of the buffers the last compute() kept (the first pass's sums dominate).
  std::size_t workspaceBytes() const;

 private:
  /// The aggregation and the winners into `disparity` (sized), census ready in the workspace: by the
  /// 8-bit kernel, or by the 16-bit or portable one.
  void aggregateU8(const ImageU8& left, DisparityImage& disparity);
  void aggregateWide(const ImageU8& left, const ImageU8& right, DisparityImage& disparity);

  SgmMatcherOptions options_;
  std::unique_ptr<detail::SgmWorkspace> workspace_;
};

/// The census transform: bit i of out(u, v) is set when the i-th pixel of the m x m window (row by
/// row, the centre skipped) is darker than the centre; borders replicate the edge pixels.
void censusTransform(const ImageU8& image, int block_size, Image<std::uint64_t>& out);

/// The plain-loop reference, written for clarity, not speed: the whole cost volume, each path's
/// recursion pixel by pixel in int arithmetic, the same winner rules. Honours every option but
/// speckle_window_px, threads and kernel. Tests require SgmMatcher to equal it exactly.
DisparityImage referenceSgm(const ImageU8& left, const ImageU8& right, const SgmMatcherOptions& options);

}  // namespace stereonav::stereo
