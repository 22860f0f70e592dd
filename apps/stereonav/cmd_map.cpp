// stereonav map: one frame's local map and arc fan (the paper's Fig. 5-6), and the world grid.
#include <cmath>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "cli_flags.hpp"
#include "commands.hpp"
#include "stereonav/mission/sim_view.hpp"
#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/colormap.hpp"
#include "stereonav/io/frame_io.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/sim/top_view.hpp"
#include "stereonav/viz/map_view.hpp"

namespace stereonav::app {

using mission::SimView;
using mission::renderView;
using mission::requireFreeSpot;
using mission::viewFrom;
namespace {

struct MapArgs {
  std::string world, frame, pose, goal, out, scan = "-45,45";
  double pan_deg = 0, tilt_deg = 30;
  std::uint64_t seed = 1;
  perception::FramePipelineOptions pipeline;
};

std::vector<double> parseList(const std::string& text, const char* flag) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(v)) {
      throw Error(fmt::format("{} '{}': write angles in degrees separated by commas, e.g. -45,45", flag, text));
    }
    values.push_back(v);
  }
  return values;
}

void writeArcsCsv(const std::filesystem::path& path, const perception::FramePipeline& p) {
  std::string csv =
      "arc,diameter_m,curvature_per_m,omega_radps,length_m,feasible,reason,failed_x_m,failed_y_m,failed_at_m,"
      "end_x_m,end_y_m,end_goal_distance_m,chosen\n";
  const auto& arcs = p.planner().arcs();
  const auto& g = p.terrain().geometry;
  for (std::size_t a = 0; a < arcs.size(); ++a) {
    const planning::ArcVerdict& v = p.plan().verdicts[a];
    const std::string failed = v.failed_cell >= 0 ? fmt::format("{:.3f},{:.3f},{:.3f}", g.centre(v.failed_cell).x(),
                                                                 g.centre(v.failed_cell).y(), v.failed_at_m)
                                                   : std::string(",,");
    csv += fmt::format("{},{},{:.6f},{:.6f},{:.3f},{},{},{},{:.3f},{:.3f},{:.3f},{}\n", a,
                       std::isinf(arcs[a].diameter_m) ? std::string("inf") : fmt::format("{:.3f}", arcs[a].diameter_m),
                       arcs[a].curvature_per_m, arcs[a].omega_radps, arcs[a].length_m, v.feasible ? 1 : 0,
                       planning::toString(v.reason), failed, arcs[a].end.x_m, arcs[a].end.y_m, v.end_goal_distance_m,
                       static_cast<int>(a) == p.plan().chosen ? 1 : 0);
  }
  io::writeFileAtomically(path, csv);
}

std::string joinCounts(const std::map<std::string, int>& m) {
  std::string s;
  for (const auto& [k, n] : m) s += fmt::format("{}{} {}", s.empty() ? "" : ", ", n, k);
  return s.empty() ? std::string("none") : s;
}

/// The plan's arcs: how many are feasible, why the others are not, the chosen one.
void printArcs(const perception::FramePipeline& p) {
  std::map<std::string, int> reasons;
  int feasible = 0;
  for (const auto& v : p.plan().verdicts) {
    feasible += v.feasible;
    if (!v.feasible) ++reasons[std::string(planning::toString(v.reason))];
  }
  fmt::print("arcs: {} of {} feasible; rejected: {}\n", feasible, p.planner().arcs().size(), joinCounts(reasons));
  if (p.plan().chosen >= 0) {
    const planning::Arc& a = p.planner().arcs()[p.plan().chosen];
    fmt::print("chosen ({} rule): arc {} (diameter {}), v {:.2f} m/s, omega {:+.3f} rad/s, ends {:.2f} m from the goal\n",
               planning::toString(p.planner().options().rule), p.plan().chosen,
               std::isinf(a.diameter_m) ? std::string("straight") : fmt::format("{:.2f} m", a.diameter_m), p.plan().v_mps,
               p.plan().omega_radps, p.plan().verdicts[p.plan().chosen].end_goal_distance_m);
  } else {
    fmt::print("status: {} (the robot would stop and recover)\n", planning::toString(p.plan().status));
  }
}

void printSummary(const perception::FramePipeline& p) {
  const mapping::TerrainMap& m = p.terrain();
  std::map<std::string, int> causes;
  for (int c = 0; c < m.geometry.size(); ++c)
    if (m.cls[c] == mapping::CellClass::kObstacle) ++causes[std::string(mapping::toString(m.cause[c]))];
  fmt::print("local map {}x{} cells of {:.0f} cm: {} passable, {} obstacle ({}), {} masked, {} unknown\n", m.geometry.cols,
             m.geometry.rows, 100 * m.geometry.cell_m, m.countOf(mapping::CellClass::kPassable),
             m.countOf(mapping::CellClass::kObstacle), joinCounts(causes), m.countOf(mapping::CellClass::kBlocked),
             m.countOf(mapping::CellClass::kUnknown));
  printArcs(p);
  const auto& t = p.times();
  fmt::print("timing: match {:.2f} ms, grid {:.2f} ms, evaluate {:.2f} ms, plan {:.3f} ms\n", t.match_ms, t.grid_ms,
             t.evaluate_ms, t.plan_ms);
}

void runMap(const MapArgs& a) {
  if (a.world.empty() == a.frame.empty()) throw Error("map: give either --world W (simulator) or --frame DIR (a recorded frame)");
  perception::FramePipeline pipe(a.pipeline);
  const std::filesystem::path dir(a.out);
  ImageU8 left, right;
  RectifiedGeometry geometry;
  SimView view;
  Eigen::Vector2d goal;
  std::optional<sim::World> world;
  std::optional<sim::StereoRenderer> renderer;
  if (!a.frame.empty()) {
    const std::filesystem::path fdir(a.frame);
    const io::FrameInfo info = io::readFrameInfo(fdir / "frame.yaml");
    left = io::readGreyImage(fdir / "left.png");
    right = io::readGreyImage(fdir / "right.png");
    if (left.width() != info.geometry.width_px || left.height() != info.geometry.height_px || !sameSize(left, right)) {
      throw Error(fmt::format("--frame {}: left.png and right.png must both be {}x{} as frame.yaml says", a.frame,
                              info.geometry.width_px, info.geometry.height_px));
    }
    geometry = info.geometry;
    view = SimView{info.pose, info.pan_rad, info.tilt_rad};
    if (a.goal.empty()) throw Error("map --frame: give the goal with --goal x,y (world metres)");
    goal = parsePoint(a.goal, "--goal");
  } else {
    world = sim::loadWorld(a.world);
    const Pose2 where = a.pose.empty() ? world->start : parsePose(a.pose, "--pose");
    requireFreeSpot(*world, {where.x_m, where.y_m}, "--pose");
    goal = a.goal.empty() ? world->goal : parsePoint(a.goal, "--goal");
    renderer.emplace(*world, sim::StereoCameraModel{});
    view = viewFrom(*world, where, degToRad(a.pan_deg), degToRad(a.tilt_deg));
  }
  if (std::abs(view.pan_rad) > degToRad(170) || std::abs(view.tilt_rad) > degToRad(80)) {
    throw Error(fmt::format("--pan {} / --tilt {}: the head turns at most +-170 (pan) and +-80 (tilt) degrees",
                            radToDeg(view.pan_rad), radToDeg(view.tilt_rad)));
  }
  const std::vector<double> scan = world ? parseList(a.scan, "--scan") : std::vector<double>{};
  io::ensureDirectory(dir);

  // The world grid: the head's scan first (active sensing), then the frame itself.
  mapping::WorldGridOptions wo;
  if (world) {
    wo.x_min_m = world->x_min_m - 0.5, wo.y_min_m = world->y_min_m - 0.5;
    wo.x_max_m = world->x_max_m + 0.5, wo.y_max_m = world->y_max_m + 0.5;
  } else {
    wo.x_min_m = view.robot.x_m - 6, wo.y_min_m = view.robot.y_m - 6;
    wo.x_max_m = view.robot.x_m + 6, wo.y_max_m = view.robot.y_m + 6;
  }
  mapping::WorldGrid world_grid(wo);
  const Eigen::Vector2d goal_level = PlanarFrame(view.robot.planar()).toLocal(goal);
  sim::RenderedStereo rendered;
  for (double pan_deg : scan) {
    SimView v = view;
    v.pan_rad = degToRad(pan_deg);
    renderView(*renderer, v, a.seed + 1000, rendered);
    pipe.process(rendered.left, rendered.right, rendered.geometry, v.level(), goal_level);
    world_grid.integrate(pipe.terrain(), view.robot.planar(), v.level().camera_level_m);
  }
  ImageRgb8 colour;
  if (world) {
    renderView(*renderer, view, a.seed, rendered);
    left = rendered.left;
    right = rendered.right;
    geometry = rendered.geometry;
  }
  if (!world) pipe.process(left, right, geometry, view.level(), goal_level);  // a first run allocates; time the second
  pipe.process(left, right, geometry, view.level(), goal_level);
  world_grid.integrate(pipe.terrain(), view.robot.planar(), view.level().camera_level_m);

  viz::LocalMapPicture pic{&pipe.planner(), &pipe.plan(), goal_level, 16};
  io::writePng(dir / "local_map.png", viz::drawLocalMap(pipe.terrain(), pic));
  viz::WorldPicture wp;
  if (world) {
    const sim::TopView top = sim::drawTopView(*world, 60.0);
    wp.base = top.image.clone();
    wp.px_per_m = top.px_per_m;
    wp.x0_m = top.x0_m;
    wp.y0_m = top.y0_m;
  }
  wp = viz::drawWorldGrid(world_grid, wp);
  viz::drawMarker(wp, {view.robot.x_m, view.robot.y_m}, {255, 160, 40}, 14);
  viz::drawMarker(wp, goal, {255, 0, 255}, 14);
  io::writePng(dir / "world_map.png", wp.base);
  io::writePng(dir / "left.png", left);
  io::writeColourisedPng(dir / "disparity.png", pipe.disparity(), io::ColourScale{0.0f, static_cast<float>(a.pipeline.matcher.num_disparities), "disparity px"});
  writeArcsCsv(dir / "arcs.csv", pipe);

  fmt::print("robot at ({:.2f}, {:.2f}, yaw {:.0f} deg), head pan {:.0f} deg tilt {:.0f} deg; goal ({:.2f}, {:.2f}) = "
             "{:.2f} m ahead, {:.2f} m left\n",
             view.robot.x_m, view.robot.y_m, radToDeg(view.robot.yaw_rad), radToDeg(view.pan_rad), radToDeg(view.tilt_rad),
             goal.x(), goal.y(), goal_level.x(), goal_level.y());
  printSummary(pipe);
  // What the mission plans on: the remembered window around the robot (the scan and this frame fused),
  // the mask and the frontiers re-applied. The single frame above has unseen space at its view's edges.
  mapping::TerrainMap window;
  mapping::plannableWindow(world_grid, view.robot.planar(), pipe.terrain().geometry, view.level(), a.pipeline.obstacles,
                           sim::RobotGeometry{}.body_width_m / 2, window);
  pipe.planOn(window, goal_level);  // replaces the frame's plan, which `pic` points at: it now draws the window's
  io::writePng(dir / "window_map.png", viz::drawLocalMap(window, pic));
  fmt::print("remembered window ({} frame{} fused, as the mission plans): ", scan.size() + 1, scan.empty() ? "" : "s");
  printArcs(pipe);
  fmt::print("wrote {}/{{local_map.png,window_map.png,world_map.png,left.png,disparity.png,arcs.csv}}\n", a.out);
}

}  // namespace

void registerMap(CLI::App& app) {
  auto a = std::make_shared<MapArgs>();
  CLI::App* cmd = app.add_subcommand("map", "one frame's local map and arc fan (the paper's Fig. 5-6), and the world grid");
  cmd->add_option("--world", a->world, "simulate: built-in world or world file");
  cmd->add_option("--frame", a->frame, "or map a recorded frame: DIR with left.png, right.png, frame.yaml");
  cmd->add_option("--pose", a->pose, "robot pose x,y,yaw_deg in the world (default: its start)");
  cmd->add_option("--goal", a->goal, "goal x,y in world metres (default: the world's goal)");
  cmd->add_option("--pan", a->pan_deg, "head pan [deg], > 0 to the left")->capture_default_str();
  cmd->add_option("--tilt", a->tilt_deg, "head tilt [deg], > 0 looking down")->capture_default_str();
  cmd->add_option("--scan", a->scan, "extra head pans [deg] fused into the world grid first")->capture_default_str();
  cmd->add_option("--seed", a->seed, "sensor noise seed")->capture_default_str();
  cmd->add_option("--out", a->out, "output directory")->required();
  addPipelineFlags(*cmd, a->pipeline);
  cmd->callback([a] { runMap(*a); });
}

}  // namespace stereonav::app
