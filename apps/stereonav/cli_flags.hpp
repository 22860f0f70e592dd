#pragma once
// The command line's shared flags, bound to the library's option structs, and small value parsers.
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Core>

#include "stereonav/core/pose.hpp"
#include "stereonav/core/stereo_products.hpp"
#include "stereonav/perception/frame_pipeline.hpp"
#include "stereonav/positioning/estimator.hpp"
#include "stereonav/robot/faults.hpp"
#include "stereonav/sim/robot.hpp"
#include "stereonav/stereo/matcher.hpp"

namespace stereonav::app {

/// Adds --matcher, the settings both matchers share (--min-disp --num-disp --threads --robust ...),
/// SAD's (--block --prefilter ...) and SGM's (--cost --paths --p1 --p2 ...), bound to `options`.
void addMatcherFlags(CLI::App& cmd, stereo::MatcherOptions& options);

/// The matcher's flags, then --cell --range --slope-limit --step-limit --overhang-limit
/// --no-noise-widening --no-side-steps --require-clearance --rule --unknown-passable --no-hidden-obstacles --arc-length --stride, bound to `options`.
void addPipelineFlags(CLI::App& cmd, perception::FramePipelineOptions& options);
/// The help of two of them that bench-nav offers too, for comparisons.
inline constexpr const char* kNoSideStepsHelp =
    "the step test along the rows only, as eq. 13's scan (a ramp's side edge goes unseen; for comparisons)";
inline constexpr const char* kRequireClearanceHelp =
    "a cell is passable only when the body's whole height above it was seen free (what hangs above a cell, "
    "clearance.hpp; off by default, docs/mapping.md)";

/// --ed --eb --slip --compass-noise-deg --hard-iron-x --hard-iron-y, bound to `errors` (the simulator's
/// truth, which the stack does not know); validated by the caller with errors.validate().
void addRobotErrorFlags(CLI::App& cmd, sim::RobotErrors& errors);

/// --averaging-distance, --gate-deg and --plain-mean / --trend, bound to complex positioning's
/// options (validated when the estimator is made). `trend_by_default` picks which of the two flags
/// the command offers.
void addComplexPositioningFlags(CLI::App& cmd, positioning::ComplexOptions& options, bool trend_by_default);

/// --config FILE (a robot config, docs/formats.md), bound to `path`. It cannot be combined with the
/// command's positioning flags (--estimator and the complex-positioning ones): put those in the file.
void addRobotConfigFlag(CLI::App& cmd, std::string& path);

/// --faults FILE and --fault KIND[:key=value,...] (repeated): faults to inject (docs/faults.md).
struct FaultFlags {
  std::string file;
  std::vector<std::string> faults;
  /// The file's faults, then the flags'; throws Error naming the bad one.
  robot::FaultSpec spec() const;
};
void addFaultFlags(CLI::App& cmd, FaultFlags& flags);

/// "x,y,yaw_deg" (metres, degrees); `flag` names the option in errors.
Pose2 parsePose(const std::string& text, const char* flag);
/// "x,y" (metres).
Eigen::Vector2d parsePoint(const std::string& text, const char* flag);

void printTimings(const std::vector<StageTime>& timings);

}  // namespace stereonav::app
