#include "stereonav/stereo/matcher.hpp"

#include <fmt/format.h>

namespace stereonav::stereo {

std::string_view toString(MatcherKind k) { return k == MatcherKind::kSad ? "sad" : "sgm"; }

std::optional<MatcherKind> matcherKindFromString(std::string_view s) {
  if (s == "sad") return MatcherKind::kSad;
  if (s == "sgm") return MatcherKind::kSgm;
  return std::nullopt;
}

void MatcherOptions::setRange(int min_disparity_px, int num_disparities) {
  sad.min_disparity_px = sgm.min_disparity_px = min_disparity_px;
  sad.num_disparities = sgm.num_disparities = num_disparities;
}

void MatcherOptions::setThreads(int n) { sad.threads = sgm.threads = n; }

MatcherOptions& MatcherOptions::makeRobust() {
  sad.makeRobust();
  sgm.makeRobust();
  return *this;
}

void MatcherOptions::validate() const { kind == MatcherKind::kSad ? sad.validate() : sgm.validate(); }

void MatcherOptions::validateFor(int width_px, int height_px) const {
  kind == MatcherKind::kSad ? sad.validateFor(width_px, height_px) : sgm.validateFor(width_px, height_px);
}

std::string MatcherOptions::describe() const {
  const auto filters = [](int lr, int speckle, int range) {
    return fmt::format("LR check {}, speckle {}", lr >= 0 ? fmt::format("{} px", lr) : "off",
                       speckle > 0 ? fmt::format("{}/{} px", speckle, range) : "off");
  };
  if (kind == MatcherKind::kSad) {
    return fmt::format("SAD (eq. 9), block {}, disparities {}..{}, {}", sad.block_size, sad.min_disparity_px,
                       sad.min_disparity_px + sad.num_disparities - 1,
                       filters(sad.lr_max_diff_px, sad.speckle_window_px, sad.speckle_range_px));
  }
  return fmt::format("SGM, {} {}, {} paths, P1 {} P2 {}, disparities {}..{}, {}",
                     sgm.cost == MatchingCost::kCensus ? "census" : "Birchfield-Tomasi",
                     sgm.cost == MatchingCost::kCensus ? fmt::format("{0}x{0}", sgm.block_size) : "per pixel", sgm.paths,
                     sgm.p1, sgm.p2, sgm.min_disparity_px, sgm.min_disparity_px + sgm.num_disparities - 1,
                     filters(sgm.lr_max_diff_px, sgm.speckle_window_px, sgm.speckle_range_px));
}

namespace {
std::variant<SadMatcher, SgmMatcher> make(const MatcherOptions& o) {
  if (o.kind == MatcherKind::kSad) return std::variant<SadMatcher, SgmMatcher>(std::in_place_type<SadMatcher>, o.sad);
  return std::variant<SadMatcher, SgmMatcher>(std::in_place_type<SgmMatcher>, o.sgm);
}
}  // namespace

StereoMatcher::StereoMatcher(const MatcherOptions& options) : options_(options), matcher_(make(options)) {}

void StereoMatcher::compute(const ImageU8& left, const ImageU8& right, DisparityImage& disparity,
                            MatchTimings* timings) {
  std::visit([&](auto& m) { m.compute(left, right, disparity, timings); }, matcher_);
}

}  // namespace stereonav::stereo
