// stereonav sim render | show | board: the simulator's views of a world, and the board emulator.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <sstream>

#include <fmt/format.h>

#include "cli_flags.hpp"
#include "commands.hpp"
#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/colormap.hpp"
#include "stereonav/io/frame_io.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/io/json.hpp"
#include "stereonav/io/pfm.hpp"
#include "stereonav/robot/board_emulator.hpp"
#include "stereonav/sim/stereo_renderer.hpp"
#include "stereonav/sim/top_view.hpp"

namespace stereonav::app {
namespace {

struct RenderArgs {
  std::string world = "room", pose, out;
  double pan_deg = 0, tilt_deg = 10;
  std::uint64_t seed = 1;
};

void runRender(const RenderArgs& a) {
  const sim::World world = sim::loadWorld(a.world);
  const Pose2 pose = a.pose.empty() ? world.start : parsePose(a.pose, "--pose");
  if (!world.inside(pose.x_m, pose.y_m)) {
    throw Error(fmt::format("--pose ({}, {}) lies outside world '{}' ([{}, {}] x [{}, {}])", pose.x_m, pose.y_m,
                            world.name, world.x_min_m, world.x_max_m, world.y_min_m, world.y_max_m));
  }
  if (std::abs(a.pan_deg) > 170 || std::abs(a.tilt_deg) > 80) {
    throw Error(fmt::format("--pan {} / --tilt {}: the head turns at most +-170 (pan) and +-80 (tilt) degrees",
                            a.pan_deg, a.tilt_deg));
  }
  const geometry::CameraMount mount;
  const Pose3 robot = sim::poseOnTerrain(world, sim::RobotGeometry{}, pose);
  const geometry::Transform cam =
      geometry::robotToWorld(robot) * geometry::cameraToRobot(mount, degToRad(a.pan_deg), degToRad(a.tilt_deg));
  const sim::StereoRenderer renderer(world, sim::StereoCameraModel{}, sim::RenderOptions{.colour = true});
  const sim::RenderedStereo r = renderer.render(cam, a.seed);

  const std::filesystem::path dir(a.out);
  io::ensureDirectory(dir);
  io::writePng(dir / "left.png", r.left);
  io::writePng(dir / "right.png", r.right);
  io::writePng(dir / "left_colour.png", r.left_colour);
  io::writePfm(dir / "disp_gt.pfm", r.disparity);
  io::writePfm(dir / "depth_gt.pfm", r.depth);
  io::writeColourisedPng(dir / "disp_gt.png", r.disparity, io::ColourScale{0.0f, 64.0f, "disparity px"});
  io::writeFrameInfo(dir / "frame.yaml", io::FrameInfo{r.geometry, degToRad(a.pan_deg), degToRad(a.tilt_deg), robot});
  fmt::print("rendered world '{}' from ({:.2f}, {:.2f}, yaw {:.0f} deg), pan {} deg, tilt {} deg: "
             "{}x{}, baseline {} m, focal {:.1f} px\n",
             world.name, pose.x_m, pose.y_m, radToDeg(pose.yaw_rad), a.pan_deg, a.tilt_deg, r.geometry.width_px,
             r.geometry.height_px, r.geometry.baseline_m, r.geometry.focal_px);
  fmt::print("wrote {}/{{left.png,right.png,left_colour.png,disp_gt.pfm,depth_gt.pfm,disp_gt.png,frame.yaml}}\n", a.out);
}

struct ShowArgs {
  std::string world = "room", out = "world.png";
};

void runShow(const ShowArgs& a) {
  const sim::World world = sim::loadWorld(a.world);
  const std::filesystem::path out(a.out);
  if (!out.parent_path().empty()) io::ensureDirectory(out.parent_path());
  io::writePng(out, sim::drawTopView(world).image);
  fmt::print("world '{}' ({}): {:.1f} x {:.1f} m, {} objects; wrote {}\n", world.name, world.source,
             world.x_max_m - world.x_min_m, world.y_max_m - world.y_min_m, world.objects.size(), a.out);
}

struct BoardArgs {
  std::string world = "room", camera_socket, truth;
  std::uint64_t seed = 1;
  robot::BoardEmulatorOptions options;
};

std::atomic<bool> g_board_stop{false};
extern "C" void onBoardSignal(int) { g_board_stop = true; }

void runBoard(BoardArgs a) {
  const sim::World world = sim::loadWorld(a.world);
  if (a.camera_socket.empty()) a.camera_socket = fmt::format("/tmp/stereonav-board-{}.sock", ::getpid());
  a.options.camera_socket = a.camera_socket;
  a.options.noise_seed = a.seed;
  sim::SimulationOptions so;
  so.seed = a.seed;
  robot::BoardEmulator board(world, so, a.options);
  ::signal(SIGINT, onBoardSignal);
  ::signal(SIGTERM, onBoardSignal);
  fmt::print("board emulator: world '{}', seed {}, line noise {:.1f} %, {}x the wall clock's pace\n", world.name, a.seed,
             100 * a.options.line_noise, a.options.speed);
  fmt::print("serial: {}\ncamera: {}\n", board.devicePath(), board.cameraSocket());
  fmt::print("drive it: stereonav run --robot serial:{} --camera sim:{} --world {}\n(Ctrl-C ends the emulator)\n",
             board.devicePath(), board.cameraSocket(), a.world);
  std::fflush(stdout);
  board.run(g_board_stop);
  ::signal(SIGINT, SIG_DFL);
  ::signal(SIGTERM, SIG_DFL);
  const sim::SimRobot& r = board.simulator().robot();
  const robot::EmulatorCounters& c = board.counters();
  const Pose3& p = r.truePose();
  const std::string collision = r.collision() ? r.collision()->what : "";
  fmt::print("board emulator: {} lines sent ({} garbled, {} unread by the host), {} host lines ({} bad), {} watchdog "
             "stops, {} stereo pairs\n",
             c.lines_sent, c.garbled, c.unsent, c.host_lines, c.host_bad, c.watchdog_stops, c.pairs);
  fmt::print("truth: ({:.3f}, {:.3f}) yaw {:.1f} deg after {:.2f} m in {:.1f} s; {}\n", p.x_m, p.y_m,
             radToDeg(p.yaw_rad), r.distanceTravelled(), r.time(),
             collision.empty() ? "no collision" : "collided with " + collision);
  if (!a.truth.empty()) {
    io::writeFileAtomically(
        a.truth, fmt::format("{{\n  \"x_m\": {},\n  \"y_m\": {},\n  \"yaw_rad\": {},\n  \"distance_m\": {},\n"
                             "  \"time_s\": {},\n  \"collision\": {},\n  \"lines_sent\": {},\n  \"garbled\": {},\n"
                             "  \"watchdog_stops\": {},\n  \"pairs\": {}\n}}\n",
                             p.x_m, p.y_m, p.yaw_rad, r.distanceTravelled(), r.time(), io::jsonString(collision),
                             c.lines_sent, c.garbled, c.watchdog_stops, c.pairs));
  }
}

}  // namespace

void registerSim(CLI::App& app) {
  CLI::App* sim = app.add_subcommand("sim", "the simulator: a 3D world seen by the robot's stereo camera");
  sim->require_subcommand(1);
  std::string worlds;
  for (const auto& n : sim::builtinWorldNames()) worlds += (worlds.empty() ? "" : ", ") + n;

  auto r = std::make_shared<RenderArgs>();
  CLI::App* render = sim->add_subcommand("render", "render the stereo pair and its ground truth from a pose");
  render->add_option("--world", r->world, "built-in world (" + worlds + ") or a world file")->capture_default_str();
  render->add_option("--pose", r->pose, "robot pose x,y,yaw_deg (default: the world's start)");
  render->add_option("--pan", r->pan_deg, "head pan [deg], > 0 to the left")->capture_default_str();
  render->add_option("--tilt", r->tilt_deg, "head tilt [deg], > 0 looking down")->capture_default_str();
  render->add_option("--seed", r->seed, "sensor noise seed")->capture_default_str();
  render->add_option("--out", r->out, "output directory")->required();
  render->callback([r] { runRender(*r); });

  auto s = std::make_shared<ShowArgs>();
  CLI::App* show = sim->add_subcommand("show", "a top view of a world, to check what a world file says");
  show->add_option("--world", s->world, "built-in world (" + worlds + ") or a world file")->capture_default_str();
  show->add_option("--out", s->out, "PNG to write")->capture_default_str();
  show->callback([s] { runShow(*s); });

  auto b = std::make_shared<BoardArgs>();
  CLI::App* board = sim->add_subcommand(
      "board", "the sensor/motor board emulated: the simulator behind a pseudo-terminal, speaking docs/protocol.md, "
               "its stereo pairs on a Unix socket");
  board->add_option("--world", b->world, "built-in world (" + worlds + ") or a world file")->capture_default_str();
  board->add_option("--seed", b->seed, "simulation seed (sensor noise, slip; also the line noise's)")->capture_default_str();
  board->add_option("--noise", b->options.line_noise, "the share of board lines garbled on the way, e.g. 0.01")
      ->capture_default_str();
  board->add_option("--speed", b->options.speed, "board seconds per wall second")->capture_default_str();
  board->add_option("--watchdog-ms", b->options.watchdog_ms, "motors stop when no drive command came for this long")
      ->capture_default_str();
  board->add_option("--camera-socket", b->camera_socket, "the camera link's Unix socket (default /tmp/stereonav-board-PID.sock)");
  board->add_option("--truth", b->truth, "at the end, write the true pose, distance and collision here (JSON)");
  board->callback([b] { runBoard(*b); });

  registerSimDrive(*sim);
}

}  // namespace stereonav::app
