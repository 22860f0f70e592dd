#include "stereonav/mission/report.hpp"

#include <regex>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "stereonav/core/error.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/colormap.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/io/json.hpp"
#include "stereonav/sim/top_view.hpp"
#include "stereonav/viz/map_view.hpp"

namespace stereonav::mission {
namespace {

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

/// A run's frames are written here, and moved into frames/ with its report: a run that is killed
/// leaves the previous run's frames beside the previous report.
constexpr const char* kPartialFrames = "frames.partial";

/// The finished run's frames replace the previous run's in DIR/frames (the user's own files stay).
void promotePartialFrames(const std::filesystem::path& dir) {
  const std::filesystem::path partial = dir / kPartialFrames, frames = dir / "frames";
  std::error_code ec;
  if (!std::filesystem::is_directory(partial, ec)) return;
  io::ensureDirectory(frames);
  removeStaleFrames(frames);
  for (const auto& entry : std::filesystem::directory_iterator(partial, ec)) {
    std::filesystem::rename(entry.path(), frames / entry.path().filename(), ec);
    if (ec) throw Error(fmt::format("cannot move '{}' into '{}': {}", entry.path().string(), frames.string(), ec.message()));
  }
  std::filesystem::remove(partial, ec);
}

}  // namespace

FrameWriter::FrameWriter(std::filesystem::path dir, int every, int max_frames, int num_disparities)
    : dir_(std::move(dir)), every_(std::max(1, every)), max_frames_(max_frames), num_disparities_(num_disparities) {
  io::ensureDirectory(dir_ / kPartialFrames);
  removeStaleFrames(dir_ / kPartialFrames);  // a killed run's
}

void FrameWriter::onFrame(const behavior::FrameRecord& f) {
  ++index_;
  if (index_ != 1 && index_ % every_ != 0) return;
  if (static_cast<int>(files_.size()) >= 3 * max_frames_) return;
  const std::string name = fmt::format("{:03d}", index_), stem = "frames/" + name;
  const std::filesystem::path partial = dir_ / kPartialFrames / name;
  io::writePng(partial.string() + "_left.png", *f.left);
  io::writeColourisedPng(partial.string() + "_disparity.png", *f.disparity,
                         io::ColourScale{0, static_cast<float>(num_disparities_), "disparity px"});
  viz::LocalMapPicture pic{f.planner, f.plan, f.goal_level, 12};
  io::writePng(partial.string() + "_local_map.png", viz::drawLocalMap(*f.window, pic));
  files_.insert(files_.end(), {stem + "_left.png", stem + "_disparity.png", stem + "_local_map.png"});
}

std::string trajectoryCsv(const MissionOutcome& m) {
  std::string csv = "t,true_x,true_y,true_yaw,est_x,est_y,est_yaw,v_mps,omega_radps,layer\n";
  for (const TrackRow& r : m.track) {
    // Without a truth (a real robot) its columns stay empty.
    const std::string truth = m.has_truth ? fmt::format("{:.4f},{:.4f},{:.4f}", r.truth.x_m, r.truth.y_m, r.truth.yaw_rad) : ",,";
    csv += fmt::format("{:.2f},{},{:.4f},{:.4f},{:.4f},{:.3f},{:.3f},{}\n", r.time_s, truth, r.estimate.x_m, r.estimate.y_m,
                       r.estimate.yaw_rad, r.command.v_mps, r.command.omega_radps, r.layer);
  }
  return csv;
}

std::string reportJson(const RunReport& rep) {
  const MissionOutcome& m = rep.outcome;
  const Eigen::Vector2d& goal = m.goal_m;
  const std::uint64_t seed = rep.seed;
  const behavior::MissionOptions& o = rep.options;
  const std::string& config = rep.config_path;
  const auto& r = m.result;
  auto num = [](std::optional<double> v) { return v ? fmt::format("{:.4f}", *v) : std::string("null"); };
  const auto truth = [&m, &num](double v) { return m.has_truth ? num(v) : std::string("null"); };
  return fmt::format(
      "{{\n  \"world\": {},\n  \"seed\": {},\n  \"estimator\": \"{}\",\n  \"config\": {},\n  \"goal\": [{:.4f}, {:.4f}],\n"
      "  \"success\": {},\n  \"status\": \"{}\",\n  \"reason\": {},\n  \"goal_error_m\": {},\n  \"est_error_m\": {},\n  \"collisions\": {},\n"
      "  \"path_length_m\": {:.4f},\n  \"shortest_path_m\": {},\n  \"spl\": {:.4f},\n  \"time_s\": {:.2f},\n  \"cycles\": {},\n"
      "  \"frames\": {},\n  \"recoveries\": {},\n  \"compass_calibrated\": {},\n  \"compass_used\": {},\n"
      "  \"compass_rejected\": {},\n  \"visual_used\": {},\n  \"visual_rejected\": {},\n  \"slip_corrections\": {},\n  \"slip_corrected_m\": {:.4f},\n  \"map_fixes_used\": {},\n"
      "  \"map_fixes_rejected\": {},\n  \"clock_resets\": {},\n  \"wheel_stalls\": {},\n  \"pairs_out_of_sync\": {},\n  \"moving_seen\": {},\n  \"moving_tracks\": {},\n  \"looks_at_lost\": {},\n  \"looks_after_standing\": {},\n  \"mean_cycle_ms\": {:.4f},\n"
      "  \"worst_cycle_ms\": {:.4f},\n  \"mean_frame_stages_ms\": {{\"match\": {:.4f}, \"grid\": {:.4f}, \"evaluate\": {:.4f}, "
      "\"fuse\": {:.4f}, \"route\": {:.4f}, \"plan\": {:.4f}}},\n  \"wall_s\": {:.3f}\n}}\n",
      io::jsonString(rep.title), seed, positioning::toString(o.estimator), io::jsonStringOrNull(config),
      goal.x(), goal.y(), m.success() ? "true" : "false", behavior::toString(r.status), io::jsonString(r.reason),
      truth(m.goal_error_m), truth(m.est_error_m), m.has_truth ? (m.collision ? "1" : "0") : "null", m.path_length_m,
      num(m.shortest_m), m.spl(), r.time_s, r.cycles, r.frames, r.recoveries, r.compass_calibrated ? "true" : "false", r.compass_used, r.compass_rejected, r.visual_used,
      r.visual_rejected, r.slip_corrections, r.slip_corrected_m, r.map_fixes_used, r.map_fixes_rejected, r.clock_resets, r.wheel_stalls, r.pairs_out_of_sync, r.moving_seen, r.moving_tracks, r.looks_at_lost, r.looks_after_standing, r.mean_cycle_ms, r.worst_cycle_ms, r.mean_frame.match_ms,
      r.mean_frame.grid_ms, r.mean_frame.evaluate_ms, r.mean_fuse_ms, r.mean_route_ms, r.mean_frame.plan_ms, m.wall_s);
}

std::string reportMarkdown(const RunReport& rep) {
  const MissionOutcome& m = rep.outcome;
  const Eigen::Vector2d& goal = m.goal_m;
  const std::uint64_t seed = rep.seed;
  const std::vector<std::string>& frames = rep.frame_files;
  const auto& r = m.result;
  const auto metres = [&m](double v) { return m.has_truth ? fmt::format("{:.3f} m", v) : std::string("unknown (no truth)"); };
  std::string md = fmt::format(
      "# stereonav run: world `{}`, seed {}\n\n"
      "| | |\n|---|---|\n| status | **{}**{} |\n| reason | {} |\n| goal | ({:.2f}, {:.2f}) |\n"
      "| goal error (true, at the stop) | {} |\n| positioning error at the stop | {} |\n| collisions | {} |\n"
      "| path driven / shortest | {:.2f} m / {} |\n| SPL | {:.3f} |\n| simulated time | {:.1f} s ({:.1f} s wall) |\n"
      "| cycles / frames / recoveries | {} / {} / {} |\n| cycle time, mean / worst | {:.2f} / {:.2f} ms |\n"
      "| per frame: match, grid, evaluate, fuse, route, plan | {:.2f}, {:.2f}, {:.2f}, {:.2f}, {:.2f}, {:.3f} ms |\n\n"
      "![map: the world grid, true (blue) and estimated (orange) tracks](map.png)\n\n"
      "![clearance: the height seen free above each cell, up to the body's](clearance.png)\n\n"
      "Frames (left image, disparity, the remembered local map with the arcs):\n\n",
      rep.title, seed, behavior::toString(r.status), m.success() && m.has_truth ? " (success)" : "", r.reason, goal.x(), goal.y(),
      metres(m.goal_error_m), metres(m.est_error_m), m.has_truth ? (m.collision ? "1" : "0") : "unknown (no truth)",
      m.path_length_m, m.shortest_m ? fmt::format("{:.2f} m", *m.shortest_m) : "none",
      m.spl(), r.time_s, m.wall_s, r.cycles, r.frames, r.recoveries, r.mean_cycle_ms, r.worst_cycle_ms, r.mean_frame.match_ms,
      r.mean_frame.grid_ms, r.mean_frame.evaluate_ms, r.mean_fuse_ms, r.mean_route_ms, r.mean_frame.plan_ms);
  for (std::size_t i = 0; i + 2 < frames.size(); i += 3) {
    md += fmt::format("<img src=\"{}\" width=\"30%\"> <img src=\"{}\" width=\"30%\"> <img src=\"{}\" width=\"25%\">\n\n",
                      frames[i], frames[i + 1], frames[i + 2]);
  }
  return md;
}

cv::Mat missionMap(const sim::World* w, const MissionOutcome& m, std::optional<double> clearance_m) {
  const Eigen::Vector2d& goal = m.goal_m;
  viz::WorldPicture pic;
  if (w) {
    const sim::TopView top = sim::drawTopView(*w, 60.0);
    pic = viz::WorldPicture{top.image.clone(), top.px_per_m, top.x0_m, top.y0_m};
  }
  if (m.world_grid) {
    pic = clearance_m ? viz::drawWorldClearance(*m.world_grid, *clearance_m, pic) : viz::drawWorldGrid(*m.world_grid, pic);
  }
  std::vector<Eigen::Vector2d> truth, estimate;
  for (const TrackRow& r : m.track) {
    truth.emplace_back(r.truth.x_m, r.truth.y_m);
    estimate.emplace_back(r.estimate.x_m, r.estimate.y_m);
  }
  if (m.has_truth) viz::drawTrack(pic, truth, {200, 60, 0}, 2);
  viz::drawTrack(pic, estimate, {0, 140, 255}, 1);
  // Where the global planner last meant to go (only the way on when the mission did not arrive).
  if (m.result.last_route.reachable) viz::drawTrack(pic, m.result.last_route.points_m, {180, 0, 180}, 1);
  // What the robot tracked as moving (moving_tracker.hpp): a dot at each sighting, joined.
  for (const mapping::MovingTrace& t : m.result.moving_traces) {
    viz::drawTrack(pic, t.seen_m, {120, 140, 0}, 1);
    for (const Eigen::Vector2d& p : t.seen_m) viz::drawDot(pic, p, {120, 140, 0}, 3);
  }
  viz::drawMarker(pic, goal, {255, 0, 255}, 16);
  if (m.collision) viz::drawMarker(pic, m.collision->where, {0, 0, 0}, 20);
  // With a route the legend grows by its colour and says "world grid" short, to fit the picture.
  const bool routed = m.result.last_route.reachable;
  const bool tracked = !m.result.moving_traces.empty();
  const std::string legend = fmt::format("{}{}{}; cells: {}", m.has_truth ? "blue: true track, orange: estimated" : "orange: estimated track",
                                         routed ? ", violet: last route" : "", tracked ? ", teal: tracked" : "",
                                         clearance_m ? "clearance" : routed && tracked ? "grid" : routed ? "world grid" : "the robot's world grid");
  cv::putText(pic.base, legend, {10, 18},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  return pic.base;
}

void writeRunReport(const std::filesystem::path& dir, const RunReport& report) {
  io::ensureDirectory(dir);
  // Every part is written complete before any is renamed; report.json, which names the others, last.
  io::StagedFiles files;
  files.add(dir / "trajectory.csv", trajectoryCsv(report.outcome));
  files.add(dir / "map.png", io::encodePng(missionMap(report.world, report.outcome), dir / "map.png"));
  files.add(dir / "clearance.png",
            io::encodePng(missionMap(report.world, report.outcome, report.options.perception.obstacles.overhang_limit_m),
                          dir / "clearance.png"));
  files.add(dir / "report.md", reportMarkdown(report));
  files.add(dir / "report.json", reportJson(report));
  promotePartialFrames(dir);
  files.commit();
}

}  // namespace stereonav::mission
