#include "stereonav/log/replay.hpp"

#include <algorithm>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "stereonav/core/error.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/log/foxglove_messages.hpp"

namespace stereonav::log {
namespace {

/// The PNG of a foxglove.CompressedImage message.
std::vector<std::uint8_t> pngBytes(std::string_view text, const std::string& where) {
  auto [format, bytes] = parseCompressedImage(text, where);
  if (format != "png") throw Error(fmt::format("{}: a '{}' image; a replay needs the lossless PNG", where, format));
  return std::move(bytes);
}

ImageU8 decodeGrey(const std::vector<std::uint8_t>& png, const RectifiedGeometry& g, double time_s) {
  const std::string what = fmt::format("the log's stereo pair at {:.2f} s", time_s);
  const cv::Mat m = io::decodeChecked({reinterpret_cast<const char*>(png.data()), png.size()}, cv::IMREAD_UNCHANGED, what);
  if (m.empty() || m.type() != CV_8UC1 || m.cols != g.width_px || m.rows != g.height_px) {
    throw Error(fmt::format("{} does not decode to a {}x{} grey image", what, g.width_px, g.height_px));
  }
  return io::fromMatU8(m);
}

std::string describe(const MotorCommand& c) {
  return fmt::format("v {:.6g} m/s, omega {:.6g} rad/s, pan {:.6g}, tilt {:.6g} rad", c.v_mps, c.omega_radps,
                     c.pan_target_rad, c.tilt_target_rad);
}

bool same(const MotorCommand& a, const MotorCommand& b) {
  return a.v_mps == b.v_mps && a.omega_radps == b.omega_radps && a.pan_target_rad == b.pan_target_rad &&
         a.tilt_target_rad == b.tilt_target_rad;
}

}  // namespace

LogPlayer::LogPlayer(const std::filesystem::path& path) {
  std::size_t pending_left = 0, pending_right = 0;  // the next step whose image is still to come
  const auto nextStereo = [this](std::size_t& i) {
    while (i < steps_.size() && !steps_[i].sensors.frame.stereo) ++i;
    return i;
  };
  summary_ = io::mcap::read(path, [&](const io::mcap::Channel& ch, const io::mcap::Message& m) {
    const std::string where = fmt::format("{}: {} message {}", path.string(), ch.topic, m.sequence);
    if (ch.topic == "/robot/sensors") {
      steps_.push_back(Step{parseSensorFrame(m.data, where), {}, {}});
    } else if (ch.topic == "/camera/left" || ch.topic == "/camera/right") {
      std::size_t& i = ch.topic == "/camera/left" ? pending_left : pending_right;
      if (nextStereo(i) >= steps_.size())
        throw Error(fmt::format("{}: an image without a sensor frame that took it", where));
      (ch.topic == "/camera/left" ? steps_[i].left_png : steps_[i].right_png) = pngBytes(m.data, where);
      ++i;
    } else if (ch.topic == "/robot/command") {
      commands_.push_back(parseMotorCommand(m.data, where));
    } else if (ch.topic == "/mission/cycle") {
      const auto [t, pose] = parseCycle(m.data, where);
      estimates_.push_back(TimedPose{t, pose});
    } else if (ch.topic == "/truth/pose") {
      truth_.push_back(TimedPose{static_cast<double>(m.log_time_ns) * 1e-9, parsePoseInFrame(m.data, where)});
    } else if (ch.topic == "/mission/goal") {
      goals_.push_back(parseGoal(m.data, where));
    }
  });
  if (steps_.empty()) {
    throw Error(fmt::format("{}: no /robot/sensors messages: not a stereonav run log (record one with run --record)",
                            path.string()));
  }
  for (const Step& s : steps_) {
    if (s.sensors.frame.stereo && (s.left_png.empty() || s.right_png.empty())) {
      throw Error(fmt::format("{}: the stereo pair of the sensor frame at {:.2f} s is missing", path.string(),
                              s.sensors.frame.time_s));
    }
  }
}

const io::mcap::KeyValues& LogPlayer::metadata(const std::string& name) const {
  static const io::mcap::KeyValues kNone;
  for (const auto& m : summary_.metadata)
    if (m.name == name) return m.values;
  return kNone;
}

std::optional<Pose3> LogPlayer::truthAt(double time_s) const {
  const auto after = std::upper_bound(truth_.begin(), truth_.end(), time_s + 1e-6,  // log times are whole ns
                                      [](double t, const TimedPose& p) { return t < p.time_s; });
  if (after == truth_.begin()) return std::nullopt;
  return std::prev(after)->pose;
}

ReplayRobotIO::ReplayRobotIO(const LogPlayer& log, behavior::MissionControl& control, bool skip_first_goal)
    : log_(log), control_(control), goal_(skip_first_goal && !log.goals().empty() ? 1 : 0) {}

void ReplayRobotIO::command(const MotorCommand& c) {
  ++comparison_.commands;
  const auto& recorded = log_.commands();
  const bool differs = command_ >= recorded.size() || !same(recorded[command_].second, c);
  if (differs) {
    ++comparison_.commands_differing;
    if (!comparison_.first_difference_s) {
      comparison_.first_difference_s = time_s_;
      comparison_.first_difference =
          command_ >= recorded.size()
              ? fmt::format("the stack commanded {} after the recording's last command", describe(c))
              : fmt::format("recorded {}; replayed {}", describe(recorded[command_].second), describe(c));
    }
  }
  ++command_;
}

SensorFrame ReplayRobotIO::advance(double dt_s, bool want_stereo) {
  const auto& steps = log_.steps();
  if (step_ >= steps.size()) {
    // Past the log's end: a still robot, and the mission is stopped.
    comparison_.ran_past_end = true;
    control_.stop();
    last_.time_s += dt_s;
    last_.stereo.reset();
    last_.compass.reset();
    time_s_ = last_.time_s;
    return last_;
  }
  const LogPlayer::Step& s = steps[step_++];
  if (s.sensors.want_stereo != want_stereo || s.sensors.dt_s != dt_s) ++comparison_.requests_differing;
  SensorFrame f = s.sensors.frame;
  if (f.stereo) {
    if (want_stereo) {
      f.stereo->left = decodeGrey(s.left_png, f.stereo->geometry, f.time_s);
      f.stereo->right = decodeGrey(s.right_png, f.stereo->geometry, f.time_s);
    } else {
      f.stereo.reset();
    }
  }
  time_s_ = f.time_s;
  // Goals the recording took up at the start of the next cycle are sent now, as they were then.
  const auto& goals = log_.goals();
  while (goal_ < goals.size() && goals[goal_].first <= f.time_s) control_.setGoal(goals[goal_++].second);
  if (step_ == steps.size()) control_.stop();  // the recording's last frame: its mission ended here
  last_ = f;
  last_.stereo.reset();
  return f;
}

}  // namespace stereonav::log
