// stereonav run: the whole system, start to goal, in the simulator or on a real robot, with a report a person can read.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>

#include "cli_flags.hpp"
#include "commands.hpp"
#include "interrupt.hpp"
#include "run_setup.hpp"
#include "stereonav/log/recorder.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/mission/report.hpp"
#include "stereonav/mission/setup.hpp"
#include "stereonav/mission/real_time_pacer.hpp"
#include "stereonav/mission/sim_view.hpp"
#include "stereonav/robot/serial_robot_io.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/sim/top_view.hpp"
#include "stereonav/viewer/foxglove_bridge.hpp"
#include "stereonav/viewer/live_view.hpp"
#include "stereonav/sim/random_world.hpp"

namespace stereonav::app {
namespace {

using mission::kEstimatorHelp;
using mission::kMatcherHelp;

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
  const RunSetup setup = prepareRun(a);
  const robot::FaultSpec faults = a.faults.spec();
  const sim::World& world = setup.world;
  const behavior::MissionOptions& o = setup.options;
  const std::optional<Eigen::Vector2d>& goal = setup.goal;
  const bool serve = !a.serve.empty();
  std::optional<viewer::LiveViewOptions> view_options;
  if (serve) {
    view_options.emplace();
    view_options->address = viewer::parseServeAddress(a.serve);
    view_options->token = a.token;
    view_options->title = world.name;
    if (!setup.devices) {  // a real robot's world file only frames its start and goal: no picture of it
      const sim::TopView top = sim::drawTopView(world, 60.0);
      view_options->backdrop = viewer::Backdrop{top.image, top.px_per_m, top.x0_m, top.y0_m};
    }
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
  // A real robot: the board's link is opened (and every problem with it reported) before DIR exists.
  std::unique_ptr<robot::SerialRobotIO> board;
  if (setup.devices) {
    robot::SerialRobotOptions so;
    so.port = setup.devices->port;
    so.odometry = o.odometry;
    so.declination_rad = o.declination_rad;
    board = std::make_unique<robot::SerialRobotIO>(so, nullptr);
    board->setCamera(robot::openStereoSource(setup.devices->camera,
                                             robot::StereoSourceOptions{.calib = setup.devices->calib, .max_skew_s = 0.02}));
    fmt::print("board at {}: firmware {}, protocol {}, {}-bit encoders, {} ticks/rev, watchdog {} ms; camera {}\n",
               so.port.path, board->board().firmware, board->board().version, board->board().encoder_bits,
               board->board().ticks_per_rev, board->board().watchdog_ms, board->camera()->describe());
  }
  std::unique_ptr<log::Recorder> recorder;  // LOG.tmp until the run ends
  if (!a.record.empty()) recorder = std::make_unique<log::Recorder>(a.record, runInfo(a, setup));
  mission::FrameWriter frames(dir);
  ProgressBar progress(world.start, isatty(STDERR_FILENO) != 0 && !serve);
  InterruptStop interrupt(control);
  mission::RealTimePacer pacer(a.speed);
  std::vector<behavior::MissionObserver*> observers{&progress, &frames, &interrupt};
  mission::SimulatedMissionOptions run{.seed = a.seed, .keep_track = true, .observers = {}, .control = &control,
                                       .on_truth = {}, .wrap_io = {}, .faults = faults};
  if (recorder) {
    observers.push_back(recorder.get());
    run.wrap_io = [&recorder](RobotIO& simulator) { return recorder->wrap(simulator); };
  }
  if (foxglove) {
    observers.push_back(foxglove.get());
    fmt::print("Foxglove WebSocket: {} (Foxglove Studio: Open connection, Foxglove WebSocket)\n", foxglove->url());
    std::fflush(stdout);
  }
  if (live) {
    observers.push_back(live.get());
    fmt::print("live view: {}\n", live->url());
    std::fflush(stdout);
  }
  if ((live || foxglove) && !board) observers.push_back(&pacer);  // watched: at the wall clock's pace (a board keeps its own)
  run.observers = observers;
  run.on_truth = [&live, &recorder](double t, const Pose3& p) {
    if (live) live->onTruth(t, p);
    if (recorder) recorder->truth(t, p);
  };
  mission::MissionOutcome m;
  if (board) {
    std::unique_ptr<robot::FaultyRobotIO> faulty;
    if (!faults.empty()) {
      faulty = std::make_unique<robot::FaultyRobotIO>(*board, faults, a.seed, o.odometry.wheel_base_m, board->board().encoder_bits);
    }
    RobotIO& sensed = faulty ? static_cast<RobotIO&>(*faulty) : *board;
    std::unique_ptr<RobotIO> recording = recorder ? recorder->wrap(sensed) : nullptr;
    m = mission::runMission(recording ? *recording : sensed, world.start, goal, o,
                            mission::MissionRun{.keep_track = true, .observers = observers, .control = &control,
                                                .truth = nullptr, .on_truth = {}});
    if (faulty) m.faults_injected = faulty->counts().total();
  } else {
    m = mission::simulateMission(world, goal, o, run);
  }
  progress.finish();
  // A real robot's report has no truth and no world under its map: the world file only framed the start and goal.
  mission::writeRunReport(dir, mission::RunReport{board ? nullptr : &world, world.name, a.seed, o, a.config, m,
                                                  frames.files()});
  if (board) {
    io::writeFileAtomically(dir / "link.json", board->countersJson());
    fmt::print("{:<22} {}\n", "link", board->report());
  }
  if (recorder) recorder->close(outcomeInfo(m));

  printOutcome(m, o);
  fmt::print("wrote {}/{{report.json,report.md,trajectory.csv,map.png,clearance.png,frames/}}{}\n", a.out,
             recorder ? fmt::format(" and {} ({} messages)", a.record, recorder->messages()) : "");
}

}  // namespace

void registerRun(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "the whole system, start to goal, with a report (§V): in the simulator, or on a robot (--robot serial)");
  cmd->add_option("--world", a->world, std::string("built-in world, a world file, or ") + sim::kRandomWorldSyntax)->capture_default_str();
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
  cmd->add_option("--matcher", a->matcher, kMatcherHelp)->capture_default_str();
  cmd->add_option("--planner", a->planner, mission::kPlannerHelp)->capture_default_str();
  addRobotConfigFlag(*cmd, a->config);
  addFaultFlags(*cmd, a->faults);
  cmd->add_option("--out", a->out, "output directory")->capture_default_str();
  cmd->add_option("--serve", a->serve,
                  "serve the live view at [ADDR:]PORT (e.g. 8080 or 127.0.0.1:8080; 0 = a free port): watch, and send goals "
                  "by a click; the robot waits for a goal, and after each the next");
  cmd->add_option("--token", a->token, "--serve: a token every request must carry (needed for a non-loopback address)");
  cmd->add_option("--speed", a->speed, "--serve, --foxglove: robot seconds per wall second")->capture_default_str();
  cmd->add_option("--record", a->record,
                  "record the run into an MCAP log (sensor frames, stereo pairs, commands, poses, plans, grids; "
                  "Foxglove Studio opens it, stereonav replay plays it back)");
  cmd->add_option("--robot", a->robot,
                  "sim (the simulator, in this process), or serial:PATH[@BAUD]: the sensor/motor board over a serial "
                  "line (docs/protocol.md; stereonav sim board emulates one); serial: the --config file's robot.port")
      ->capture_default_str();
  cmd->add_option("--camera", a->camera,
                  "a serial robot's stereo source: v4l2:/dev/video0,/dev/video1 | sbs:DEVICE | video:L.avi,R.avi | "
                  "files:DIR | sim:SOCKET (the board emulator's)");
  cmd->add_option("--calib", a->calib,
                  "--camera: the raw cameras' calibration (stereonav calibrate), or a KITTI calib.txt for rectified images");
  cmd->add_option("--foxglove", a->foxglove,
                  "also stream over Foxglove's WebSocket protocol at [ADDR:]PORT (e.g. 8765; loopback only): "
                  "/camera/left, /pose, /map");
  cmd->callback([a] { runRun(*a); });
}

}  // namespace stereonav::app
