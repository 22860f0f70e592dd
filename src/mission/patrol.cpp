#include "stereonav/mission/patrol.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/core/process.hpp"
#include "stereonav/core/rng.hpp"
#include "stereonav/core/validate.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/csv.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/mission/report.hpp"
#include "stereonav/mission/sim_view.hpp"
#include "stereonav/sim/ground_truth.hpp"

namespace stereonav::mission {
namespace {

double residentMegabytes() {
  const long kb = processStatusKilobytes("VmRSS:");
  return kb < 0 ? -1.0 : static_cast<double>(kb) / 1024.0;
}

/// No obstacle (the true grid's) within `clearance_m` of `p`, and `p` inside the world.
bool clearSpot(const sim::World& world, const sim::TraversabilityGrid& truth, const Eigen::Vector2d& p, double clearance_m) {
  if (!world.inside(p.x(), p.y())) return false;
  const int steps = static_cast<int>(std::ceil(clearance_m / truth.cell_m));
  for (int dj = -steps; dj <= steps; ++dj) {
    for (int di = -steps; di <= steps; ++di) {
      const Eigen::Vector2d q = p + truth.cell_m * Eigen::Vector2d(di, dj);
      if ((q - p).norm() > clearance_m + 1e-9) continue;
      if (!world.inside(q.x(), q.y()) || truth.at(q.x(), q.y()) == sim::TrueCell::kObstacle) return false;
    }
  }
  return true;
}

/// The goals, one leg at a time: the loop's next waypoint, or a random free goal reachable from `from`.
class GoalSource {
 public:
  GoalSource(const sim::World& world, const PatrolGoals& goals)
      : world_(world), goals_(goals), rng_(goals.seed ^ 0x5041'5452'4F4Cull /* "PATROL" */),
        truth_(goals.waypoints.empty() ? sim::trueTraversability(world, robot_, 0.05) : sim::TraversabilityGrid{}) {}
  /// The shortest path from `from` to the goal rides along (the world's start moved to `from`).
  std::pair<Eigen::Vector2d, std::optional<double>> next(const Eigen::Vector2d& from) {
    sim::World w = world_;
    w.start = Pose2{from.x(), from.y(), 0.0};
    if (!goals_.waypoints.empty()) {
      w.goal = goals_.waypoints[index_++ % goals_.waypoints.size()];
      return {w.goal, sim::shortestPathLength(w, robot_)};
    }
    const double margin = 0.4;
    for (int attempt = 0; attempt < 2000; ++attempt) {
      const Eigen::Vector2d g(rng_.uniform(w.x_min_m + margin, w.x_max_m - margin),
                              rng_.uniform(w.y_min_m + margin, w.y_max_m - margin));
      if ((g - from).norm() < goals_.min_leg_m || !clearSpot(w, truth_, g, goals_.clearance_m)) continue;
      w.goal = g;
      if (const std::optional<double> shortest = sim::shortestPathLength(w, robot_)) return {g, shortest};
    }
    throw Error(fmt::format("--goals random: no goal {} m clear of obstacles and reachable from ({:.2f}, {:.2f}) at least {} m "
                            "away in world '{}'", goals_.clearance_m, from.x(), from.y(), goals_.min_leg_m, world_.name));
  }

 private:
  const sim::World& world_;
  PatrolGoals goals_;
  Rng rng_;
  std::size_t index_ = 0;
  sim::RobotGeometry robot_;
  sim::TraversabilityGrid truth_;  ///< random goals: where obstacles are
};

/// Steers the mission from goal to goal through its control and samples it; on the mission's thread.
class PatrolDriver final : public behavior::MissionObserver {
 public:
  PatrolDriver(const sim::World& world, const PatrolOptions& o, behavior::MissionControl& control, PatrolOutcome& out,
               const PatrolProgress& progress)
      : o_(o), goals_(world, o.goals), control_(control), out_(out), progress_(progress),
        wall0_(std::chrono::steady_clock::now()) {}

  void onTruth(double, const Pose3& truth, double distance_m) {
    truth_ = truth;
    distance_m_ = distance_m;
  }

  void onEnd(const behavior::MissionResult&, const mapping::WorldGrid& grid) override {
    out_.world_grid = std::make_shared<const mapping::WorldGrid>(grid);
  }

  void onCycle(const behavior::CycleRecord& c) override {
    map_fixes_ = c.positioning.map_used;
    if (c.layer == "calibrate") return;
    out_.last_leg.push_back(TrackRow{c.time_s, truth_, c.estimated, c.command, c.layer});
    if (!started_) {
      started_ = true;
      next_sample_s_ = c.time_s + o_.sample_period_s;
    }
    if (c.stack_ms > 0) {
      cycle_sum_ms_ += c.stack_ms;
      cycle_worst_ms_ = std::max(cycle_worst_ms_, c.stack_ms);
      ++cycles_;
    }
    if (c.goals_reached > reached_) {  // the leg's goal reached (the robot now waits)
      reached_ = c.goals_reached;
      closeLeg(c, true);
    }
    const bool all_legs = o_.goals.count > 0 && static_cast<int>(out_.legs.size()) >= o_.goals.count && !leg_open_;
    if (c.time_s >= next_sample_s_) sample(c.time_s, c.estimated);
    if (c.time_s >= o_.duration_s || all_legs) {
      if (leg_open_) closeLeg(c, false);
      if (cycles_ > 0) sample(c.time_s, c.estimated);  // the last, shorter period
      out_.completed = true;
      control_.stop();
      return;
    }
    if (!c.has_goal && !leg_open_) openLeg(c);
  }

  void finish(const MissionOutcome& m) {
    if (cycles_ > 0) sample(out_.last_leg.back().time_s, out_.last_leg.back().estimate);  // ended in a period: its last sample
    if (leg_open_) {  // the mission ended on the way (a collision, a layer's stop)
      out_.legs.back().end_s = m.result.time_s;
      out_.legs.back().goal_error_m = m.goal_error_m;
      out_.legs.back().est_error_m = m.est_error_m;
      out_.legs.back().path_m = m.path_length_m - leg_distance0_m_;
      leg_open_ = false;
    }
  }

 private:
  void openLeg(const behavior::CycleRecord& c) {
    const Eigen::Vector2d here(truth_.x_m, truth_.y_m);
    const auto [goal, shortest] = goals_.next(out_.legs.empty() ? here : out_.legs.back().goal_m);
    control_.setGoal(goal);
    PatrolLeg leg;
    leg.goal_m = goal;
    leg.start_s = c.time_s;
    leg.shortest_m = shortest;
    out_.legs.push_back(leg);
    out_.last_leg.erase(out_.last_leg.begin(), out_.last_leg.end() - 1);  // the new leg starts at this cycle
    leg_open_ = true;
    leg_distance0_m_ = distance_m_;
  }

  void closeLeg(const behavior::CycleRecord& c, bool reached) {
    if (!leg_open_) return;
    PatrolLeg& leg = out_.legs.back();
    leg.end_s = c.time_s;
    leg.reached = reached;
    leg.goal_error_m = std::hypot(truth_.x_m - leg.goal_m.x(), truth_.y_m - leg.goal_m.y());
    leg.est_error_m = std::hypot(truth_.x_m - c.estimated.x_m, truth_.y_m - c.estimated.y_m);
    leg.path_m = distance_m_ - leg_distance0_m_;
    leg_open_ = false;
  }

  void sample(double time_s, const Pose3& estimated) {
    PatrolSample s;
    s.time_s = time_s;
    s.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
    s.legs_reached = reached_;
    s.distance_m = distance_m_;
    s.est_error_m = std::hypot(truth_.x_m - estimated.x_m, truth_.y_m - estimated.y_m);
    s.heading_error_deg = std::abs(wrapAngle(estimated.yaw_rad - truth_.yaw_rad)) * 180.0 / std::numbers::pi;
    s.cycles = cycles_;
    s.map_fixes = map_fixes_;
    s.mean_cycle_ms = cycles_ > 0 ? cycle_sum_ms_ / cycles_ : 0.0;
    s.worst_cycle_ms = cycle_worst_ms_;
    s.rss_mb = residentMegabytes();
    out_.samples.push_back(s);
    cycle_sum_ms_ = cycle_worst_ms_ = 0;
    cycles_ = 0;
    next_sample_s_ += o_.sample_period_s;
    if (progress_) progress_(s, o_.duration_s);
  }

  const PatrolOptions& o_;
  GoalSource goals_;
  behavior::MissionControl& control_;
  PatrolOutcome& out_;
  const PatrolProgress& progress_;
  std::chrono::steady_clock::time_point wall0_;
  Pose3 truth_;
  double distance_m_ = 0, leg_distance0_m_ = 0;
  bool started_ = false, leg_open_ = false;
  int reached_ = 0, cycles_ = 0;
  long long map_fixes_ = 0;
  double next_sample_s_ = 0, cycle_sum_ms_ = 0, cycle_worst_ms_ = 0;
};

double meanCycleOver(const std::vector<PatrolSample>& samples, double from_s, double to_s) {
  double sum = 0;
  long long n = 0;
  for (const PatrolSample& s : samples) {
    if (s.time_s <= from_s || s.time_s > to_s + 1e-9) continue;
    sum += s.mean_cycle_ms * s.cycles;
    n += s.cycles;
  }
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

/// Four panels over the patrol's time: resident memory, the stack's cycle time, the positioning error.
cv::Mat soakPlot(const PatrolOutcome& p, const std::string& title) {
  struct Series {
    cv::Scalar colour;
    std::function<double(const PatrolSample&)> value;
  };
  const std::vector<std::pair<std::string, std::vector<Series>>> panels = {
      {"resident memory [MB]", {{{160, 60, 20}, [](const PatrolSample& s) { return s.rss_mb; }}}},
      {"stack time per cycle [ms]: mean (green), worst (grey)",
       {{{150, 150, 150}, [](const PatrolSample& s) { return s.worst_cycle_ms; }},
        {{30, 140, 30}, [](const PatrolSample& s) { return s.mean_cycle_ms; }}}},
      {"position error, estimate vs truth [m]", {{{40, 40, 200}, [](const PatrolSample& s) { return s.est_error_m; }}}},
      {"heading error [deg]", {{{200, 90, 40}, [](const PatrolSample& s) { return s.heading_error_deg; }}}}};
  const int w = 960, panel_h = 150, top = 44, gap = 46, left = 70, right = 24;
  const int h = top + static_cast<int>(panels.size()) * (panel_h + gap) + 10;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto text = [&](const std::string& s, cv::Point at, double scale, cv::Scalar colour) {
    cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
  };
  text(title, {left, 26}, 0.55, {0, 0, 0});
  const double t_max_min = std::max(1.0, (p.samples.empty() ? 1.0 : p.samples.back().time_s) / 60.0);
  const double t_step_min = t_max_min > 60 ? 15 : t_max_min > 20 ? 5 : t_max_min > 5 ? 1 : 0.5;
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const int y0 = top + static_cast<int>(k) * (panel_h + gap) + 16;
    const cv::Rect box(left, y0, w - left - right, panel_h);
    double v_max = 0;
    for (const Series& s : panels[k].second)
      for (const PatrolSample& x : p.samples) v_max = std::max(v_max, s.value(x));
    v_max = v_max > 0 ? v_max * 1.1 : 1.0;
    text(panels[k].first, {left, y0 - 6}, 0.5, {0, 0, 0});
    for (int g = 0; g <= 4; ++g) {
      const int y = box.y + box.height - g * box.height / 4;
      cv::line(img, {box.x, y}, {box.x + box.width, y}, cv::Scalar(232, 232, 232));
      text(fmt::format("{:.3g}", v_max * g / 4), {8, y + 4}, 0.4, {80, 80, 80});
    }
    for (double t = 0; t <= t_max_min + 1e-9; t += t_step_min) {
      const int u = box.x + static_cast<int>(t / t_max_min * box.width);
      cv::line(img, {u, box.y}, {u, box.y + box.height}, cv::Scalar(232, 232, 232));
      text(fmt::format("{:g}", t), {u - 8, box.y + box.height + 15}, 0.4, {80, 80, 80});
    }
    cv::rectangle(img, box, cv::Scalar(170, 170, 170));
    for (const Series& s : panels[k].second) {
      std::vector<cv::Point> pts;
      for (const PatrolSample& x : p.samples) {
        const double u = x.time_s / 60.0 / t_max_min, v = std::clamp(s.value(x) / v_max, 0.0, 1.0);
        pts.emplace_back(box.x + static_cast<int>(u * box.width), box.y + box.height - static_cast<int>(v * box.height));
      }
      if (pts.size() > 1) cv::polylines(img, pts, false, s.colour, 2, cv::LINE_AA);
      for (const cv::Point& q : pts) cv::circle(img, q, 2, s.colour, cv::FILLED);
    }
  }
  text("simulated time [min]", {w - right - 170, h - 6}, 0.45, {80, 80, 80});
  return img;
}

}  // namespace

void PatrolOptions::validate() const {
  requireThat(std::isfinite(duration_s) && duration_s > 0, "patrol.duration_s", duration_s, "> 0");
  requireThat(std::isfinite(sample_period_s) && sample_period_s >= 1, "patrol.sample_period_s", sample_period_s, ">= 1");
  requireThat(goals.count >= 0, "patrol.goals.count", goals.count, ">= 0");
  requireThat(std::isfinite(goals.min_leg_m) && goals.min_leg_m >= 0, "patrol.goals.min_leg_m", goals.min_leg_m, ">= 0");
  requireThat(std::isfinite(goals.clearance_m) && goals.clearance_m >= 0 && goals.clearance_m <= 5, "patrol.goals.clearance_m",
              goals.clearance_m, "in [0, 5] m");
  for (const Eigen::Vector2d& g : goals.waypoints) requireThat(g.allFinite(), "patrol waypoint", g.x(), "finite");
}

PatrolGoals parsePatrolGoals(const std::string& text, std::uint64_t seed, const char* flag) {
  PatrolGoals g;
  g.seed = seed;
  if (text == "random") return g;
  if (text.rfind("random:", 0) == 0) {
    const std::string n = text.substr(7);
    std::size_t used = 0;
    int count = 0;
    try {
      count = std::stoi(n, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != n.size() || count < 1 || count > 1000000)
      throw Error(fmt::format("{} '{}': random:N needs a whole number of legs N in 1..1000000", flag, text));
    g.count = count;
    return g;
  }
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t end = std::min(text.find(';', at), text.size());
    const std::string item = text.substr(at, end - at);
    double x = 0, y = 0;
    char tail = 0;
    if (std::sscanf(item.c_str(), "%lf,%lf%c", &x, &y, &tail) != 2 || !std::isfinite(x) || !std::isfinite(y))
      throw Error(fmt::format("{} '{}': '{}' is not a waypoint X,Y in metres (give random, random:N or X,Y;X,Y;...)", flag,
                              text, item));
    g.waypoints.emplace_back(x, y);
    if (g.waypoints.size() > 10000) throw Error(fmt::format("{}: more than 10000 waypoints", flag));
    at = end + 1;
  }
  if (g.waypoints.size() < 2)
    throw Error(fmt::format("{} '{}': a patrol needs two waypoints or more (X,Y;X,Y), or random", flag, text));
  return g;
}

double parseDurationSeconds(const std::string& text, const char* flag) {
  double value = 0;
  char unit[8] = {0};
  const int n = std::sscanf(text.c_str(), "%lf%7s", &value, unit);
  const std::string u = n == 2 ? unit : "s";
  const double scale = u == "s" ? 1.0 : u == "min" ? 60.0 : u == "h" ? 3600.0 : 0.0;
  const double s = value * scale;
  if (n < 1 || scale == 0 || !std::isfinite(s) || s <= 0 || s > 30 * 86400.0)
    throw Error(fmt::format("{} '{}': give a simulated duration such as 7200, 7200s, 120min or 2h (up to 30 days)", flag, text));
  return s;
}

void checkPatrol(const sim::World& world, const PatrolOptions& patrol) {
  patrol.validate();
  for (const Eigen::Vector2d& g : patrol.goals.waypoints) requireFreeSpot(world, g, "--goals");
}

bool PatrolOutcome::passed(double lost_m) const { return verdict(lost_m) == "passed"; }

int PatrolOutcome::legsSucceeded(double threshold_m) const {
  return static_cast<int>(std::count_if(legs.begin(), legs.end(), [&](const PatrolLeg& l) { return l.success(threshold_m); }));
}

std::string PatrolOutcome::verdict(double lost_m) const {
  if (mission.collision) return fmt::format("collision at t {:.1f} s", mission.collision->time_s);
  if (mission.result.status != behavior::MissionStatus::kStopped)
    return fmt::format("the mission ended early: {} ({})", behavior::toString(mission.result.status), mission.result.reason);
  for (std::size_t i = 0; i < legs.size(); ++i) {
    const PatrolLeg& l = legs[i];
    const bool last_unfinished = i + 1 == legs.size() && !l.reached;  // cut by the duration
    if (!last_unfinished && !l.success(lost_m))
      return fmt::format("leg {} to ({:.2f}, {:.2f}) stopped {:.2f} m off the goal in truth (lost: over {} m)", i + 1,
                         l.goal_m.x(), l.goal_m.y(), l.goal_error_m, lost_m);
  }
  if (legs.empty()) return "no leg was driven";
  if (!completed) return fmt::format("stopped from outside at t {:.0f} s of {:.0f} s", mission.result.time_s, duration_s);
  return "passed";
}

PatrolTrend patrolTrend(const std::vector<PatrolSample>& samples, double window_s) {
  PatrolTrend t;
  t.window_s = window_s;
  if (samples.empty()) return t;
  t.rss_first_mb = samples.front().rss_mb;
  t.rss_last_mb = samples.back().rss_mb;
  t.rss_growth_pct = t.rss_first_mb > 0 ? 100.0 * (t.rss_last_mb - t.rss_first_mb) / t.rss_first_mb : 0.0;
  const double t0 = samples.front().time_s - 1e9, t_end = samples.back().time_s;
  const double first_end = samples.front().time_s + window_s - 1e-6;
  t.cycle_first_ms = meanCycleOver(samples, t0, std::max(first_end, samples.front().time_s));
  t.cycle_last_ms = meanCycleOver(samples, t_end - window_s, t_end);
  t.cycle_change_pct = t.cycle_first_ms > 0 ? 100.0 * (t.cycle_last_ms - t.cycle_first_ms) / t.cycle_first_ms : 0.0;
  for (const PatrolSample& s : samples) {
    t.max_est_error_m = std::max(t.max_est_error_m, s.est_error_m);
    t.max_heading_error_deg = std::max(t.max_heading_error_deg, s.heading_error_deg);
  }
  return t;
}

PatrolOutcome runPatrol(const sim::World& world, const behavior::MissionOptions& options, const PatrolOptions& patrol,
                        SimulatedMissionOptions run, const PatrolProgress& progress) {
  checkPatrol(world, patrol);
  behavior::MissionOptions o = options;
  o.wait_for_goals = true;
  o.survive.time_limit_s = patrol.duration_s + 60.0;  // the patrol stops itself
  o.validate();
  PatrolOutcome out;
  out.duration_s = patrol.duration_s;
  behavior::MissionControl own_control(/*pixel_goals=*/false);
  behavior::MissionControl& control = run.control ? *run.control : own_control;
  PatrolDriver driver(world, patrol, control, out, progress);
  run.control = &control;
  run.keep_track = false;  // two hours of cycles are not kept: the samples are the record
  run.observers.insert(run.observers.begin(), &driver);
  // The truth's distance driven comes through the simulator's truth; the pose through on_truth.
  std::function<void(double, const Pose3&)> outer = run.on_truth;
  Pose3 last = Pose3{};
  double distance_m = 0;
  bool have_last = false;
  run.on_truth = [&](double t, const Pose3& p) {
    if (have_last) distance_m += std::hypot(p.x_m - last.x_m, p.y_m - last.y_m);
    last = p;
    have_last = true;
    driver.onTruth(t, p, distance_m);
    if (outer) outer(t, p);
  };
  out.mission = simulateMission(world, std::nullopt, o, run);
  driver.finish(out.mission);
  return out;
}

void writePatrolReport(const std::filesystem::path& dir, const PatrolOutcome& p, const sim::World& world,
                       std::uint64_t seed, const std::string& estimator) {
  const std::string& world_name = world.name;
  io::ensureDirectory(dir);
  io::CsvWriter samples({"time_s", "wall_s", "legs_reached", "distance_m", "est_error_m", "heading_error_deg",
                         "mean_cycle_ms", "worst_cycle_ms", "cycles", "rss_mb", "map_fixes"});
  for (const PatrolSample& s : p.samples)
    samples.addRow({s.time_s, s.wall_s, static_cast<double>(s.legs_reached), s.distance_m, s.est_error_m, s.heading_error_deg,
                    s.mean_cycle_ms, s.worst_cycle_ms, static_cast<double>(s.cycles), s.rss_mb,
                    static_cast<double>(s.map_fixes)});
  io::CsvWriter legs({"leg", "goal_x_m", "goal_y_m", "start_s", "end_s", "reached", "success", "goal_error_m", "est_error_m",
                      "path_m", "shortest_m"});
  for (std::size_t i = 0; i < p.legs.size(); ++i) {
    const PatrolLeg& l = p.legs[i];
    legs.addRow({static_cast<double>(i + 1), l.goal_m.x(), l.goal_m.y(), l.start_s, l.end_s, l.reached ? 1.0 : 0.0,
                 l.success() ? 1.0 : 0.0, l.goal_error_m, l.est_error_m, l.path_m, l.shortest_m});
  }
  const PatrolTrend t = patrolTrend(p.samples);
  nlohmann::json j;
  j["world"] = world_name;
  j["seed"] = seed;
  j["estimator"] = estimator;
  j["duration_s"] = p.duration_s;
  j["simulated_s"] = p.mission.result.time_s;
  j["wall_s"] = p.mission.wall_s;
  j["verdict"] = p.verdict();
  j["passed"] = p.passed();
  j["status"] = std::string(behavior::toString(p.mission.result.status));
  j["reason"] = p.mission.result.reason;
  j["legs"] = p.legs.size();
  j["legs_succeeded"] = p.legsSucceeded();
  j["distance_m"] = p.mission.path_length_m;
  j["collision"] = p.mission.collision.has_value();
  j["rss_first_mb"] = t.rss_first_mb;
  j["rss_last_mb"] = t.rss_last_mb;
  j["rss_growth_pct"] = t.rss_growth_pct;
  j["cycle_first_10min_ms"] = t.cycle_first_ms;
  j["cycle_last_10min_ms"] = t.cycle_last_ms;
  j["cycle_change_pct"] = t.cycle_change_pct;
  j["max_est_error_m"] = t.max_est_error_m;
  j["max_heading_error_deg"] = t.max_heading_error_deg;
  j["est_error_at_end_m"] = p.mission.est_error_m;
  MissionOutcome end = p.mission;  // the last leg on the world grid as the patrol left it
  end.track = p.last_leg;
  end.world_grid = p.world_grid;
  if (!p.legs.empty()) end.goal_m = p.legs.back().goal_m;
  samples.save(dir / "samples.csv");
  io::writePng(dir / "map.png", missionMap(&world, end));
  legs.save(dir / "legs.csv");
  io::writeFileAtomically(dir / "summary.json", j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  io::writePng(dir / "soak.png",
               soakPlot(p, fmt::format("soak: world '{}', seed {}, {}: {} legs, {:.0f} m, {}", world_name, seed, estimator,
                                       p.legs.size(), p.mission.path_length_m, p.verdict())));
}

}  // namespace stereonav::mission
