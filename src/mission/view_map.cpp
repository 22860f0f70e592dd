#include "stereonav/mission/view_map.hpp"

#include <cmath>
#include <utility>

#include <fmt/format.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/colormap.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/sim/robot.hpp"
#include "stereonav/sim/top_view.hpp"
#include "stereonav/viz/map_view.hpp"

namespace stereonav::mission {

std::string arcsCsv(const planning::ArcPlanner& planner, const planning::Plan& plan, const mapping::GridGeometry& g) {
  std::string csv =
      "arc,diameter_m,curvature_per_m,omega_radps,length_m,feasible,reason,failed_x_m,failed_y_m,failed_at_m,"
      "end_x_m,end_y_m,end_goal_distance_m,chosen\n";
  const auto& arcs = planner.arcs();
  for (std::size_t a = 0; a < arcs.size(); ++a) {
    const planning::ArcVerdict& v = plan.verdicts[a];
    const std::string failed = v.failed_cell >= 0 ? fmt::format("{:.3f},{:.3f},{:.3f}", g.centre(v.failed_cell).x(),
                                                                 g.centre(v.failed_cell).y(), v.failed_at_m)
                                                   : std::string(",,");
    csv += fmt::format("{},{},{:.6f},{:.6f},{:.3f},{},{},{},{:.3f},{:.3f},{:.3f},{}\n", a,
                       std::isinf(arcs[a].diameter_m) ? std::string("inf") : fmt::format("{:.3f}", arcs[a].diameter_m),
                       arcs[a].curvature_per_m, arcs[a].omega_radps, arcs[a].length_m, v.feasible ? 1 : 0,
                       planning::toString(v.reason), failed, arcs[a].end.x_m, arcs[a].end.y_m, v.end_goal_distance_m,
                       static_cast<int>(a) == plan.chosen ? 1 : 0);
  }
  return csv;
}

ViewMap mapView(const ViewMapInput& in, const perception::FramePipelineOptions& options) {
  const SimView& view = in.view;
  if (std::abs(view.pan_rad) > degToRad(170) || std::abs(view.tilt_rad) > degToRad(80)) {
    throw Error(fmt::format("--pan {} / --tilt {}: the head turns at most +-170 (pan) and +-80 (tilt) degrees",
                            radToDeg(view.pan_rad), radToDeg(view.tilt_rad)));
  }
  ViewMap out;
  out.pipeline = std::make_unique<perception::FramePipeline>(options);
  perception::FramePipeline& pipe = *out.pipeline;
  // The world grid: the head's scan first (active sensing), then the frame itself.
  mapping::WorldGridOptions wo;
  wo.body_bands = options.requiredBodyBands();
  if (in.world) {
    wo.x_min_m = in.world->x_min_m - 0.5, wo.y_min_m = in.world->y_min_m - 0.5;
    wo.x_max_m = in.world->x_max_m + 0.5, wo.y_max_m = in.world->y_max_m + 0.5;
  } else {
    wo.x_min_m = view.robot.x_m - 6, wo.y_min_m = view.robot.y_m - 6;
    wo.x_max_m = view.robot.x_m + 6, wo.y_max_m = view.robot.y_m + 6;
  }
  out.world_grid.emplace(wo);
  mapping::WorldGrid& world_grid = *out.world_grid;
  out.goal_level = PlanarFrame(view.robot.planar()).toLocal(in.goal_m);
  const Eigen::Vector2d& goal_level = out.goal_level;
  ImageU8 left = in.left, right = in.right;
  RectifiedGeometry geometry = in.geometry;
  if (in.world) {
    const sim::StereoRenderer renderer(*in.world, sim::StereoCameraModel{});
    sim::RenderedStereo rendered;
    std::vector<std::pair<double, double>> views;  // pan, tilt [rad]
    const bool look_up = in.scan_look_up_tilt_rad && options.require_clearance;
    for (double pan_deg : in.scan_pan_deg) {
      views.emplace_back(degToRad(pan_deg), view.tilt_rad);
      if (look_up) views.emplace_back(degToRad(pan_deg), *in.scan_look_up_tilt_rad);
    }
    if (look_up) views.emplace_back(view.pan_rad, *in.scan_look_up_tilt_rad);  // and the view's own way
    for (const auto& [pan_rad, tilt_rad] : views) {
      SimView v = view;
      v.pan_rad = pan_rad;
      v.tilt_rad = tilt_rad;
      renderView(renderer, v, in.seed + 1000, rendered);
      pipe.process(rendered.left, rendered.right, rendered.geometry, v.level(), goal_level);
      world_grid.integrate(pipe.terrain(), view.robot.planar(), v.level().camera_level_m);
      ++out.frames_fused;
    }
    renderView(renderer, view, in.seed, rendered);
    left = rendered.left;
    right = rendered.right;
    geometry = rendered.geometry;
  }
  if (!in.world) pipe.process(left, right, geometry, view.level(), goal_level);  // a first run allocates; time the second
  pipe.process(left, right, geometry, view.level(), goal_level);
  world_grid.integrate(pipe.terrain(), view.robot.planar(), view.level().camera_level_m);
  world_grid.markFootprintFree(view.robot.planar(), sim::RobotGeometry{}.body_width_m / 2);  // as the mission does
  out.frame_plan = pipe.plan();
  out.left = left;
  // What the mission plans on: the remembered window around the robot (the scan and this frame fused),
  // the mask and the frontiers re-applied. The single frame has unseen space at its view's edges.
  mapping::plannableWindow(world_grid, view.robot.planar(), pipe.terrain().geometry, view.level(), options.obstacles,
                           sim::RobotGeometry{}.body_width_m / 2, out.window);
  out.window_plan = pipe.planner().plan(out.window, goal_level);
  return out;
}

void writeViewMap(const std::filesystem::path& dir, const ViewMap& m, const ViewMapInput& in) {
  const perception::FramePipeline& pipe = *m.pipeline;
  io::ensureDirectory(dir);
  viz::LocalMapPicture frame_pic{&pipe.planner(), &m.frame_plan, m.goal_level, 16};
  io::writePng(dir / "local_map.png", viz::drawLocalMap(pipe.terrain(), frame_pic));
  viz::WorldPicture wp;
  if (in.world) {
    const sim::TopView top = sim::drawTopView(*in.world, 60.0);
    wp.base = top.image.clone();
    wp.px_per_m = top.px_per_m;
    wp.x0_m = top.x0_m;
    wp.y0_m = top.y0_m;
  }
  viz::WorldPicture clearance = wp;
  clearance.base = wp.base.clone();
  wp = viz::drawWorldGrid(*m.world_grid, wp);
  clearance = viz::drawWorldClearance(*m.world_grid, pipe.options().obstacles.overhang_limit_m, clearance);
  for (viz::WorldPicture* pic : {&wp, &clearance}) {
    viz::drawMarker(*pic, {in.view.robot.x_m, in.view.robot.y_m}, {255, 160, 40}, 14);
    viz::drawMarker(*pic, in.goal_m, {255, 0, 255}, 14);
  }
  io::writePng(dir / "world_map.png", wp.base);
  io::writePng(dir / "world_clearance.png", clearance.base);
  io::writePng(dir / "left.png", m.left);
  io::writeColourisedPng(dir / "disparity.png", pipe.disparity(),
                         io::ColourScale{0.0f, static_cast<float>(pipe.options().matcher.numDisparities()), "disparity px"});
  io::writeFileAtomically(dir / "arcs.csv", arcsCsv(pipe.planner(), m.frame_plan, pipe.terrain().geometry));
  viz::LocalMapPicture window_pic{&pipe.planner(), &m.window_plan, m.goal_level, 16};
  io::writePng(dir / "window_map.png", viz::drawLocalMap(m.window, window_pic));
}

}  // namespace stereonav::mission
