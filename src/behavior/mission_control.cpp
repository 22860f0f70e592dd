#include "stereonav/behavior/mission_control.hpp"

#include <fmt/format.h>

#include "stereonav/perception/frame_pipeline.hpp"

namespace stereonav::behavior {

void MissionControl::stop() {
  const std::lock_guard lock(mutex_);
  stop_ = true;
}

void MissionControl::emergencyStop() {
  const std::lock_guard lock(mutex_);
  hold_ = true;
}

void MissionControl::resume() {
  const std::lock_guard lock(mutex_);
  hold_ = false;
}

GoalAnswer MissionControl::setGoal(const Eigen::Vector2d& goal_m) {
  if (!goal_m.allFinite()) return {false, goal_m, "the goal must be finite x,y metres"};
  const std::lock_guard lock(mutex_);
  goal_m_ = goal_m;
  return {true, goal_m, ""};
}

GoalAnswer MissionControl::goalForPixel(int u, int v) const {
  if (!pixel_goals_) return {false, {}, "this mission takes no pixel goals (its control was made without them)"};
  const std::shared_ptr<const PixelGoalView> view = latestView();
  if (!view) return {false, {}, "no frame has been mapped yet: wait for the first image"};
  if (!view->disparity.contains(u, v)) {
    return {false, {}, fmt::format("pixel ({}, {}) lies outside the {}x{} left image", u, v, view->disparity.width(),
                                   view->disparity.height())};
  }
  const auto p = perception::pixelToWorld(view->disparity, view->geometry, u, v, view->level, view->robot,
                                          view->wheel_radius_m);
  if (!p) {
    return {false, {}, fmt::format("pixel ({}, {}) has no valid disparity (weak texture or occluded): pick a textured spot",
                                   u, v)};
  }
  return {true, p->head<2>(), ""};
}

GoalAnswer MissionControl::setGoalPixel(int u, int v) {
  const GoalAnswer answer = goalForPixel(u, v);
  return answer.accepted ? setGoal(answer.goal_m) : answer;
}

ControlState MissionControl::state() const {
  const std::lock_guard lock(mutex_);
  return stop_ ? ControlState::kStopping : hold_ ? ControlState::kHeld : ControlState::kRunning;
}

std::shared_ptr<const PixelGoalView> MissionControl::latestView() const {
  const std::lock_guard lock(mutex_);
  return view_;
}

MissionControl::Pending MissionControl::take() {
  const std::lock_guard lock(mutex_);
  Pending p{stop_, hold_, goal_m_};
  goal_m_.reset();
  return p;
}

void MissionControl::publish(std::shared_ptr<const PixelGoalView> view) {
  const std::lock_guard lock(mutex_);
  view_ = std::move(view);
}

}  // namespace stereonav::behavior
