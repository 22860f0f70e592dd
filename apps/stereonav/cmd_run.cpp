// stereonav run: the whole system against the simulator, start to goal, with a report a person can read.
#include <signal.h>
#include <unistd.h>

#include <atomic>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>

#include "cli_flags.hpp"
#include "commands.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/mission/report.hpp"
#include "stereonav/mission/setup.hpp"
#include "stereonav/mission/real_time_pacer.hpp"
#include "stereonav/mission/sim_view.hpp"
#include "stereonav/sim/top_view.hpp"
#include "stereonav/viewer/foxglove_bridge.hpp"
#include "stereonav/viewer/live_view.hpp"

namespace stereonav::app {
namespace {

using mission::kEstimatorHelp;
using mission::kMissionEstimator;

struct RunArgs {
  std::string world = "room", goal, goal_pixel, out = "stereonav-run";
  std::uint64_t seed = 1;
  double goal_threshold_m = 0.2, time_limit_s = 600;
  std::string estimator = kMissionEstimator, config;
  std::string serve, token;  ///< the live view
  std::string foxglove;      ///< the Foxglove WebSocket bridge
  double speed = 1.0;        ///< robot seconds per wall second with --serve
  bool time_limit_given = false;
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

/// Ctrl-C (SIGINT) or SIGTERM during a mission stops the robot through the mission control, so that
/// the reports are still written; a second one ends the program at once.
std::atomic<bool> g_interrupted{false};
extern "C" void onInterrupt(int signal_number) {
  if (g_interrupted.exchange(true)) {
    ::signal(signal_number, SIG_DFL);
    ::raise(signal_number);
  }
}

class InterruptStop final : public behavior::MissionObserver {
 public:
  explicit InterruptStop(behavior::MissionControl& control) : control_(control) {
    ::signal(SIGINT, onInterrupt);
    ::signal(SIGTERM, onInterrupt);
  }
  ~InterruptStop() override {
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
  }
  InterruptStop(const InterruptStop&) = delete;
  InterruptStop& operator=(const InterruptStop&) = delete;
  void onCycle(const behavior::CycleRecord&) override {
    if (g_interrupted.load()) control_.stop();
  }

 private:
  behavior::MissionControl& control_;
};

/// A progress bar on a terminal: the share of the start's distance to the goal covered, by the
/// estimate (what a real robot knows), twice a second of robot time.
class ProgressBar final : public behavior::MissionObserver {
 public:
  ProgressBar(const Pose2& start, bool enabled) : start_(start.x_m, start.y_m), enabled_(enabled) {}
  void onCycle(const behavior::CycleRecord& c) override {
    if (!enabled_ || static_cast<int>(c.time_s * 10) % 5 != 0) return;
    const double start_distance = (c.goal_m - start_).norm();
    const double left = std::hypot(c.goal_m.x() - c.estimated.x_m, c.goal_m.y() - c.estimated.y_m);
    const double done = std::clamp(1.0 - left / std::max(start_distance, 1e-6), 0.0, 1.0);
    const int bars = static_cast<int>(done * 30);
    fmt::print(stderr, "\r[{:<30}] {:3.0f}%  t {:6.1f} s  {:5.2f} m to go  {:<9}", std::string(bars, '#'), 100 * done,
               c.time_s, left, c.layer);
  }
  void finish() const {
    if (enabled_) fmt::print(stderr, "\n");
  }

 private:
  Eigen::Vector2d start_;
  bool enabled_;
};

void runRun(const RunArgs& a) {
  // Everything that can be wrong with the input is checked before the run and before DIR exists.
  const sim::World world = sim::loadWorld(a.world);
  behavior::MissionOptions o = mission::defaultMissionOptions();
  o.goal.threshold_m = a.goal_threshold_m;
  o.goal.arrival_m = std::min(o.goal.arrival_m, a.goal_threshold_m);
  o.survive.time_limit_s = a.time_limit_s;
  o.declination_rad = world.magnetic_declination_rad;
  mission::applyRobotConfig(o, a.config, a.estimator, a.complex);
  if (!a.goal.empty() && !a.goal_pixel.empty()) throw Error("give --goal or --goal-pixel, not both");
  const bool serve = !a.serve.empty();
  if (!serve && !a.token.empty()) throw Error("--token is for --serve: give --serve ADDR:PORT too");
  if (!(a.speed > 0 && a.speed <= 100)) throw Error(fmt::format("--speed {}: must be in (0, 100]", a.speed));
  // Served, the robot is driven from the page: it waits for a goal unless one is given, and waits for
  // the next after reaching one; no time limit unless one is given.
  std::optional<Eigen::Vector2d> goal;
  if (!serve) goal = world.goal;
  if (serve) {
    o.wait_for_goals = true;
    if (!a.time_limit_given) o.survive.time_limit_s = 1e9;
  }
  if (!a.goal.empty()) goal = parsePoint(a.goal, "--goal");
  if (!a.goal_pixel.empty()) {
    const auto [u, v] = parsePixel(a.goal_pixel);
    goal = mission::goalFromPixel(world, o, u, v, a.seed);
    fmt::print("goal from pixel ({}, {}): world ({:.2f}, {:.2f})\n", u, v, goal->x(), goal->y());
  }
  if (goal) mission::requireFreeSpot(world, *goal, a.goal_pixel.empty() ? "--goal" : "--goal-pixel");
  std::optional<viewer::LiveViewOptions> view_options;
  if (serve) {
    view_options.emplace();
    view_options->address = viewer::parseServeAddress(a.serve);
    view_options->token = a.token;
    view_options->title = world.name;
    const sim::TopView top = sim::drawTopView(world, 60.0);
    view_options->backdrop = viewer::Backdrop{top.image, top.px_per_m, top.x0_m, top.y0_m};
    view_options->check_goal = [&world](const Eigen::Vector2d& g) -> std::string {
      try {
        mission::requireFreeSpot(world, g, "goal");
      } catch (const Error& e) {
        return e.what();
      }
      return "";
    };
  }
  const std::filesystem::path dir(a.out);

  fmt::print("mission in world '{}' ({}): start ({:.2f}, {:.2f}), {}, seed {}\n", world.name, world.source, world.start.x_m,
             world.start.y_m, goal ? fmt::format("goal ({:.2f}, {:.2f})", goal->x(), goal->y()) : "waiting for a goal from the page",
             a.seed);
  behavior::MissionControl control(/*pixel_goals=*/serve);  // the page's clicks on the image
  std::unique_ptr<viewer::LiveView> live;  // bound before DIR is made: a port in use leaves nothing behind
  if (view_options) live = std::make_unique<viewer::LiveView>(control, std::move(*view_options));
  std::unique_ptr<viewer::FoxgloveBridge> foxglove;
  if (!a.foxglove.empty()) foxglove = std::make_unique<viewer::FoxgloveBridge>(viewer::parseServeAddress(a.foxglove));
  mission::FrameWriter frames(dir);
  ProgressBar progress(world.start, isatty(STDERR_FILENO) != 0 && !serve);
  InterruptStop interrupt(control);
  mission::RealTimePacer pacer(a.speed);
  std::vector<behavior::MissionObserver*> observers{&progress, &frames, &interrupt};
  std::function<void(double, const Pose3&)> on_truth;
  if (foxglove) {
    observers.push_back(foxglove.get());
    fmt::print("Foxglove WebSocket: {} (Foxglove Studio: Open connection, Foxglove WebSocket)\n", foxglove->url());
    std::fflush(stdout);
  }
  if (live) {
    observers.push_back(live.get());
    on_truth = [&live](double t, const Pose3& p) { live->onTruth(t, p); };
    fmt::print("live view: {}\n", live->url());
    std::fflush(stdout);
  }
  if (live || foxglove) observers.push_back(&pacer);  // watched: at the wall clock's pace
  const mission::MissionOutcome m = mission::simulateMission(
      world, goal, o,
      mission::SimulatedMissionOptions{.seed = a.seed, .keep_track = true, .observers = observers, .control = &control,
                                       .on_truth = on_truth});
  progress.finish();
  mission::writeRunReport(dir, mission::RunReport{world, a.seed, o, a.config, m, frames.files()});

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
  cmd->add_option_function<double>(
         "--time-limit", [a](double t) { a->time_limit_s = t, a->time_limit_given = true; },
         "simulated seconds before the survive layer stops the mission (default 600; none with --serve)");
  cmd->add_option("--estimator", a->estimator, kEstimatorHelp)
      ->capture_default_str();
  addComplexPositioningFlags(*cmd, a->complex, /*trend_by_default=*/true);
  addRobotConfigFlag(*cmd, a->config);
  cmd->add_option("--out", a->out, "output directory")->capture_default_str();
  cmd->add_option("--serve", a->serve,
                  "serve the live view at [ADDR:]PORT (e.g. 8080 or 127.0.0.1:8080; 0 = a free port): watch, and send goals "
                  "by a click; the robot waits for a goal, and after each the next");
  cmd->add_option("--token", a->token, "--serve: a token every request must carry (needed for a non-loopback address)");
  cmd->add_option("--speed", a->speed, "--serve, --foxglove: robot seconds per wall second")->capture_default_str();
  cmd->add_option("--foxglove", a->foxglove,
                  "also stream over Foxglove's WebSocket protocol at [ADDR:]PORT (e.g. 8765; loopback only): "
                  "/camera/left, /pose, /map");
  cmd->callback([a] { runRun(*a); });
}

}  // namespace stereonav::app
