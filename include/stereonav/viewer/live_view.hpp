#pragma once
// The live view: a web page served by the binary that shows a running mission (the left image and
// its disparity, the remembered local map with the 23 arcs, the world grid with the tracks and the
// goal, the active layer, the pose, the positioning's sensor use, the stage timings) and sends goals
// (a click on the image: a goal pixel, §V; a click on the map: a metric goal), stop, emergency stop
// and resume through the MissionControl. Frames are pushed as Server-Sent Events; the newest frame
// replaces an unsent one, and the drawing and encoding happen on the viewer's own thread, so a slow
// or absent browser never slows the control loop. Endpoints: docs/viewer.md.
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "stereonav/behavior/mission_control.hpp"
#include "stereonav/behavior/mission.hpp"
#include "stereonav/behavior/mission_observer.hpp"

namespace stereonav::viewer {

struct ServeAddress {
  std::string host = "127.0.0.1";
  int port = 8080;  ///< 0: any free port (see LiveView::port())
};

/// "[ADDR:]PORT" (e.g. 8080, 127.0.0.1:8080, 0.0.0.0:9000); throws Error naming --serve.
ServeAddress parseServeAddress(const std::string& text);
/// 127.0.0.0/8, ::1 and localhost.
bool isLoopback(const std::string& host);

/// What the simulator adds under the world grid: its top view (BGR), with its scale.
struct Backdrop {
  cv::Mat top_view;
  double px_per_m = 50.0;
  double x0_m = 0, y0_m = 0;  ///< the world point at the picture's lower left corner
};

struct LiveViewOptions {
  ServeAddress address;
  /// When set, every request must carry it (?token=T, or the header X-Stereonav-Token); a
  /// non-loopback address is refused without one.
  std::string token;
  int max_streams = 8;  ///< event streams at once; one more is answered 503
  std::optional<Backdrop> backdrop;
  /// Why a metric goal is refused (outside the world, in an obstacle); "" accepts it. Empty: all accepted.
  std::function<std::string(const Eigen::Vector2d& goal_m)> check_goal;
  std::string title = "stereonav";  ///< shown on the page (the world's name)
  /// A recorded run (stereonav view LOG): every message is kept on a timeline that the page's time
  /// slider seeks (POST /api/seek) once openTimeline() is called; frames are encoded on the
  /// mission's thread, none dropped; goals, stops and resumes are refused (409).
  bool recorded = false;
  double recorded_duration_s = 0;  ///< the log's length, for the page's progress while it replays
};

class LiveView final : public behavior::MissionObserver {
 public:
  /// Binds and starts serving at once. Throws Error: a non-loopback address without a token, an
  /// address that cannot be bound (in use, not this machine's).
  LiveView(behavior::MissionControl& control, LiveViewOptions options);
  ~LiveView() override;
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;

  std::string url() const;  ///< http://HOST:PORT/ (with ?token=T when there is one)
  int port() const;
  int streams() const;      ///< event streams connected now

  /// The simulator's true pose (drawn as the true track); call from the mission's thread.
  void onTruth(double time_s, const Pose3& truth);

  /// A recorded run: the timeline is complete and the page's slider may seek it; `summary` is shown
  /// beside the slider (e.g. whether the replay equals the recording).
  void openTimeline(const std::string& summary);

  void onGoal(const behavior::GoalRecord& goal) override;
  void onCycle(const behavior::CycleRecord& cycle) override;
  void onFrame(const behavior::FrameRecord& frame) override;
  void onEnd(const behavior::MissionResult& result, const mapping::WorldGrid& grid) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stereonav::viewer
