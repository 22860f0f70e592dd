// stereonav calibrate-odometry: UMBmark's bidirectional square in the simulator (or from recorded return
// errors): Ed, Eb, and the corrected wheel radii and wheel base.
#include <filesystem>
#include <sstream>

#include <fmt/format.h>

#include "cli_flags.hpp"
#include "commands.hpp"
#include "stereonav/io/wheel_commands.hpp"
#include "stereonav/mission/setup.hpp"
#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/positioning/dead_reckoning.hpp"
#include "stereonav/positioning/umbmark.hpp"
#include "stereonav/sim/robot.hpp"

namespace stereonav::app {

using io::forEachCsvRow;
using mission::nominalOdometry;
namespace {

struct OdoArgs {
  std::string world = "hall", recorded, write_config;
  double side_m = 3.0, ed = 1.004, eb = 1.01, slip = 0.002;
  int runs = 10;
  std::uint64_t seed = 1;
};

/// Drives a square by the robot's own odometry (what UMBmark prescribes) and returns the true return
/// error in the start frame.
Eigen::Vector2d driveSquare(const sim::World& world, const sim::RobotGeometry& geo, const sim::RobotErrors& err,
                            const positioning::OdometryGeometry& odometry, double side, bool ccw, std::uint64_t seed) {
  sim::SimRobot robot(world, geo, err, seed);
  positioning::DeadReckoning dr(odometry, world.start);
  dr.update(robot.readEncoders());
  const Pose3 start = robot.truePose();
  const double turn = ccw ? std::numbers::pi / 2 : -std::numbers::pi / 2;
  double target_yaw = world.start.yaw_rad;
  for (int leg = 0; leg < 4; ++leg) {
    const double x0 = dr.pose().x_m, y0 = dr.pose().y_m;
    while (std::hypot(dr.pose().x_m - x0, dr.pose().y_m - y0) < side && robot.time() < 600) {
      const double steer = std::clamp(2.0 * angleDifference(target_yaw, dr.pose().yaw_rad), -0.3, 0.3);
      robot.step(0.01, 0.25 - 0.5 * geo.wheel_base_m * steer, 0.25 + 0.5 * geo.wheel_base_m * steer);
      dr.update(robot.readEncoders());
    }
    target_yaw = wrapAngle(target_yaw + turn);
    while (std::abs(angleDifference(target_yaw, dr.pose().yaw_rad)) > degToRad(0.05) && robot.time() < 600) {
      const double w = std::clamp(3.0 * angleDifference(target_yaw, dr.pose().yaw_rad), -0.6, 0.6);
      const double v = 0.5 * geo.wheel_base_m * w;
      robot.step(0.01, -v, v);
      dr.update(robot.readEncoders());
    }
    for (int i = 0; i < 50; ++i) {
      robot.step(0.01, 0, 0);
      dr.update(robot.readEncoders());
    }
  }
  if (robot.collision()) {
    throw Error(fmt::format("the {} m UMBmark square hit '{}' in world '{}': choose --side or --world with room for it",
                            side, robot.collision()->what, world.name));
  }
  const Eigen::Vector2d d(robot.truePose().x_m - start.x_m, robot.truePose().y_m - start.y_m);
  const double c = std::cos(start.yaw_rad), s = std::sin(start.yaw_rad);
  return Eigen::Vector2d(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
}

void printResult(const OdoArgs& a, const std::vector<Eigen::Vector2d>& cw, const std::vector<Eigen::Vector2d>& ccw,
                 const positioning::UmbmarkResult& r);

/// --write-config FILE: the corrected odometry into a robot config (the file's other keys kept when
/// it exists, so that calibrating does not undo the estimator's settings).
void writeConfig(const std::string& path, const positioning::OdometryGeometry& corrected) {
  if (path.empty()) return;
  std::string text;
  if (std::filesystem::exists(path)) {
    text = config::withOdometry(config::readRobotConfigFile(path), path, corrected);  // a broken file is an error
  } else {
    config::RobotConfig c;
    c.odometry = corrected;
    text = config::robotConfigYaml(c, {"odometry"});
  }
  io::writeFileAtomically(path, text);
  fmt::print("wrote {} (odometry: the corrected wheel radii and wheel base)\n", path);
}

void runCalibrateOdometry(const OdoArgs& a) {
  if (a.runs < 1 || a.runs > 100) throw Error(fmt::format("--runs {}: must be in [1, 100]", a.runs));
  const sim::RobotGeometry geo;
  std::vector<Eigen::Vector2d> cw, ccw;
  if (!a.recorded.empty()) {
    forEachCsvRow(a.recorded, "--recorded", "direction", [&](const std::string& line, int n) {
      std::istringstream row(line);
      std::string dir;
      double x = 0, y = 0;
      if (!std::getline(row, dir, ',') || !(row >> x) || row.get() != ',' || !(row >> y) || (dir != "cw" && dir != "ccw")) {
        throw Error(fmt::format("--recorded '{}' line {}: expected direction,dx_m,dy_m with direction cw or ccw", a.recorded, n));
      }
      (dir == "cw" ? cw : ccw).emplace_back(x, y);
    });
  } else {
    const sim::World world = sim::loadWorld(a.world);
    sim::RobotErrors err;
    err.ed = a.ed;
    err.eb = a.eb;
    err.slip_sigma = a.slip;
    err.validate();
    // UMBmark's formulas are first order: Ed's curved legs leak into Eb's estimate. So, as in practice,
    // the test is repeated with the corrected odometry and the residual corrections compounded.
    positioning::OdometryGeometry odometry = nominalOdometry(geo);
    double ed = 1.0, eb = 1.0;
    for (int pass = 0; pass < 3; ++pass) {
      cw.clear();
      ccw.clear();
      for (int i = 0; i < a.runs; ++i) {
        cw.push_back(driveSquare(world, geo, err, odometry, a.side_m, false, a.seed + static_cast<std::uint64_t>(i)));
        ccw.push_back(driveSquare(world, geo, err, odometry, a.side_m, true, a.seed + 1000 + static_cast<std::uint64_t>(i)));
      }
      const positioning::UmbmarkResult step = positioning::computeUmbmark(a.side_m, odometry, cw, ccw);
      ed *= step.ed;
      eb *= step.eb;
      fmt::print("  pass {}: Ed {:.5f}, Eb {:.5f}\n", pass + 1, ed, eb);
      odometry = step.corrected;
    }
    positioning::UmbmarkResult r;
    r.ed = ed;
    r.eb = eb;
    r.corrected = odometry;
    printResult(a, cw, ccw, r);
    writeConfig(a.write_config, r.corrected);
    return;
  }
  positioning::UmbmarkResult r = positioning::computeUmbmark(a.side_m, nominalOdometry(geo), cw, ccw);
  printResult(a, cw, ccw, r);
  writeConfig(a.write_config, r.corrected);
}

void printResult(const OdoArgs& a, const std::vector<Eigen::Vector2d>& cw, const std::vector<Eigen::Vector2d>& ccw,
                 const positioning::UmbmarkResult& r) {
  fmt::print("UMBmark, {} m square, {} runs clockwise and {} counter-clockwise{}\n", a.side_m, cw.size(), ccw.size(),
             a.recorded.empty() ? fmt::format(" in the simulator (true Ed {}, Eb {})", a.ed, a.eb) : "");
  for (const auto& [name, v] : {std::pair{"cw", &cw}, std::pair{"ccw", &ccw}}) {
    Eigen::Vector2d m = Eigen::Vector2d::Zero();
    for (const auto& e : *v) m += e / static_cast<double>(v->size());
    fmt::print("  {:>3} return error centre: ({:+.4f}, {:+.4f}) m\n", name, m.x(), m.y());
  }
  fmt::print("  Ed = {:.5f}   Eb = {:.5f}\n", r.ed, r.eb);
  fmt::print("  corrected: left wheel radius {:.5f} m, right {:.5f} m, wheel base {:.5f} m\n", r.corrected.left_wheel_radius_m,
             r.corrected.right_wheel_radius_m, r.corrected.wheel_base_m);
}

}  // namespace

void registerCalibrateOdometry(CLI::App& app) {
  auto a = std::make_shared<OdoArgs>();
  CLI::App* cmd = app.add_subcommand("calibrate-odometry", "UMBmark: Ed, Eb and corrected wheel radii and wheel base");
  cmd->add_option("--world", a->world, "simulated world to drive the squares in")->capture_default_str();
  cmd->add_option("--side", a->side_m, "square side [m]")->capture_default_str();
  cmd->add_option("--runs", a->runs, "runs per direction")->capture_default_str();
  cmd->add_option("--ed", a->ed, "the simulated robot's true Ed")->capture_default_str();
  cmd->add_option("--eb", a->eb, "the simulated robot's true Eb")->capture_default_str();
  cmd->add_option("--slip", a->slip, "the simulated robot's random slip")->capture_default_str();
  cmd->add_option("--seed", a->seed, "noise seed")->capture_default_str();
  cmd->add_option("--recorded", a->recorded, "instead: a CSV of measured return errors, rows direction,dx_m,dy_m");
  cmd->add_option("--write-config", a->write_config,
                  "write the corrected odometry into this robot config (created, or updated keeping its other keys)");
  cmd->callback([a] { runCalibrateOdometry(*a); });
}

}  // namespace stereonav::app
