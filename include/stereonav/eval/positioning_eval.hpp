#pragma once
// Positioning against ground truth (positioning-eval): dead reckoning, compass alone, complex
// positioning and the EKF (and, with the camera, complex_vo and ekf_vo) fed the same simulated
// sensors along one route, seed after seed, against the true pose (§II).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "stereonav/positioning/estimator.hpp"
#include "stereonav/sim/robot.hpp"

namespace stereonav::eval {

struct PositioningEvalOptions {
  std::string world = "ferrous", route = "square:4";
  int seeds = 20;
  int first_seed = 1;
  sim::RobotErrors errors = sim::RobotErrors::realistic();
  double min_distance_m = 30.0;
  positioning::ComplexOptions complex;  ///< the paper's plain mean by default (docs/positioning.md)
  std::string config;
  int jobs = 0;
  bool visual = false;             ///< also complex_vo and ekf_vo, the camera's heading changes rendered and tracked
  double frame_interval_s = 0.2;   ///< its stereo frames
  double tilt_deg = 30.0;          ///< the head's tilt for them (the mission's: the ground ahead)
  /// A diagnostic, not an estimator: compass readings that the simulator's truth says iron turns by
  /// more than this are withheld from the fusing estimators (what a perfect iron detector would do).
  std::optional<double> oracle_iron_deg;
};

struct EstimatorErrors {
  positioning::EstimatorKind kind;
  double final_error_m = 0;       ///< mean over the seeds
  double error_pct = 0;           ///< final error in % of the distance, mean over the seeds
  double error_pct_standard_error = 0;
  double mean_heading_error_deg = 0, max_heading_error_deg = 0;
};

struct PositioningEvalSummary {
  std::string world;
  double mean_distance_m = 0;
  int collisions = 0;
  std::vector<EstimatorErrors> estimators;
  long long frames = 0, frames_measured = 0;        ///< visual: the camera's frames, and those it placed
  long long compass_readings = 0, compass_withheld = 0;  ///< the oracle's share
};

/// Runs every seed (in parallel, each its own simulator; summed in seed order) and writes
/// DIR/<seed>.csv, DIR/summary.json and DIR/tracks.png (docs/formats.md). Throws Error on bad options.
PositioningEvalSummary runPositioningEval(const PositioningEvalOptions& options, const std::filesystem::path& dir);

}  // namespace stereonav::eval
