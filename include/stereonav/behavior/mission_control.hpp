#pragma once
// Steering a running mission from other threads (a viewer, a joystick, a signal handler): stop,
// emergency stop and resume, a new goal in world metres or as a pixel of the latest left image
// (the paper's goal picking, §V). Every member is thread-safe. The mission takes requests up at the
// start and at the end of each control cycle, so a stop ends it within one cycle.
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "stereonav/core/image.hpp"
#include "stereonav/core/pose.hpp"
#include "stereonav/core/stereo_geometry.hpp"
#include "stereonav/mapping/local_grid.hpp"

namespace stereonav::behavior {

/// The latest mapped frame as goal picking by pixel needs it: its disparity, its geometry, and where
/// the camera stood (the estimated pose, the camera -> level transform).
struct PixelGoalView {
  double time_s = 0;
  DisparityImage disparity;
  RectifiedGeometry geometry;
  mapping::FrameTransform level;
  Pose3 robot;  ///< estimated, world
  double wheel_radius_m = 0.05;
};

/// A goal request's answer: accepted with the goal it leads to, or refused with the reason.
struct GoalAnswer {
  bool accepted = false;
  Eigen::Vector2d goal_m = Eigen::Vector2d::Zero();  ///< world
  std::string reason;                                 ///< why it was refused ("" when accepted)
};

enum class ControlState { kRunning, kHeld, kStopping };

class MissionControl {
 public:
  /// With `pixel_goals` the mission hands over a copy of each mapped frame's disparity (1.2 MB at
  /// 640x480) for setGoalPixel; without, it copies nothing and pixel goals are refused.
  explicit MissionControl(bool pixel_goals = true) : pixel_goals_(pixel_goals) {}
  /// Ends the mission at the next cycle boundary (status "stopped"), motors stopped; the reports are
  /// written as for any other end.
  void stop();
  /// Motors to zero at once, no ramp, and held there (the mission goes on sensing) until resume().
  void emergencyStop();
  /// Leaves an emergency stop; the robot replans before it drives again.
  void resume();
  /// A new goal in world metres; refused when not finite.
  GoalAnswer setGoal(const Eigen::Vector2d& goal_m);
  /// A new goal as left-image pixel (u, v) of the latest mapped frame, through its disparity (eq.
  /// 10-12) and the pose it was taken from; refused before the first frame, outside the image and
  /// where the disparity is invalid.
  GoalAnswer setGoalPixel(int u_px, int v_px);
  /// The goal that setGoalPixel(u, v) would set, or why it would refuse; sets nothing.
  GoalAnswer goalForPixel(int u_px, int v_px) const;
  bool pixelGoals() const { return pixel_goals_; }
  ControlState state() const;
  /// The latest view for pixel goals (nullptr before the first mapped frame).
  std::shared_ptr<const PixelGoalView> latestView() const;

  // The mission's side (its own thread).
  struct Pending {
    bool stop = false, hold = false;
    std::optional<Eigen::Vector2d> goal_m;  ///< taken: a later take() sees it no more
  };
  Pending take();
  void publish(std::shared_ptr<const PixelGoalView> view);

 private:
  const bool pixel_goals_;
  mutable std::mutex mutex_;
  bool stop_ = false, hold_ = false;
  std::optional<Eigen::Vector2d> goal_m_;
  std::shared_ptr<const PixelGoalView> view_;
};

}  // namespace stereonav::behavior
