#include "stereo_pipeline.hpp"

#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/colormap.hpp"
#include "stereonav/io/pfm.hpp"
#include "stereonav/io/ply.hpp"
#include "stereonav/stereo/reprojection.hpp"

namespace stereonav::app {

void addMatcherFlags(CLI::App& cmd, stereo::SadMatcherOptions& o) {
  cmd.add_option("--min-disp", o.min_disparity_px, "smallest disparity searched [px] (d_min of eq. 9)")
      ->capture_default_str();
  cmd.add_option("--num-disp", o.num_disparities, "number of disparities searched")->capture_default_str();
  cmd.add_option("--block", o.block_size, "SAD window size m (odd), eq. 9")->capture_default_str();
  cmd.add_option("--threads", o.threads, "matcher threads (0 = all cores)")->capture_default_str();
  cmd.add_option_function<std::string>(
         "--prefilter",
         [&o](const std::string& s) {
           const auto p = stereo::prefilterFromString(s);
           if (!p) throw CLI::ValidationError("--prefilter", "'" + s + "': use xsobel or none");
           o.prefilter = *p;
         },
         "xsobel (robust to brightness differences) or none")
      ->default_str("xsobel");
  cmd.add_option("--prefilter-cap", o.prefilter_cap, "x-Sobel clamp, 1..63")->capture_default_str();
  cmd.add_option("--texture", o.texture_threshold, "texture threshold (0 = off)")->capture_default_str();
  cmd.add_option("--uniqueness", o.uniqueness_ratio_pct, "uniqueness ratio [%] (0 = off)")->capture_default_str();
  cmd.add_option("--lr-max-diff", o.lr_max_diff_px, "left-right check tolerance [px] (-1 = off)")
      ->capture_default_str();
  cmd.add_flag("!--no-subpixel", o.subpixel, "integer disparities only");
  cmd.add_flag_callback(
      "--robust", [&o] { o.makeRobust(); },
      "robot preset: left-right check 1 px and speckle removal 100/2 px (fewer, more reliable pixels)");
  cmd.add_option("--speckle-window", o.speckle_window_px, "largest speckle removed [px] (0 = off)")
      ->capture_default_str();
  cmd.add_option("--speckle-range", o.speckle_range_px, "disparity step inside a region [px]")->capture_default_str();
}

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

StereoProducts runStereo(const ImageU8& left, const ImageU8& right, const ImageRgb8& left_colour,
                         const stereo::SadMatcherOptions& options, const std::optional<RectifiedGeometry>& geometry,
                         bool warm_up) {
  StereoProducts out;
  stereo::SadMatcher matcher(options);
  if (warm_up) matcher.compute(left, right, out.disparity);
  stereo::MatchTimings t;
  matcher.compute(left, right, out.disparity, &t);
  out.timings.push_back({"prefilter", t.prefilter_ms});
  out.timings.push_back({"SAD matching + filters (eq. 9)", t.matching_ms});
  out.timings.push_back({"speckle removal", t.speckle_ms});
  if (geometry) {
    out.depth.emplace();
    out.points.emplace();
    const auto reproject = [&] {
      stereo::depthFromDisparity(out.disparity, *geometry, *out.depth);
      stereo::reprojectToPoints(out.disparity, *geometry, &left_colour, {}, *out.points);
    };
    if (warm_up) reproject();
    const auto t0 = std::chrono::steady_clock::now();
    reproject();
    out.timings.push_back({"depth + 3D points (eq. 10-11)", msSince(t0)});
  }
  return out;
}

std::vector<std::string> writeStereoProducts(const std::filesystem::path& dir, const StereoProducts& p,
                                             int num_disparities) {
  io::ensureDirectory(dir);
  std::vector<std::string> written;
  io::writePfm(dir / "disparity.pfm", p.disparity);
  io::writeColourisedPng(dir / "disparity.png", p.disparity,
                         io::ColourScale{0.0f, static_cast<float>(num_disparities), "disparity px"});
  written = {"disparity.pfm", "disparity.png"};
  if (p.depth) {
    io::writePfm(dir / "depth.pfm", *p.depth);
    io::ColourScale scale = io::autoScale(*p.depth, "depth m");
    std::swap(scale.min_value, scale.max_value);  // near = red, far = blue, as for disparity
    io::writeColourisedPng(dir / "depth.png", *p.depth, scale);
    written.insert(written.end(), {"depth.pfm", "depth.png"});
  }
  if (p.points) {
    io::writePly(dir / "points.ply", *p.points);
    written.push_back("points.ply");
  }
  return written;
}

void printTimings(const std::vector<StageTime>& timings) {
  double total = 0;
  for (const auto& t : timings) {
    fmt::print("  {:<34} {:8.2f} ms\n", t.stage, t.ms);
    total += t.ms;
  }
  fmt::print("  {:<34} {:8.2f} ms\n", "total", total);
}

}  // namespace stereonav::app
