#pragma once
// The matcher a program or the robot runs: the SAD block matcher of eq. 9 or semi-global matching,
// chosen by name (`--matcher sad|sgm`, the robot config's `perception.matcher`), behind one interface.
// Both keep their own options; the settings that mean the same in both (range, threads, winner
// filters, the robust preset) are set on both at once through the setters below.
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "stereonav/stereo/sad_matcher.hpp"
#include "stereonav/stereo/sgm_matcher.hpp"

namespace stereonav::stereo {

enum class MatcherKind { kSad, kSgm };
std::string_view toString(MatcherKind k);
std::optional<MatcherKind> matcherKindFromString(std::string_view s);

struct MatcherOptions {
  MatcherKind kind = MatcherKind::kSad;
  SadMatcherOptions sad;
  SgmMatcherOptions sgm;

  int minDisparity() const { return kind == MatcherKind::kSad ? sad.min_disparity_px : sgm.min_disparity_px; }
  int numDisparities() const { return kind == MatcherKind::kSad ? sad.num_disparities : sgm.num_disparities; }
  /// One past the largest disparity searched.
  int disparityEnd() const { return minDisparity() + numDisparities(); }
  int threads() const { return kind == MatcherKind::kSad ? sad.threads : sgm.threads; }
  /// Both matchers' range, threads, left-right check and speckle filter.
  void setRange(int min_disparity_px, int num_disparities);
  void setThreads(int threads);
  MatcherOptions& makeRobust();
  /// The chosen matcher's options (throws Error naming the field).
  void validate() const;
  void validateFor(int width_px, int height_px) const;
  /// A one-line summary of the chosen matcher's settings, for reports.
  std::string describe() const;
};

/// The chosen matcher, its buffers kept from call to call (one thread at a time, as each matcher).
class StereoMatcher {
 public:
  explicit StereoMatcher(const MatcherOptions& options);
  const MatcherOptions& options() const { return options_; }
  void compute(const ImageU8& left, const ImageU8& right, DisparityImage& disparity, MatchTimings* timings = nullptr);
  DisparityImage compute(const ImageU8& left, const ImageU8& right, MatchTimings* timings = nullptr) {
    DisparityImage d;
    compute(left, right, d, timings);
    return d;
  }

 private:
  MatcherOptions options_;
  std::variant<SadMatcher, SgmMatcher> matcher_;
};

}  // namespace stereonav::stereo
