// stereonav sim render | show: the simulator's views of a world.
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
#include "stereonav/io/pfm.hpp"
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

  registerSimDrive(*sim);
}

}  // namespace stereonav::app
