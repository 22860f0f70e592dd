// stereonav run: the whole system against the simulator, start to goal, with a report a person can read.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <regex>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "commands.hpp"
#include "map_setup.hpp"
#include "mission_runner.hpp"
#include "robot_setup.hpp"
#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/colormap.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/io/json.hpp"
#include "stereonav/sim/random_world.hpp"
#include "stereonav/sim/top_view.hpp"
#include "stereonav/viz/map_view.hpp"

namespace stereonav::app {
namespace {

struct RunArgs {
  std::string world = "room", goal, goal_pixel, out = "stereonav-run";
  std::uint64_t seed = 1;
  double goal_threshold_m = 0.2, time_limit_s = 600;
  std::string estimator = kMissionEstimator, config;
  positioning::ComplexOptions complex = behavior::missionComplexOptions();
};

std::pair<int, int> parsePixel(const std::string& text) {
  int u = 0, v = 0;
  char c = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &u, &c, &v, &extra) != 3 || c != ',') {
    throw Error(fmt::format("--goal-pixel '{}': write u,v in pixels of the left image, e.g. 320,300", text));
  }
  return {u, v};
}

std::string trajectoryCsv(const MissionOutcome& m) {
  std::string csv = "t,true_x,true_y,true_yaw,est_x,est_y,est_yaw,v_mps,omega_radps,layer\n";
  for (const TrackRow& r : m.track) {
    csv += fmt::format("{:.2f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.3f},{:.3f},{}\n", r.time_s, r.truth.x_m, r.truth.y_m,
                       r.truth.yaw_rad, r.estimate.x_m, r.estimate.y_m, r.estimate.yaw_rad, r.command.v_mps,
                       r.command.omega_radps, r.layer);
  }
  return csv;
}

std::string reportJson(const sim::World& w, const Eigen::Vector2d& goal, std::uint64_t seed, const behavior::MissionOptions& o,
                       const std::string& config, const MissionOutcome& m) {
  const auto& r = m.result;
  auto num = [](std::optional<double> v) { return v ? fmt::format("{:.4f}", *v) : std::string("null"); };
  return fmt::format(
      "{{\n  \"world\": {},\n  \"seed\": {},\n  \"estimator\": \"{}\",\n  \"config\": {},\n  \"goal\": [{:.4f}, {:.4f}],\n"
      "  \"success\": {},\n  \"status\": \"{}\",\n  \"reason\": {},\n  \"goal_error_m\": {:.4f},\n  \"est_error_m\": {:.4f},\n  \"collisions\": {},\n"
      "  \"path_length_m\": {:.4f},\n  \"shortest_path_m\": {},\n  \"spl\": {:.4f},\n  \"time_s\": {:.2f},\n  \"cycles\": {},\n"
      "  \"frames\": {},\n  \"recoveries\": {},\n  \"compass_calibrated\": {},\n  \"compass_used\": {},\n"
      "  \"compass_rejected\": {},\n  \"visual_used\": {},\n  \"visual_rejected\": {},\n  \"mean_cycle_ms\": {:.4f},\n"
      "  \"worst_cycle_ms\": {:.4f},\n  \"mean_frame_stages_ms\": {{\"match\": {:.4f}, \"grid\": {:.4f}, \"evaluate\": {:.4f}, "
      "\"fuse\": {:.4f}, \"plan\": {:.4f}}},\n  \"wall_s\": {:.3f}\n}}\n",
      io::jsonString(w.name), seed, positioning::toString(o.estimator), io::jsonStringOrNull(config),
      goal.x(), goal.y(), m.success() ? "true" : "false", behavior::toString(r.status), io::jsonString(r.reason), m.goal_error_m,
      m.est_error_m, m.collision ? 1 : 0, m.path_length_m, num(m.shortest_m), m.spl(), r.time_s, r.cycles, r.frames,
      r.recoveries, r.compass_calibrated ? "true" : "false", r.compass_used, r.compass_rejected, r.visual_used,
      r.visual_rejected, r.mean_cycle_ms, r.worst_cycle_ms, r.mean_frame.match_ms,
      r.mean_frame.grid_ms, r.mean_frame.evaluate_ms, r.mean_fuse_ms, r.mean_frame.plan_ms, m.wall_s);
}

std::string reportMarkdown(const sim::World& w, const Eigen::Vector2d& goal, std::uint64_t seed, const MissionOutcome& m,
                           const std::vector<std::string>& frames) {
  const auto& r = m.result;
  std::string md = fmt::format(
      "# stereonav run: world `{}`, seed {}\n\n"
      "| | |\n|---|---|\n| status | **{}**{} |\n| reason | {} |\n| goal | ({:.2f}, {:.2f}) |\n"
      "| goal error (true, at the stop) | {:.3f} m |\n| positioning error at the stop | {:.3f} m |\n| collisions | {} |\n"
      "| path driven / shortest | {:.2f} m / {} |\n| SPL | {:.3f} |\n| simulated time | {:.1f} s ({:.1f} s wall) |\n"
      "| cycles / frames / recoveries | {} / {} / {} |\n| cycle time, mean / worst | {:.2f} / {:.2f} ms |\n"
      "| per frame: match, grid, evaluate, fuse, plan | {:.2f}, {:.2f}, {:.2f}, {:.2f}, {:.3f} ms |\n\n"
      "![map: the world grid, true (blue) and estimated (orange) tracks](map.png)\n\n"
      "Frames (left image, disparity, the remembered local map with the arcs):\n\n",
      w.name, seed, behavior::toString(r.status), m.success() ? " (success)" : "", r.reason, goal.x(), goal.y(), m.goal_error_m,
      m.est_error_m, m.collision ? 1 : 0, m.path_length_m, m.shortest_m ? fmt::format("{:.2f} m", *m.shortest_m) : "none",
      m.spl(), r.time_s, m.wall_s, r.cycles, r.frames, r.recoveries, r.mean_cycle_ms, r.worst_cycle_ms, r.mean_frame.match_ms,
      r.mean_frame.grid_ms, r.mean_frame.evaluate_ms, r.mean_fuse_ms, r.mean_frame.plan_ms);
  for (std::size_t i = 0; i + 2 < frames.size(); i += 3) {
    md += fmt::format("<img src=\"{}\" width=\"30%\"> <img src=\"{}\" width=\"30%\"> <img src=\"{}\" width=\"25%\">\n\n",
                      frames[i], frames[i + 1], frames[i + 2]);
  }
  return md;
}

cv::Mat missionMap(const sim::World& w, const Eigen::Vector2d& goal, const MissionOutcome& m, const mapping::WorldGrid& grid) {
  const sim::TopView top = sim::drawTopView(w, 60.0);
  viz::WorldPicture pic{top.image.clone(), top.px_per_m, top.x0_m, top.y0_m};
  pic = viz::drawWorldGrid(grid, pic);
  std::vector<Eigen::Vector2d> truth, estimate;
  for (const TrackRow& r : m.track) {
    truth.emplace_back(r.truth.x_m, r.truth.y_m);
    estimate.emplace_back(r.estimate.x_m, r.estimate.y_m);
  }
  viz::drawTrack(pic, truth, {200, 60, 0}, 2);
  viz::drawTrack(pic, estimate, {0, 140, 255}, 1);
  viz::drawMarker(pic, goal, {255, 0, 255}, 16);
  if (m.collision) viz::drawMarker(pic, m.collision->where, {0, 0, 0}, 20);
  cv::putText(pic.base, "blue: true track, orange: estimated; cells: the robot's world grid", {10, 18},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  return pic.base;
}

/// A run into a directory a previous run wrote leaves only its own frames there: the files named as
/// this command names them (NNN_left.png, NNN_disparity.png, NNN_local_map.png); nothing else.
void removeStaleFrames(const std::filesystem::path& frames_dir) {
  static const std::regex kFrameName(R"(\d{3}_(left|disparity|local_map)\.png)");
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(frames_dir, ec)) {
    if (entry.is_regular_file(ec) && std::regex_match(entry.path().filename().string(), kFrameName)) {
      std::filesystem::remove(entry.path(), ec);
    }
  }
}

void runRun(const RunArgs& a) {
  // Everything that can be wrong with the input is checked before the run and before DIR exists.
  const sim::World world = sim::loadWorld(a.world);
  behavior::MissionOptions o = defaultMissionOptions();
  o.goal.threshold_m = a.goal_threshold_m;
  o.goal.arrival_m = std::min(o.goal.arrival_m, a.goal_threshold_m);
  o.survive.time_limit_s = a.time_limit_s;
  o.declination_rad = world.magnetic_declination_rad;
  applyRobotConfig(o, a.config, a.estimator, a.complex);
  if (!a.goal.empty() && !a.goal_pixel.empty()) throw Error("give --goal or --goal-pixel, not both");
  Eigen::Vector2d goal = world.goal;
  if (!a.goal.empty()) goal = parsePoint(a.goal, "--goal");
  if (!a.goal_pixel.empty()) {
    const auto [u, v] = parsePixel(a.goal_pixel);
    goal = goalFromPixel(world, o, u, v, a.seed);
    fmt::print("goal from pixel ({}, {}): world ({:.2f}, {:.2f})\n", u, v, goal.x(), goal.y());
  }
  requireFreeSpot(world, goal, a.goal_pixel.empty() ? "--goal" : "--goal-pixel");
  const std::filesystem::path dir(a.out);
  io::ensureDirectory(dir / "frames");
  removeStaleFrames(dir / "frames");

  fmt::print("mission in world '{}' ({}): start ({:.2f}, {:.2f}), goal ({:.2f}, {:.2f}), seed {}\n", world.name, world.source,
             world.start.x_m, world.start.y_m, goal.x(), goal.y(), a.seed);
  const bool tty = isatty(STDERR_FILENO) != 0;
  const double start_distance = (goal - Eigen::Vector2d(world.start.x_m, world.start.y_m)).norm();
  std::vector<std::string> frame_files;
  int frame_index = 0;
  const auto on_cycle = [&](const behavior::CycleRecord& c, const sim::SimulatedRobotIO& io) {
    if (!tty || static_cast<int>(c.time_s * 10) % 5 != 0) return;
    const Pose3& t = io.robot().truePose();
    const double left = std::hypot(goal.x() - t.x_m, goal.y() - t.y_m);
    const double done = std::clamp(1.0 - left / std::max(start_distance, 1e-6), 0.0, 1.0);
    const int bars = static_cast<int>(done * 30);
    fmt::print(stderr, "\r[{:<30}] {:3.0f}%  t {:6.1f} s  {:5.2f} m to go  {:<8}", std::string(bars, '#'), 100 * done, c.time_s,
               left, c.layer);
  };
  const auto on_frame = [&](const behavior::FrameRecord& f) {
    ++frame_index;
    if (frame_index != 1 && frame_index % 12 != 0) return;
    if (frame_files.size() >= 18) return;
    const std::string stem = fmt::format("frames/{:03d}", frame_index);
    io::writePng(dir / (stem + "_left.png"), *f.left);
    io::writeColourisedPng(dir / (stem + "_disparity.png"), *f.disparity, io::ColourScale{0, 128, "disparity px"});
    viz::LocalMapPicture pic{f.planner, f.plan, f.goal_level, 12};
    io::writePng(dir / (stem + "_local_map.png"), viz::drawLocalMap(*f.window, pic));
    frame_files.insert(frame_files.end(), {stem + "_left.png", stem + "_disparity.png", stem + "_local_map.png"});
  };
  std::optional<mapping::WorldGrid> grid;
  const MissionOutcome m = simulateMission(world, goal, o, a.seed, true, on_cycle, on_frame,
                                           [&](const mapping::WorldGrid& g) { grid = g; });
  if (tty) fmt::print(stderr, "\n");
  io::writeFileAtomically(dir / "report.json", reportJson(world, goal, a.seed, o, a.config, m));
  io::writeFileAtomically(dir / "trajectory.csv", trajectoryCsv(m));
  io::writePng(dir / "map.png", missionMap(world, goal, m, *grid));
  io::writeFileAtomically(dir / "report.md", reportMarkdown(world, goal, a.seed, m, frame_files));

  const auto& r = m.result;
  fmt::print("\n{:<22} {}\n", "status", fmt::format("{}{}", behavior::toString(r.status), m.success() ? " (success)" : ""));
  fmt::print("{:<22} {}\n", "reason", r.reason);
  fmt::print("{:<22} {:.3f} m (true distance from the goal at the stop)\n", "goal error", m.goal_error_m);
  fmt::print("{:<22} {:.3f} m (estimated vs true position; {}, compass readings {} used, {} rejected{}{})\n",
             "positioning error", m.est_error_m, positioning::toString(o.estimator), r.compass_used, r.compass_rejected,
             r.compass_calibrated ? "" : ", compass NOT calibrated",
             positioning::usesCamera(o.estimator)
                 ? fmt::format("; camera heading changes {} used, {} rejected", r.visual_used, r.visual_rejected)
                 : std::string());
  fmt::print("{:<22} {}\n", "collisions", m.collision ? fmt::format("1 ({} at {:.2f}, {:.2f})", m.collision->what,
                                                                    m.collision->where.x(), m.collision->where.y())
                                                      : std::string("0"));
  fmt::print("{:<22} {:.2f} m driven, shortest {}; SPL {:.3f}\n", "path", m.path_length_m,
             m.shortest_m ? fmt::format("{:.2f} m", *m.shortest_m) : std::string("none"), m.spl());
  fmt::print("{:<22} {:.1f} s simulated in {:.1f} s wall, {} cycles, {} frames, {} recoveries\n", "time", r.time_s, m.wall_s,
             r.cycles, r.frames, r.recoveries);
  fmt::print("{:<22} {:.2f} ms mean, {:.2f} ms worst; per frame: match {:.2f}, grid {:.2f}, evaluate {:.2f}, fuse {:.2f}, "
             "plan {:.3f} ms\n",
             "cycle", r.mean_cycle_ms, r.worst_cycle_ms, r.mean_frame.match_ms, r.mean_frame.grid_ms, r.mean_frame.evaluate_ms,
             r.mean_fuse_ms, r.mean_frame.plan_ms);
  fmt::print("wrote {}/{{report.json,report.md,trajectory.csv,map.png,frames/}}\n", a.out);
}

}  // namespace

void registerRun(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "the whole system in the simulator: start to goal, with a report (§V)");
  cmd->add_option("--world", a->world, "built-in world, a world file, or random:SEED[:easy|default|hard]")->capture_default_str();
  cmd->add_option("--goal", a->goal, "goal x,y in world metres (default: the world's goal)");
  cmd->add_option("--goal-pixel", a->goal_pixel, "or the goal as pixel u,v of the start view's left image");
  cmd->add_option("--seed", a->seed, "simulation seed (sensor noise, slip)")->capture_default_str();
  cmd->add_option("--goal-threshold", a->goal_threshold_m, "stop inside this distance of the goal [m]")->capture_default_str();
  cmd->add_option("--time-limit", a->time_limit_s, "simulated seconds before the survive layer stops the mission")
      ->capture_default_str();
  cmd->add_option("--estimator", a->estimator, kEstimatorHelp)
      ->capture_default_str();
  addComplexPositioningFlags(*cmd, a->complex, /*trend_by_default=*/true);
  addRobotConfigFlag(*cmd, a->config);
  cmd->add_option("--out", a->out, "output directory")->capture_default_str();
  cmd->callback([a] { runRun(*a); });
}

}  // namespace stereonav::app
