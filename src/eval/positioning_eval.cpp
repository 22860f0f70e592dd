#include "stereonav/eval/positioning_eval.hpp"

#include <array>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/core/parallel.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/csv.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/io/json.hpp"
#include "stereonav/io/wheel_commands.hpp"
#include "stereonav/mission/setup.hpp"
#include "stereonav/positioning/compass_calibration.hpp"
#include "stereonav/sim/stereo_renderer.hpp"
#include "stereonav/sim/top_view.hpp"
#include "stereonav/vo/visual_odometry.hpp"

namespace stereonav::eval {
namespace {

using io::readWheelCommands;
using io::WheelCommand;
using mission::nominalOdometry;
using mission::robotConfig;
using positioning::EstimatorKind;
constexpr auto& kKinds = positioning::kEstimatorKinds;
constexpr std::size_t kPaperKinds = 4;  ///< dead reckoning, compass, complex, EKF; complex_vo and ekf_vo with --visual
constexpr std::array<std::string_view, kKinds.size()> kCsvPrefix = {"dr", "compass", "complex", "ekf", "complex_vo", "ekf_vo"};

/// A route: waypoints followed on the true pose (the eval measures positioning, not control), or
/// open-loop wheel commands from a file.
struct Route {
  std::vector<Eigen::Vector2d> waypoints;
  std::vector<WheelCommand> legs;
};

Route makeRoute(const std::string& route, const sim::World& world, double min_distance) {
  Route r;
  std::vector<WheelCommand>& legs = r.legs;
  if (route.starts_with("square:")) {
    double side = 0;
    try {
      side = std::stod(route.substr(7));
    } catch (const std::exception&) {
    }
    if (!(side > 0.2 && side < 50)) throw Error(fmt::format("--route '{}': write square:SIDE with SIDE in metres, e.g. square:4", route));
    // Counter-clockwise from the start, along the start heading first, repeated to min_distance.
    const Eigen::Vector2d s(world.start.x_m, world.start.y_m);
    const Eigen::Vector2d f(std::cos(world.start.yaw_rad), std::sin(world.start.yaw_rad)), l(-f.y(), f.x());
    const Eigen::Vector2d corners[4] = {s + side * f, s + side * f + side * l, s + side * l, s};
    for (const auto& c : corners)
      if (!world.inside(c.x(), c.y())) throw Error(fmt::format("--route {}: the square leaves world '{}'", route, world.name));
    const int loops = static_cast<int>(std::ceil(min_distance / (4 * side)));
    for (int i = 0; i < loops; ++i) r.waypoints.insert(r.waypoints.end(), std::begin(corners), std::end(corners));
    return r;
  }
  if (!std::filesystem::exists(route)) {
    throw Error(fmt::format("--route '{}': neither square:SIDE nor a readable commands file", route));
  }
  legs = readWheelCommands(route, "--route");
  return r;
}

/// Wheel speeds towards a waypoint from the true pose: turn in place when far off, else steer.
std::pair<double, double> towards(const Pose3& p, const Eigen::Vector2d& goal, double wheel_base) {
  const double bearing = std::atan2(goal.y() - p.y_m, goal.x() - p.x_m);
  const double err = angleDifference(bearing, p.yaw_rad);
  const double omega = std::clamp(2.0 * err, -0.9, 0.9);
  const double v = std::abs(err) > degToRad(12) ? 0.0 : 0.3;
  return {v - 0.5 * wheel_base * omega, v + 0.5 * wheel_base * omega};
}

/// The camera for complex_vo: frames rendered from the true pose, tracked by visual odometry, the
/// encoders' motion between frames (dead reckoning's) as its prior.
class CameraHeading {
 public:
  CameraHeading(const sim::World& world, double tilt_rad, std::uint64_t seed)
      : renderer_(world, sim::StereoCameraModel{}), mount_(geometry::cameraToRobot({}, 0.0, tilt_rad)), seed_(seed) {}
  std::optional<VisualHeadingReading> frame(const Pose3& truth, double time_s, const Pose2& dead_reckoning) {
    renderer_.render(geometry::robotToWorld(truth) * mount_, seed_ * 7919 + ++frames_, rendered_);
    const StereoFrame f{time_s, rendered_.left, rendered_.right, rendered_.geometry};
    const Pose2 moved = frames_ > 1 ? relativePose(last_dr_, dead_reckoning) : Pose2{};
    last_dr_ = dead_reckoning;
    const vo::VisualOdometryResult r = vo_.process(f, mount_, moved);
    ++(r.measured ? measured_ : unmeasured_);
    return r.measured ? std::optional(r.reading) : std::nullopt;
  }
  long long measured() const { return measured_; }
  long long unmeasured() const { return unmeasured_; }

 private:
  sim::StereoRenderer renderer_;
  geometry::Transform mount_;
  std::uint64_t seed_, frames_ = 0;
  sim::RenderedStereo rendered_;
  vo::VisualOdometry vo_;
  Pose2 last_dr_;
  long long measured_ = 0, unmeasured_ = 0;
};

struct RunResult {
  double distance_m = 0;
  std::array<double, kKinds.size()> final_error_m{}, mean_heading_deg{}, max_heading_deg{};
  std::array<std::vector<Eigen::Vector2d>, kKinds.size()> tracks;
  long long frames_measured = 0, frames_unmeasured = 0;
  long long compass_readings = 0, compass_withheld = 0;  ///< --oracle-iron-deg
  std::vector<Eigen::Vector2d> true_track;
  std::optional<sim::Collision> collision;
};

RunResult runOne(const sim::World& world, const Route& route, const PositioningEvalOptions& a, const config::RobotConfig& robot_config,
                 std::uint64_t seed, const std::filesystem::path& csv) {
  const sim::RobotErrors& errors = a.errors;
  const std::size_t kinds = a.visual ? kKinds.size() : kPaperKinds;
  const sim::RobotGeometry geo;
  sim::SimRobot robot(world, geo, errors, seed);
  const positioning::OdometryGeometry& odo = robot_config.odometry;
  // Compass calibration first: one turn in place at the start, the field's ellipse fitted (hard and
  // soft iron). The estimators then start from the known pose after the turn.
  std::vector<CompassReading> turn;
  const double turn_speed = 0.1, turn_time = geo.wheel_base_m * std::numbers::pi / turn_speed;
  for (int i = 0; i < static_cast<int>(turn_time / 0.01); ++i) {
    robot.step(0.01, -turn_speed, turn_speed);
    if (i % 5 == 0) turn.push_back(robot.readCompass());
  }
  for (int i = 0; i < 100; ++i) robot.step(0.01, 0, 0);
  const auto calibration = positioning::fitCompassCalibration(turn, world.magnetic_declination_rad);
  if (!calibration) throw Error(fmt::format("world '{}': the compass calibration turn at the start failed (iron too close?)", world.name));
  const Pose3 p0 = robot.truePose();
  const double turn_distance = robot.distanceTravelled();
  std::vector<std::unique_ptr<positioning::Estimator>> est;
  for (std::size_t i = 0; i < kinds; ++i) est.push_back(positioning::makeEstimator(kKinds[i], odo, p0.planar(), robot_config.complex, robot_config.ekf));
  for (auto& e : est) e->updateEncoders(robot.readEncoders());
  std::optional<CameraHeading> camera;
  if (a.visual) camera.emplace(world, degToRad(a.tilt_deg), seed);
  const int frame_every = std::max(1, static_cast<int>(std::lround(a.frame_interval_s / 0.01)));
  std::vector<std::string> header{"t", "dist", "true_x", "true_y", "true_yaw"};
  for (std::size_t k = 0; k < kinds; ++k)
    for (const char* axis : {"_x", "_y", "_yaw"}) header.push_back(std::string(kCsvPrefix[k]) + axis);
  io::CsvWriter out(header);
  RunResult res;
  std::array<double, kKinds.size()> heading_sum{};
  long long samples = 0;
  int tick = 0;
  const double dt = 0.01;
  std::size_t waypoint = 0, leg_index = 0;
  int leg_steps = 0;
  while (!robot.collision() && robot.time() < 3600.0) {
    double left = 0, right = 0;
    if (!route.waypoints.empty()) {
      if (waypoint >= route.waypoints.size()) break;
      const Pose3& p = robot.truePose();
      if ((route.waypoints[waypoint] - Eigen::Vector2d(p.x_m, p.y_m)).norm() < 0.05) {
        ++waypoint;
        continue;
      }
      std::tie(left, right) = towards(p, route.waypoints[waypoint], geo.wheel_base_m);
    } else {
      if (leg_index >= route.legs.size()) break;
      const WheelCommand& leg = route.legs[leg_index];
      left = leg.left_mps;
      right = leg.right_mps;
      if (++leg_steps >= static_cast<int>(std::lround(leg.duration_s / dt))) {
        ++leg_index;
        leg_steps = 0;
      }
    }
    {
      ++tick;
      robot.step(dt, left, right);
      const EncoderReading enc = robot.readEncoders();
      for (auto& e : est) e->updateEncoders(enc);
      if (tick % 5 == 0) {
        const CompassReading c = calibration->apply(robot.readCompass());
        const Pose3& at = robot.truePose();
        const bool withhold = a.oracle_iron_deg && std::abs(sim::ironHeadingErrorRad(world, at.x_m, at.y_m)) > degToRad(*a.oracle_iron_deg);
        ++res.compass_readings;
        res.compass_withheld += withhold;
        for (std::size_t k = 0; k < kinds; ++k)  // dead reckoning ignores it, compass alone is the baseline
          if (!withhold || kKinds[k] == EstimatorKind::kDeadReckoning || kKinds[k] == EstimatorKind::kCompass) est[k]->updateCompass(c);
      }
      if (camera && tick % frame_every == 0) {
        if (const auto seen = camera->frame(robot.truePose(), robot.time(), est[0]->pose().planar()))
          for (auto& e : est) e->updateVisual(*seen);
      }
      if (tick % 10 != 0) continue;
      const Pose3& t = robot.truePose();
      std::vector<std::optional<double>> row{robot.time(), robot.distanceTravelled() - turn_distance, t.x_m, t.y_m, t.yaw_rad};
      for (std::size_t k = 0; k < kinds; ++k) {
        const Pose3 p = est[k]->pose();
        row.insert(row.end(), {p.x_m, p.y_m, p.yaw_rad});
        const double he = std::abs(radToDeg(angleDifference(p.yaw_rad, t.yaw_rad)));
        heading_sum[k] += he;
        res.max_heading_deg[k] = std::max(res.max_heading_deg[k], he);
        res.tracks[k].emplace_back(p.x_m, p.y_m);
      }
      res.true_track.emplace_back(t.x_m, t.y_m);
      ++samples;
      out.addRow(row);
    }
  }
  out.save(csv);
  res.distance_m = robot.distanceTravelled() - turn_distance;
  res.collision = robot.collision();
  if (camera) {
    res.frames_measured = camera->measured();
    res.frames_unmeasured = camera->unmeasured();
  }
  const Pose3& t = robot.truePose();
  for (std::size_t k = 0; k < kinds; ++k) {
    const Pose3 p = est[k]->pose();
    res.final_error_m[k] = std::hypot(p.x_m - t.x_m, p.y_m - t.y_m);
    res.mean_heading_deg[k] = heading_sum[k] / static_cast<double>(std::max(1LL, samples));
  }
  return res;
}

}  // namespace

PositioningEvalSummary runPositioningEval(const PositioningEvalOptions& a, const std::filesystem::path& dir) {
  if (a.seeds < 1 || a.seeds > 1000) throw Error(fmt::format("--seeds {}: must be in [1, 1000]", a.seeds));
  a.errors.validate();
  const sim::RobotGeometry geo;
  const config::RobotConfig robot = robotConfig(a.config, {positioning::EstimatorKind::kComplex, nominalOdometry(geo), a.complex, {}, {}});
  const sim::World world = sim::loadWorld(a.world);
  const Route route = makeRoute(a.route, world, a.min_distance_m);
  io::ensureDirectory(dir);
  const std::size_t kinds = a.visual ? kKinds.size() : kPaperKinds;
  // The seeds run in parallel (each its own simulator); the results are summed in seed order.
  std::vector<RunResult> runs(static_cast<std::size_t>(a.seeds));
  const auto failures = runInParallel(runs.size(), resolveJobs(a.jobs), [&](std::size_t i) {
    const int s = a.first_seed + static_cast<int>(i);
    runs[i] = runOne(world, route, a, robot, static_cast<std::uint64_t>(s), dir / fmt::format("{}.csv", s));
  });
  for (const auto& f : failures)
    if (!f.empty()) throw Error(f);
  std::array<double, kKinds.size()> err{}, pct{}, pct_sq{}, mean_h{}, max_h{};
  double distance = 0;
  int collisions = 0;
  long long frames_measured = 0, frames_unmeasured = 0, compass_readings = 0, compass_withheld = 0;
  for (const RunResult& r : runs) {
    compass_readings += r.compass_readings;
    compass_withheld += r.compass_withheld;
    collisions += r.collision.has_value();
    distance += r.distance_m / a.seeds;
    frames_measured += r.frames_measured;
    frames_unmeasured += r.frames_unmeasured;
    for (std::size_t k = 0; k < kinds; ++k) {
      err[k] += r.final_error_m[k] / a.seeds;
      const double p = 100.0 * r.final_error_m[k] / r.distance_m;
      pct[k] += p / a.seeds;
      pct_sq[k] += p * p;
      mean_h[k] += r.mean_heading_deg[k] / a.seeds;
      max_h[k] = std::max(max_h[k], r.max_heading_deg[k]);
    }
  }
  const RunResult& first = runs.front();
  PositioningEvalSummary summary;
  summary.world = world.name;
  summary.mean_distance_m = distance;
  summary.collisions = collisions;
  summary.frames = frames_measured + frames_unmeasured;
  summary.frames_measured = frames_measured;
  summary.compass_readings = compass_readings;
  summary.compass_withheld = compass_withheld;
  // How much the mean % would move with another draw of seeds: its standard error (seeds are independent).
  std::array<double, kKinds.size()> pct_se{};
  for (std::size_t k = 0; k < kinds; ++k) {
    const double n = a.seeds, var = n > 1 ? std::max(0.0, (pct_sq[k] - n * pct[k] * pct[k]) / (n - 1)) : 0.0;
    pct_se[k] = std::sqrt(var / n);
  }
  std::string json = fmt::format("{{\n  \"world\": {},\n  \"route\": {},\n  \"config\": {},\n  \"seeds\": {},\n  \"mean_distance_m\": {:.3f},\n  \"collisions\": {},\n  \"estimators\": {{\n",
                                 io::jsonString(world.name), io::jsonString(a.route),
                                 io::jsonStringOrNull(a.config), a.seeds, distance, collisions);
  for (std::size_t k = 0; k < kinds; ++k) {
    summary.estimators.push_back(EstimatorErrors{kKinds[k], err[k], pct[k], pct_se[k], mean_h[k], max_h[k]});
    json += fmt::format("    \"{}\": {{\"final_error_m\": {:.4f}, \"error_pct_of_distance\": {:.4f}, \"error_pct_standard_error\": {:.4f}, "
                        "\"mean_heading_error_deg\": {:.3f}, \"max_heading_error_deg\": {:.2f}}}{}\n",
                        toString(kKinds[k]), err[k], pct[k], pct_se[k], mean_h[k], max_h[k], k + 1 < kinds ? "," : "");
  }
  json += "  }";
  if (a.visual) {
    json += fmt::format(",\n  \"visual\": {{\"frame_interval_s\": {}, \"tilt_deg\": {}, \"frames\": {}, \"frames_measured\": {}}}",
                        a.frame_interval_s, a.tilt_deg, frames_measured + frames_unmeasured, frames_measured);
  }
  if (a.oracle_iron_deg) {
    json += fmt::format(",\n  \"oracle\": {{\"iron_deg\": {}, \"compass_readings\": {}, \"withheld\": {}}}", *a.oracle_iron_deg,
                        compass_readings, compass_withheld);
  }
  json += "\n}\n";
  io::writeFileAtomically(dir / "summary.json", json);
  sim::TopView view = sim::drawTopView(world);
  const cv::Scalar colours[kKinds.size()] = {cv::Scalar(0, 0, 220), cv::Scalar(200, 0, 200), cv::Scalar(0, 160, 0),
                                             cv::Scalar(0, 140, 255), cv::Scalar(255, 255, 0), cv::Scalar(0, 230, 230)};
  const auto polyline = [&](const std::vector<Eigen::Vector2d>& track, cv::Scalar colour, int width) {
    std::vector<cv::Point> pts;
    for (const auto& p : track) pts.push_back(view.toPixel(p.x(), p.y()));
    cv::polylines(view.image, pts, false, colour, width, cv::LINE_AA);
  };
  for (std::size_t k = 0; k < kinds; ++k) polyline(first.tracks[k], colours[k], 1);
  polyline(first.true_track, cv::Scalar(200, 60, 0), 2);
  cv::putText(view.image, std::string("first seed: blue true, red dead reckoning, violet compass, green complex, orange EKF") +
                              (a.visual ? ", cyan complex_vo, yellow ekf_vo" : ""),
              cv::Point(10, 18), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  io::writePng(dir / "tracks.png", view.image);
  return summary;
}


}  // namespace stereonav::eval
