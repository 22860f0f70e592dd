#pragma once
// Beyond the paper: stereo visual odometry, a second source of the robot's heading change beside the
// encoders (eq. 4), one that wheel slip and a wrong wheel base do not bend and iron does not distort.
//
// Keyframe tracking: corners of a keyframe's left image get their depth from a sparse stereo match
// (eq. 9-11 at the corners), are tracked through the following left images (pyramidal Lucas-Kanade,
// forward-backward checked) and the camera's pose against the keyframe is solved by PnP with RANSAC.
// Each frame's motion is measured against the keyframe, not chained frame to frame, so the error does
// not grow with the frame rate; a new keyframe is taken when too few corners survive, and when the
// keyframe's corners are lost at once (a sharp turn) the previous frame becomes the keyframe and the
// frame is measured against it. Without an encoder prediction, the last measured motion is the prior;
// when the prior is off (the first frames, a sudden turn), RANSAC over the tracks that followed gives
// a pose to track again from. A disparity offset common to all stereo matches (a rectification off
// by a pixel) is estimated from the motion and taken into the depths; when it moves, the last
// keyframes' poses are solved again with it, and the next motion carries the change.
#include <memory>
#include <optional>

#include "stereonav/core/robot_io.hpp"
#include "stereonav/core/sensors.hpp"
#include "stereonav/geometry/camera_mount.hpp"

namespace stereonav::vo {

struct VisualOdometryOptions {
  int max_corners = 300;
  double min_corner_distance_px = 12.0;
  int stereo_window_px = 11;          ///< odd: the correlation window of the sparse stereo match
  double max_disparity_px = 128.0;
  double min_stereo_score = 0.85;     ///< normalised cross-correlation a stereo match must reach
  double max_depth_m = 400.0;         ///< farther corners are dropped (far ones fix the rotation best)
  double bucket_px = 0.0;             ///< > 0: corners picked per cell of this size, spread over the image
  int track_window_px = 21;           ///< Lucas-Kanade window
  int pyramid_levels = 3;
  double max_forward_backward_px = 0.5;
  double ransac_threshold_px = 1.0;
  int min_inliers = 25;               ///< fewer: no measurement this frame
  int keyframe_min_tracks = 80;       ///< fewer corners left: the current frame becomes the keyframe
  /// Without an encoder prediction, the last measured motion (scaled to the time between frames)
  /// seeds the tracker and the solve; false: no motion.
  bool constant_velocity_prior = true;
  /// When the keyframe's corners are lost, measure the frame against the previous frame's corners
  /// (false: the frame is not placed and starts a keyframe).
  bool reanchor_on_loss = true;
  /// When the solve from the prior keeps fewer than keyframe_min_tracks inliers, track again from a
  /// pose the first tracks agree on (the solve's, or RANSAC's among them when it failed) and keep the
  /// pass with more inliers (false: one pass only).
  bool ransac_recovery = true;
  /// Estimate, from the frames' motion, a disparity offset that every stereo match is taken larger by
  /// (a rectification off by a pixel makes far points too far), and use it for later keyframes.
  bool estimate_disparity_offset = true;
  double max_disparity_offset_px = 3.0;  ///< the estimate is kept within +- this
  /// When the offset moves, the poses of the last this many keyframes, each in the one before, are
  /// solved again with their points at the new offset, and the next motion reported carries the
  /// change (VisualOdometryResult::revised); 0: what was measured stays.
  int revise_spans = 20;
  void validate() const;
};

/// One frame's result. `measured` is false when the frame could not be placed (too few corners, a
/// blank image, a failed solve): the caller then relies on the encoders alone.
struct VisualOdometryResult {
  bool measured = false;
  VisualHeadingReading reading;  ///< the heading change since the previous frame
  geometry::Transform robot_now_in_keyframe = geometry::Transform::Identity();  ///< against the keyframe measured
  /// This frame's robot pose in the previous one's, as now known: chaining the motions gives the
  /// chain of keyframes as last measured (with `revised`, the change of its past spans is in it).
  geometry::Transform motion = geometry::Transform::Identity();
  int tracked = 0, inliers = 0;
  bool new_keyframe = false;  ///< this frame is the keyframe the next are measured against
  bool reanchored = false;    ///< the keyframe's corners were lost: measured against the previous frame
  bool recovered = false;     ///< the prior was off: measured by a second pass from the first tracks' pose
  double disparity_offset_px = 0;  ///< the disparity offset in use after this frame
  bool revised = false;  ///< the offset moved: the last keyframes' poses were solved again (see motion)
};

class VisualOdometry {
 public:
  explicit VisualOdometry(const VisualOdometryOptions& options = {});
  ~VisualOdometry();
  VisualOdometry(VisualOdometry&&) noexcept;
  VisualOdometry& operator=(VisualOdometry&&) noexcept;
  /// A rectified pair taken with the left camera at `left_camera_to_robot`. `predicted_motion`: the
  /// robot's motion since the previous frame as the encoders see it (the previous robot frame ->
  /// this one, a pose of this frame in the previous), used to seed the tracker and the solve; without
  /// one, the last measured motion (options.constant_velocity_prior).
  VisualOdometryResult process(const StereoFrame& frame, const geometry::Transform& left_camera_to_robot,
                               const std::optional<Pose2>& predicted_motion = std::nullopt);
  void reset();

 private:
  struct State;
  VisualOdometryOptions o_;
  std::unique_ptr<State> state_;
};

}  // namespace stereonav::vo
