#pragma once
// Visual odometry against ground truth on a real rectified stereo sequence (vo-eval): KITTI's layout
// (io/kitti.hpp), the frames fed one by one to vo::VisualOdometry, its chained poses compared with the
// sequence's poses as KITTI's odometry benchmark does (translation in % of distance, rotation in deg/m,
// at the end and over every window of a few frames).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include "stereonav/vo/visual_odometry.hpp"

namespace stereonav::eval {

struct VoEvalOptions {
  vo::VisualOdometryOptions visual;
  /// With a value: the robot's case, each frame seeded by a simulated encoder prediction, the true
  /// planar motion with its distance scaled by (1 + s*n1) and its heading change moved by s*n2 rad per
  /// metre (n1, n2 standard normal). Without: no seed, the visual odometry's own motion prior.
  std::optional<double> encoder_noise;
  std::uint64_t seed = 1;
  int first_frame = 0;                          ///< the evaluation starts here (its pose is the origin)
  int max_frames = 0;                           ///< 0: all
  std::vector<int> windows_frames{10, 20, 40};  ///< sub-sequence lengths for the windowed errors
  int step = 1;                                 ///< every step-th frame (2: half the frame rate)
  /// Also each frame pair's heading change from its essential matrix (tracks of the left images
  /// alone: no stereo, no depth, none of the visual odometry's code): a check on the ground truth.
  bool cross_check = false;
};

struct VoWindowError {
  int frames = 0;
  int windows = 0;
  double translation_pct = 0;  ///< mean over the windows of |t error| / distance
  double rotation_deg_per_m = 0;
};

struct VoEvalSummary {
  int frames = 0, placed = 0, keyframes = 0;  ///< the first frame counts as placed (it is the origin)
  int recovered = 0;               ///< placed by a second tracking pass from their first pose
  int revised = 0;                 ///< frames whose motion carries the last keyframes solved again at a new offset
  double disparity_offset_px = 0;  ///< the visual odometry's estimate at the end
  double distance_m = 0;
  double end_translation_error_m = 0, end_translation_pct = 0;
  double end_heading_error_deg = 0;   ///< estimated minus true heading (yaw about the vertical)
  double end_rotation_error_deg = 0;  ///< the whole rotation's error
  double end_rotation_deg_per_m = 0;
  double heading_change_rms_deg = 0;  ///< frame to frame
  std::vector<VoWindowError> windows;
  double mean_ms = 0, max_ms = 0;  ///< VisualOdometry::process per frame (this machine)
  double mean_tracked = 0, mean_inliers = 0;
  /// cross_check: the essential matrices' heading changes summed, minus the true heading, at the end;
  /// and the pairs it could not solve.
  std::optional<double> essential_end_heading_error_deg;
  int essential_failed = 0;
};

using VoEvalProgress = std::function<void(int done, int total)>;

/// Runs the sequence at `sequence` and writes DIR/frames.csv, DIR/summary.json and DIR/tracks.png
/// (docs/formats.md). Throws Error on a bad sequence (one line naming the file).
VoEvalSummary runVoEval(const std::filesystem::path& sequence, const VoEvalOptions& options,
                        const std::filesystem::path& dir, const VoEvalProgress& progress = {});

}  // namespace stereonav::eval
