#pragma once
// §III.A, eq. 9: SAD block matching over [min_disparity, min_disparity + num_disparities) with an
// odd m x m window, winner takes all, on a rectified pair (left image = reference).
//
// Beyond the paper, each switchable (defaults in brackets):
//  - prefilter [x-Sobel, capped]: removes brightness/gain differences between the two cameras;
//  - texture threshold [10]: windows with too little gradient energy are invalid;
//  - uniqueness ratio [15 %]: the best cost must beat every non-neighbouring disparity by this much;
//  - subpixel refinement [on]: equiangular line fit, the unbiased fit for SAD costs (Shimizu & Okutomi 2001);
//  - left-right consistency [off; 1 px in the robust preset]: the right view's winner, taken from the
//    same cost volume, must agree;
//  - speckle removal [off; 100 px regions, 2 px range in the robust preset] (cv::filterSpeckles);
//  - at the left border, pixels whose full range would leave the right image are matched over the
//    part of the range that stays inside it (cv::StereoBM marks them all invalid).
// The last two filters trade density for reliability: off by default they would only lower the dense
// bad-pixel scores (an invalid pixel counts as bad), on for a robot, where a false match is a phantom
// obstacle (docs/matcher.md). Invalid pixels are NaN: never guessed.
#include <memory>
#include <optional>
#include <string_view>

#include "stereonav/core/image.hpp"

namespace stereonav::stereo {

enum class Prefilter { kNone, kXSobel };

/// Which implementation computes the cost volume; all give identical results.
enum class MatcherKernel {
  kAuto,      ///< the fastest this build and these options allow (AVX-512 when compiled for it)
  kPortable,  ///< plain C++ the compiler vectorises for any CPU
};
std::string_view toString(Prefilter p);
std::optional<Prefilter> prefilterFromString(std::string_view s);

struct SadMatcherOptions {
  int min_disparity_px = 0;   ///< d_min of eq. 9, >= 0
  int num_disparities = 64;   ///< d_max - d_min + 1, > 0
  int block_size = 9;         ///< m of eq. 9, odd, >= 3
  Prefilter prefilter = Prefilter::kXSobel;
  int prefilter_cap = 31;     ///< x-Sobel response clamped to [-cap, cap], 1..63
  int texture_threshold = 10; ///< min sum of |x-gradient| (capped) over the window; 0 = off
  int uniqueness_ratio_pct = 15;  ///< 0 = off
  int lr_max_diff_px = -1;    ///< max left-right disagreement; < 0 = off
  bool subpixel = true;
  int speckle_window_px = 0;     ///< max area of a speckle region to remove; 0 = off
  int speckle_range_px = 2;      ///< max disparity step inside one region
  int threads = 1;               ///< 1 = single-threaded; 0 = all hardware threads; N = N threads
  MatcherKernel kernel = MatcherKernel::kAuto;

  /// eq. 9 alone: no prefilter and none of the filters (integer winner takes all).
  static SadMatcherOptions equation9Only(int min_disparity_px, int num_disparities, int block_size) {
    SadMatcherOptions o;
    o.min_disparity_px = min_disparity_px;
    o.num_disparities = num_disparities;
    o.block_size = block_size;
    o.prefilter = Prefilter::kNone;
    o.texture_threshold = 0;
    o.uniqueness_ratio_pct = 0;
    o.lr_max_diff_px = -1;
    o.subpixel = false;
    o.speckle_window_px = 0;
    return o;
  }

  /// The robust preset: left-right check 1 px, speckle removal 100 px / 2 px (what a robot runs).
  SadMatcherOptions& makeRobust() {
    lr_max_diff_px = 1;
    speckle_window_px = 100;
    speckle_range_px = 2;
    return *this;
  }

  /// Throws Error naming the field, its value and the rule.
  void validate() const;
  /// validate() plus the rules that depend on the image (window and range must fit).
  void validateFor(int width_px, int height_px) const;
  /// The ideal x-Sobel response range [0, 2*cap] or raw [0, 255]: the largest absolute difference.
  int maxAbsDifference() const { return prefilter == Prefilter::kXSobel ? 2 * prefilter_cap : 255; }
};

struct MatchTimings {
  double prefilter_ms = 0;
  double matching_ms = 0;  ///< cost volume, winner-takes-all, uniqueness, subpixel, LR check
  double speckle_ms = 0;
};

namespace detail {
struct MatcherWorkspace;
}

class SadMatcher {
 public:
  /// Validates the options (throws Error).
  explicit SadMatcher(SadMatcherOptions options);
  ~SadMatcher();
  SadMatcher(SadMatcher&&) noexcept;
  SadMatcher& operator=(SadMatcher&&) noexcept;
  const SadMatcherOptions& options() const { return options_; }

  /// Disparity of the left image in pixels, NaN = invalid. Both images grey, same size
  /// (throws Error otherwise). The matcher keeps its buffers from call to call (a robot matches
  /// the same size every cycle), so one instance must not be used by two threads at once;
  /// options.threads parallelises inside the call.
  DisparityImage compute(const ImageU8& left, const ImageU8& right, MatchTimings* timings = nullptr);
  /// The same, writing into `disparity` (resized when needed) to avoid an allocation per frame.
  void compute(const ImageU8& left, const ImageU8& right, DisparityImage& disparity, MatchTimings* timings = nullptr);

 private:
  SadMatcherOptions options_;
  std::unique_ptr<detail::MatcherWorkspace> workspace_;
};

/// x-Sobel prefilter, clamped: out = clamp(d/dx (1 2 1 smoothing), -cap, cap) + cap, replicated border.
/// `out` is resized when its size differs.
void prefilterXSobel(const ImageU8& image, int cap, ImageU8& out);
inline ImageU8 prefilterXSobel(const ImageU8& image, int cap) {
  ImageU8 out;
  prefilterXSobel(image, cap, out);
  return out;
}

}  // namespace stereonav::stereo
