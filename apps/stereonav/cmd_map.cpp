// stereonav map: one frame's local map and arc fan (the paper's Fig. 5-6), and the world grid.
#include <cmath>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "cli_flags.hpp"
#include "commands.hpp"
#include "stereonav/mission/sim_view.hpp"
#include "stereonav/mission/view_map.hpp"
#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/frame_io.hpp"
#include "stereonav/io/image_io.hpp"

namespace stereonav::app {

using mission::SimView;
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

std::string joinCounts(const std::map<std::string, int>& m) {
  std::string s;
  for (const auto& [k, n] : m) s += fmt::format("{}{} {}", s.empty() ? "" : ", ", n, k);
  return s.empty() ? std::string("none") : s;
}

/// The plan's arcs: how many are feasible, why the others are not, the chosen one.
void printArcs(const planning::ArcPlanner& planner, const planning::Plan& plan) {
  std::map<std::string, int> reasons;
  int feasible = 0;
  for (const auto& v : plan.verdicts) {
    feasible += v.feasible;
    if (!v.feasible) ++reasons[std::string(planning::toString(v.reason))];
  }
  fmt::print("arcs: {} of {} feasible; rejected: {}\n", feasible, planner.arcs().size(), joinCounts(reasons));
  if (plan.chosen >= 0) {
    const planning::Arc& a = planner.arcs()[plan.chosen];
    fmt::print("chosen ({} rule): arc {} (diameter {}), v {:.2f} m/s, omega {:+.3f} rad/s, ends {:.2f} m from the goal\n",
               planning::toString(planner.options().rule), plan.chosen,
               std::isinf(a.diameter_m) ? std::string("straight") : fmt::format("{:.2f} m", a.diameter_m), plan.v_mps,
               plan.omega_radps, plan.verdicts[plan.chosen].end_goal_distance_m);
  } else {
    fmt::print("status: {} (the robot would stop and recover)\n", planning::toString(plan.status));
  }
}

void printSummary(const perception::FramePipeline& p, const planning::Plan& plan) {
  const mapping::TerrainMap& m = p.terrain();
  std::map<std::string, int> causes;
  for (int c = 0; c < m.geometry.size(); ++c)
    if (m.cls[c] == mapping::CellClass::kObstacle) ++causes[std::string(mapping::toString(m.cause[c]))];
  fmt::print("local map {}x{} cells of {:.0f} cm: {} passable, {} obstacle ({}), {} masked, {} unknown\n", m.geometry.cols,
             m.geometry.rows, 100 * m.geometry.cell_m, m.countOf(mapping::CellClass::kPassable),
             m.countOf(mapping::CellClass::kObstacle), joinCounts(causes), m.countOf(mapping::CellClass::kBlocked),
             m.countOf(mapping::CellClass::kUnknown));
  printArcs(p.planner(), plan);
  const auto& t = p.times();
  fmt::print("timing: match {:.2f} ms, grid {:.2f} ms, evaluate {:.2f} ms, plan {:.3f} ms\n", t.match_ms, t.grid_ms,
             t.evaluate_ms, t.plan_ms);
}

void runMap(const MapArgs& a) {
  if (a.world.empty() == a.frame.empty()) throw Error("map: give either --world W (simulator) or --frame DIR (a recorded frame)");
  mission::ViewMapInput in;
  std::optional<sim::World> world;
  if (!a.frame.empty()) {
    const std::filesystem::path fdir(a.frame);
    const io::FrameInfo info = io::readFrameInfo(fdir / "frame.yaml");
    in.left = io::readGreyImage(fdir / "left.png");
    in.right = io::readGreyImage(fdir / "right.png");
    if (in.left.width() != info.geometry.width_px || in.left.height() != info.geometry.height_px || !sameSize(in.left, in.right)) {
      throw Error(fmt::format("--frame {}: left.png and right.png must both be {}x{} as frame.yaml says", a.frame,
                              info.geometry.width_px, info.geometry.height_px));
    }
    in.geometry = info.geometry;
    in.view = SimView{info.pose, info.pan_rad, info.tilt_rad};
    if (a.goal.empty()) throw Error("map --frame: give the goal with --goal x,y (world metres)");
    in.goal_m = parsePoint(a.goal, "--goal");
  } else {
    world = sim::loadWorld(a.world);
    const Pose2 where = a.pose.empty() ? world->start : parsePose(a.pose, "--pose");
    requireFreeSpot(*world, {where.x_m, where.y_m}, "--pose");
    in.goal_m = a.goal.empty() ? world->goal : parsePoint(a.goal, "--goal");
    in.view = viewFrom(*world, where, degToRad(a.pan_deg), degToRad(a.tilt_deg));
    in.world = &*world;
    in.scan_pan_deg = parseList(a.scan, "--scan");
    in.seed = a.seed;
  }
  const mission::ViewMap m = mission::mapView(in, a.pipeline);  // checks the head's angles before DIR exists
  mission::writeViewMap(a.out, m, in);
  const SimView& view = in.view;
  fmt::print("robot at ({:.2f}, {:.2f}, yaw {:.0f} deg), head pan {:.0f} deg tilt {:.0f} deg; goal ({:.2f}, {:.2f}) = "
             "{:.2f} m ahead, {:.2f} m left\n",
             view.robot.x_m, view.robot.y_m, radToDeg(view.robot.yaw_rad), radToDeg(view.pan_rad), radToDeg(view.tilt_rad),
             in.goal_m.x(), in.goal_m.y(), m.goal_level.x(), m.goal_level.y());
  printSummary(*m.pipeline, m.frame_plan);
  fmt::print("remembered window ({} frame{} fused, as the mission plans): ", m.frames_fused, m.frames_fused > 1 ? "s" : "");
  printArcs(m.pipeline->planner(), m.window_plan);
  fmt::print("wrote {}/{{local_map.png,window_map.png,world_map.png,world_clearance.png,left.png,disparity.png,arcs.csv}}\n", a.out);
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
