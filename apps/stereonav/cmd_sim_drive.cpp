// stereonav sim drive --world W (--commands FILE | --square SIDE) --out DIR: scripted wheel commands
// through the simulated robot; the true and the sensed (dead-reckoned) trajectory and the sensor stream.
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "cli_flags.hpp"
#include "commands.hpp"
#include "stereonav/io/wheel_commands.hpp"
#include "stereonav/mission/setup.hpp"
#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/csv.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/positioning/dead_reckoning.hpp"
#include "stereonav/sim/robot.hpp"
#include "stereonav/sim/top_view.hpp"

namespace stereonav::app {

using io::WheelCommand;
using mission::nominalOdometry;
using io::readWheelCommands;
namespace {

struct DriveArgs {
  std::string world = "room", commands, out, direction = "ccw";
  double square_m = 0;
  std::uint64_t seed = 1;
  bool ideal = false;
  sim::RobotErrors errors = sim::RobotErrors::realistic();
};

/// UMBmark's square: four legs of `side` at 0.25 m/s, each followed by a 90 degree turn in place.
std::vector<WheelCommand> square(double side, bool ccw, double wheel_base) {
  std::vector<WheelCommand> out;
  const double v = 0.25, turn_v = 0.1, turn_t = wheel_base * std::numbers::pi / 4 / turn_v;
  for (int i = 0; i < 4; ++i) {
    out.push_back({side / v, v, v});
    out.push_back({0.5, 0, 0});
    out.push_back({turn_t, ccw ? -turn_v : turn_v, ccw ? turn_v : -turn_v});
    out.push_back({0.5, 0, 0});
  }
  return out;
}

void runDrive(const DriveArgs& a) {
  const sim::World world = sim::loadWorld(a.world);
  const sim::RobotGeometry geo;
  if (a.direction != "ccw" && a.direction != "cw") throw Error(fmt::format("--direction '{}': use ccw or cw", a.direction));
  if (a.commands.empty() == (a.square_m <= 0)) throw Error("give either --commands FILE or --square SIDE (metres > 0)");
  const auto commands = a.commands.empty() ? square(a.square_m, a.direction == "ccw", geo.wheel_base_m) : readWheelCommands(a.commands, "--commands");
  a.errors.validate();
  sim::SimRobot robot(world, geo, a.ideal ? sim::RobotErrors{} : a.errors, a.seed);
  positioning::DeadReckoning dr(nominalOdometry(geo), world.start);
  dr.update(robot.readEncoders());

  io::CsvWriter traj({"t", "dist", "true_x", "true_y", "true_z", "true_yaw", "true_pitch", "true_roll", "dr_x", "dr_y",
                      "dr_yaw"});
  io::CsvWriter sensors({"t", "left_ticks", "right_ticks", "compass_yaw", "compass_pitch", "compass_roll", "field_x",
                         "field_y", "field_z", "pan", "tilt"});
  std::vector<Eigen::Vector2d> true_track, dr_track;
  const double dt = 0.01;  // 100 Hz physics and encoders; the compass at 20 Hz
  int tick = 0;
  for (const WheelCommand& c : commands) {
    const int steps = static_cast<int>(std::lround(c.duration_s / dt));
    for (int i = 0; i < steps; ++i, ++tick) {
      robot.step(dt, c.left_mps, c.right_mps);
      const EncoderReading enc = robot.readEncoders();
      dr.update(enc, -robot.truePose().pitch_rad);
      const Pose3& p = robot.truePose();
      std::vector<std::optional<double>> row{robot.time(), static_cast<double>(enc.left_ticks),
                                             static_cast<double>(enc.right_ticks)};
      if (tick % 5 == 0) {
        const CompassReading cr = robot.readCompass();
        row.insert(row.end(), {cr.yaw_rad, cr.pitch_rad, cr.roll_rad, cr.field_body.x(), cr.field_body.y(), cr.field_body.z()});
      } else {
        row.insert(row.end(), 6, std::nullopt);
      }
      row.insert(row.end(), {robot.pan(), robot.tilt()});
      sensors.addRow(row);
      if (tick % 10 == 0) {
        traj.addRow({robot.time(), robot.distanceTravelled(), p.x_m, p.y_m, p.z_m, p.yaw_rad, p.pitch_rad, p.roll_rad,
                     dr.pose().x_m, dr.pose().y_m, dr.pose().yaw_rad});
        true_track.emplace_back(p.x_m, p.y_m);
        dr_track.emplace_back(dr.pose().x_m, dr.pose().y_m);
      }
    }
  }

  const std::filesystem::path dir(a.out);
  io::ensureDirectory(dir);
  traj.save(dir / "trajectory.csv");
  sensors.save(dir / "sensors.csv");
  sim::TopView view = sim::drawTopView(world);
  const auto polyline = [&](const std::vector<Eigen::Vector2d>& track, cv::Scalar colour) {
    std::vector<cv::Point> pts;
    for (const auto& p : track) pts.push_back(view.toPixel(p.x(), p.y()));
    cv::polylines(view.image, pts, false, colour, 2, cv::LINE_AA);
  };
  polyline(true_track, cv::Scalar(200, 60, 0));
  polyline(dr_track, cv::Scalar(0, 0, 220));
  cv::putText(view.image, "blue: true track   red: dead reckoning (eq. 2-5)", cv::Point(10, 18),
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  io::writePng(dir / "track.png", view.image);

  const Pose3& p = robot.truePose();
  fmt::print("drove {} commands in '{}' for {:.1f} s: {:.2f} m; true end ({:.3f}, {:.3f}, {:.1f} deg), "
             "dead reckoning ({:.3f}, {:.3f}, {:.1f} deg): error {:.3f} m\n",
             commands.size(), world.name, robot.time(), robot.distanceTravelled(), p.x_m, p.y_m, radToDeg(p.yaw_rad),
             dr.pose().x_m, dr.pose().y_m, radToDeg(dr.pose().yaw_rad),
             std::hypot(p.x_m - dr.pose().x_m, p.y_m - dr.pose().y_m));
  if (robot.collision()) {
    fmt::print("collision at t = {:.2f} s, ({:.2f}, {:.2f}): {}\n", robot.collision()->time_s,
               robot.collision()->where.x(), robot.collision()->where.y(), robot.collision()->what);
  }
  fmt::print("wrote {}/{{trajectory.csv,sensors.csv,track.png}}\n", a.out);
}

}  // namespace

void registerSimDrive(CLI::App& sim) {
  auto a = std::make_shared<DriveArgs>();
  CLI::App* cmd = sim.add_subcommand("drive", "drive scripted wheel commands; true and sensed trajectory, sensor stream");
  cmd->add_option("--world", a->world, "built-in world or world file")->capture_default_str();
  cmd->add_option("--commands", a->commands, "CSV of duration_s,left_mps,right_mps rows");
  cmd->add_option("--square", a->square_m, "drive UMBmark's square of this side [m] instead");
  cmd->add_option("--direction", a->direction, "the square's direction: ccw or cw")->capture_default_str();
  cmd->add_option("--seed", a->seed, "noise seed")->capture_default_str();
  cmd->add_flag("--ideal", a->ideal, "perfect wheels and sensors (no Ed/Eb, slip, noise)");
  addRobotErrorFlags(*cmd, a->errors);
  cmd->add_option("--out", a->out, "output directory")->required();
  cmd->callback([a] { runDrive(*a); });
}

}  // namespace stereonav::app
