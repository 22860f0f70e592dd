#include "cli_flags.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include <fmt/format.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"

namespace stereonav::app {

void addMatcherFlags(CLI::App& cmd, stereo::MatcherOptions& o) {
  cmd.add_option_function<std::string>(
         "--matcher",
         [&o](const std::string& s) {
           const auto k = stereo::matcherKindFromString(s);
           if (!k) throw CLI::ValidationError("--matcher", "'" + s + "': use sad or sgm");
           o.kind = *k;
         },
         "sad (block matching, eq. 9) or sgm (semi-global matching: dense on weak texture)")
      ->default_str(std::string(stereo::toString(o.kind)));
  // The settings both matchers have.
  const auto both = [&cmd](const std::string& name, const std::string& help, int current,
                           std::function<void(int)> set) {
    cmd.add_option_function<int>(name, std::move(set), help)->default_str(std::to_string(current));
  };
  both("--min-disp", "smallest disparity searched [px] (d_min of eq. 9)", o.minDisparity(),
       [&o](int d) { o.setRange(d, o.numDisparities()); });
  both("--num-disp", "number of disparities searched", o.numDisparities(),
       [&o](int n) { o.setRange(o.minDisparity(), n); });
  both("--threads", "matcher threads (0 = all cores)", o.threads(), [&o](int n) { o.setThreads(n); });
  cmd.add_option_function<int>(
      "--uniqueness", [&o](int p) { o.sad.uniqueness_ratio_pct = o.sgm.uniqueness_ratio_pct = p; },
      fmt::format("uniqueness ratio [%] (0 = off; default SAD {}, SGM {})", o.sad.uniqueness_ratio_pct,
                  o.sgm.uniqueness_ratio_pct));
  both("--lr-max-diff", "left-right check tolerance [px] (-1 = off)", o.sad.lr_max_diff_px,
       [&o](int d) { o.sad.lr_max_diff_px = o.sgm.lr_max_diff_px = d; });
  cmd.add_flag_callback(
      "--no-subpixel", [&o] { o.sad.subpixel = o.sgm.subpixel = false; }, "integer disparities only");
  cmd.add_flag_callback(
      "--robust", [&o] { o.makeRobust(); },
      "robot preset: left-right check 1 px and speckle removal 100/2 px (fewer, more reliable pixels)");
  both("--speckle-window", "largest speckle removed [px] (0 = off)", o.sad.speckle_window_px,
       [&o](int n) { o.sad.speckle_window_px = o.sgm.speckle_window_px = n; });
  both("--speckle-range", "disparity step inside a region [px]", o.sad.speckle_range_px,
       [&o](int n) { o.sad.speckle_range_px = o.sgm.speckle_range_px = n; });
  // SAD's own.
  cmd.add_option("--block", o.sad.block_size, "SAD window size m (odd), eq. 9")->capture_default_str();
  cmd.add_option_function<std::string>(
         "--prefilter",
         [&o](const std::string& s) {
           const auto p = stereo::prefilterFromString(s);
           if (!p) throw CLI::ValidationError("--prefilter", "'" + s + "': use xsobel or none");
           o.sad.prefilter = *p;
         },
         "SAD: xsobel (robust to brightness differences) or none")
      ->default_str("xsobel");
  cmd.add_option("--prefilter-cap", o.sad.prefilter_cap, "SAD: x-Sobel clamp, 1..63")->capture_default_str();
  cmd.add_option("--texture", o.sad.texture_threshold, "SAD: texture threshold (0 = off)")->capture_default_str();
  // SGM's own.
  cmd.add_option_function<std::string>(
         "--cost",
         [&o](const std::string& s) {
           const auto c = stereo::matchingCostFromString(s);
           if (!c) throw CLI::ValidationError("--cost", "'" + s + "': use census or bt");
           o.sgm.cost = *c;
         },
         "SGM: matching cost, census (Hamming distance) or bt (Birchfield-Tomasi, per pixel)")
      ->default_str("census");
  cmd.add_option("--census-window", o.sgm.block_size, "SGM: census window m (odd, 3..7)")->capture_default_str();
  cmd.add_option("--paths", o.sgm.paths, "SGM: aggregation paths, 4 or 8")->capture_default_str();
  cmd.add_option("--p1", o.sgm.p1, "SGM: penalty of a 1 px disparity step")->capture_default_str();
  cmd.add_option("--p2", o.sgm.p2, "SGM: penalty of a larger step (>= p1)")->capture_default_str();
  cmd.add_option("--p2-step", o.sgm.p2_intensity_step,
                 "SGM: P2 falls as T/|dI| beyond this intensity step T (0 = constant P2)")
      ->capture_default_str();
}

void printTimings(const std::vector<StageTime>& timings) {
  double total = 0;
  for (const auto& t : timings) {
    fmt::print("  {:<34} {:8.2f} ms\n", t.stage, t.ms);
    total += t.ms;
  }
  fmt::print("  {:<34} {:8.2f} ms\n", "total", total);
}

void addPipelineFlags(CLI::App& cmd, perception::FramePipelineOptions& o) {
  addMatcherFlags(cmd, o.matcher);
  cmd.add_option("--cell", o.window.cell_m, "grid cell size [m]")->capture_default_str();
  cmd.add_option("--range", o.window.range_m, "map window ahead of the robot [m]")->capture_default_str();
  cmd.add_option("--slope-limit", o.obstacles.slope_limit_deg, "steepest drivable slope [deg] (eq. 13)")->capture_default_str();
  cmd.add_option("--step-limit", o.obstacles.step_limit_m, "highest climbable step [m] (the paper's high limit)")
      ->capture_default_str();
  cmd.add_option("--overhang-limit", o.obstacles.overhang_limit_m,
                 "lowest overhang the robot passes under [m] (the paper's low limit)")
      ->capture_default_str();
  cmd.add_flag_callback("--no-noise-widening", [&o] { o.obstacles.noise_k_sigma = 0; },
                        "the paper's fixed thresholds (no widening with the stereo error at range)");
  cmd.add_option_function<std::string>(
         "--rule",
         [&o](const std::string& s) {
           const auto r = planning::selectionRuleFromString(s);
           if (!r) throw CLI::ValidationError("--rule", "'" + s + "': use nearest or scored");
           o.planner.rule = *r;
         },
         "arc selection: nearest (the paper's) or scored (goal, clearance, heading)")
      ->default_str("nearest");
  cmd.add_flag("--unknown-passable", o.planner.unknown_is_passable, "let arcs cross unknown cells");
  cmd.add_flag_callback("--no-side-steps", [&o] { o.obstacles.steps_across_rows = false; }, kNoSideStepsHelp);
  cmd.add_flag_callback("--require-clearance", [&o] { o.require_clearance = true; }, kRequireClearanceHelp);
  cmd.add_flag_callback("--no-hidden-obstacles", [&o] { o.occlusion.enabled = false; },
                        "no obstacles inferred from holes in the disparity above matched floor (docs/mapping.md)");
  cmd.add_option("--arc-length", o.planner.arc_length_m, "length of each arc [m]")->capture_default_str();
  cmd.add_option("--stride", o.pixel_stride, "use every n-th pixel in u and v for the grid")->capture_default_str();
}

void addRobotErrorFlags(CLI::App& cmd, sim::RobotErrors& e) {
  cmd.add_option("--ed", e.ed, "simulated wheels: actual right/left diameter ratio (UMBmark Ed)")->capture_default_str();
  cmd.add_option("--eb", e.eb, "simulated wheel base: actual/nominal (UMBmark Eb)")->capture_default_str();
  cmd.add_option("--slip", e.slip_sigma, "random slip: std of each wheel's travel error after 1 m")->capture_default_str();
  cmd.add_option_function<double>(
         "--compass-noise-deg", [&e](double deg) { e.compass_noise_rad = deg * std::numbers::pi / 180.0; },
         "compass heading noise (std) [deg]")
      ->default_str(fmt::format("{:.2f}", e.compass_noise_rad * 180.0 / std::numbers::pi));
  cmd.add_option("--hard-iron-x", e.compass_hard_iron_x, "compass hard-iron offset, body x [earth field]")->capture_default_str();
  cmd.add_option("--hard-iron-y", e.compass_hard_iron_y, "compass hard-iron offset, body y [earth field]")->capture_default_str();
}

void addComplexPositioningFlags(CLI::App& cmd, positioning::ComplexOptions& options, bool trend_by_default) {
  cmd.add_option("--averaging-distance", options.averaging_distance_m,
                 "complex positioning: the distance eq. 8's mean is taken over [m]")
      ->capture_default_str();
  cmd.add_option_function<double>(
         "--gate-deg", [&options](double deg) { options.gate_rad = degToRad(deg); },
         fmt::format("complex positioning: reject a compass correction this far from the running one [deg] (default {:.0f})",
                     radToDeg(options.gate_rad)))
      ->check(CLI::Range(0.1, 180.0));
  if (trend_by_default) {
    cmd.add_flag("!--plain-mean", options.follow_trend,
                 "complex positioning: the paper's plain mean of eq. 8 instead of the corrections' trend");
  } else {
    cmd.add_flag("--trend", options.follow_trend,
                 "complex positioning: follow the corrections' trend instead of the paper's plain mean of eq. 8");
  }
}

void addRobotConfigFlag(CLI::App& cmd, std::string& path) {
  CLI::Option* opt = cmd.add_option("--config", path,
                                    "robot config YAML: estimator, its options, calibrated odometry (docs/formats.md)");
  for (const char* name : {"--estimator", "--averaging-distance", "--gate-deg", "--plain-mean", "--trend"})
    if (CLI::Option* other = cmd.get_option_no_throw(name)) opt->excludes(other);
}

robot::FaultSpec FaultFlags::spec() const {
  robot::FaultSpec spec = file.empty() ? robot::FaultSpec{} : robot::loadFaultSpec(file);
  for (const std::string& f : faults) spec.faults.push_back(robot::parseFaultFlag(f));
  return spec;
}

void addFaultFlags(CLI::App& cmd, FaultFlags& flags) {
  cmd.add_option("--faults", flags.file, "inject the faults of this file between the robot and the stack (docs/faults.md)");
  cmd.add_option("--fault", flags.faults,
                 "inject a fault, KIND[:from_s=S,to_s=S,share=P,magnitude=M], repeatable; kinds: " + robot::faultKindNames())
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

Pose2 parsePose(const std::string& text, const char* flag) {
  std::istringstream in(text);
  Pose2 p;
  char c1 = 0, c2 = 0;
  double yaw_deg = 0;
  if (!(in >> p.x_m >> c1 >> p.y_m >> c2 >> yaw_deg) || c1 != ',' || c2 != ',' || !in.eof() || !std::isfinite(p.x_m) ||
      !std::isfinite(p.y_m) || !std::isfinite(yaw_deg)) {
    throw Error(fmt::format("{} '{}': write x,y,yaw_deg in metres and degrees, e.g. 1.5,2,30", flag, text));
  }
  p.yaw_rad = yaw_deg * std::numbers::pi / 180.0;
  return p;
}

Eigen::Vector2d parsePoint(const std::string& text, const char* flag) {
  std::istringstream in(text);
  double x = 0, y = 0;
  char c = 0;
  if (!(in >> x >> c >> y) || c != ',' || !in.eof() || !std::isfinite(x) || !std::isfinite(y)) {
    throw Error(fmt::format("{} '{}': write x,y in metres, e.g. 6.5,4", flag, text));
  }
  return {x, y};
}

}  // namespace stereonav::app
