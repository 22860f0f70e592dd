// stereonav replay | view | log info: a recorded run played back through the stack (to a report, or
// to the live view's page with a time slider), and what a log holds.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include <fmt/format.h>

#include "cli_flags.hpp"
#include "commands.hpp"
#include "interrupt.hpp"
#include "run_setup.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/json.hpp"
#include "stereonav/log/recorder.hpp"
#include "stereonav/log/replay.hpp"
#include "stereonav/mission/report.hpp"
#include "stereonav/sim/ground_truth.hpp"
#include "stereonav/sim/top_view.hpp"
#include "stereonav/viewer/live_view.hpp"

namespace stereonav::app {
namespace {

/// A simulated recording's truth, at the replay's time.
class RecordedTruth final : public mission::TruthSource {
 public:
  RecordedTruth(const log::LogPlayer& log, const log::ReplayRobotIO& io) : log_(log), io_(io) {}
  Pose3 truePose() const override { return log_.truthAt(io_.time()).value_or(Pose3{}); }
  double distanceTravelled() const override {
    const auto& o = log_.metadata(log::kOutcomeMetadata);
    const auto it = o.find("path_length_m");
    return it == o.end() ? 0.0 : std::strtod(it->second.c_str(), nullptr);
  }
  std::optional<sim::Collision> collision() const override {
    const auto& o = log_.metadata(log::kOutcomeMetadata);
    const auto it = o.find("collision");
    if (it == o.end() || it->second.empty()) return std::nullopt;
    const Pose3 p = log_.truthAt(io_.time()).value_or(Pose3{});
    return sim::Collision{0.0, Eigen::Vector2d(p.x_m, p.y_m), it->second, ""};  // the kind is not logged
  }

 private:
  const log::LogPlayer& log_;
  const log::ReplayRobotIO& io_;
};

/// Compares every cycle's estimate with the recording's, bit for bit.
class PoseComparison final : public behavior::MissionObserver {
 public:
  explicit PoseComparison(const std::vector<log::TimedPose>& recorded) : recorded_(recorded) {}
  void onCycle(const behavior::CycleRecord& c) override {
    const auto same_pose = [](const Pose3& a, const Pose3& b) {
      return a.x_m == b.x_m && a.y_m == b.y_m && a.z_m == b.z_m && a.yaw_rad == b.yaw_rad &&
             a.pitch_rad == b.pitch_rad && a.roll_rad == b.roll_rad;
    };
    const bool same = index_ < recorded_.size() && recorded_[index_].time_s == c.time_s &&
                      same_pose(recorded_[index_].pose, c.estimated);
    ++index_;
    if (same) return;
    ++differing_;
    if (!first_) first_ = c.time_s;
  }
  std::size_t compared() const { return index_; }
  long long differing() const { return differing_; }
  std::optional<double> first() const { return first_; }

 private:
  const std::vector<log::TimedPose>& recorded_;
  std::size_t index_ = 0;
  long long differing_ = 0;
  std::optional<double> first_;
};

struct ReplayArgs {
  std::string log, estimator, config;
  std::optional<double> goal_threshold_m;
  positioning::ComplexOptions complex = behavior::missionComplexOptions();
  bool complex_given = false;
};

/// The recording's run, with the options a user changed for the replay.
RunArgs replayRunArgs(const ReplayArgs& r, const log::LogPlayer& player) {
  RunArgs a = runArgsFromInfo(player.metadata(log::kRunMetadata), r.log);
  // Other options than the recording's: where the decisions part is what the replay shows.
  if (!r.estimator.empty()) a.estimator = r.estimator;
  if (!r.config.empty()) a.config = r.config, a.config_yaml.clear();
  if (r.goal_threshold_m) a.goal_threshold_m = *r.goal_threshold_m;
  if (r.complex_given) a.complex = r.complex;
  return a;
}

struct ReplayResult {
  mission::MissionOutcome outcome;
  bool identical = false;
  std::string summary;  ///< one line: identical, or where the decisions part
  std::string json;     ///< replay.json
};

/// Plays the log's sensor frames and stereo pairs through the stack and compares the commands and
/// poses with the recorded ones.
ReplayResult replayLog(const ReplayArgs& r, const log::LogPlayer& player, const RunSetup& setup,
                       behavior::MissionControl& control, std::vector<behavior::MissionObserver*> observers) {
  log::ReplayRobotIO io(player, control, /*skip_first_goal=*/setup.goal.has_value());
  const RecordedTruth truth(player, io);
  PoseComparison poses(player.estimates());
  observers.push_back(&poses);
  ReplayResult result;
  mission::MissionOutcome& m = result.outcome;
  m = mission::runMission(io, setup.world.start, setup.goal, setup.options,
                          mission::MissionRun{.keep_track = true,
                                              .observers = observers,
                                              .control = &control,
                                              .truth = player.truth().empty() ? nullptr : &truth,
                                              .on_truth = {}});
  if (setup.goal && !player.truth().empty()) {  // a simulated recording: the world is the robot's
    sim::World w = setup.world;
    w.goal = *setup.goal;
    m.shortest_m = sim::shortestPathLength(w, sim::RobotGeometry{});
  }
  const log::ReplayComparison& c = io.comparison();
  result.identical = c.commands_differing == 0 && poses.differing() == 0 && c.requests_differing == 0 &&
                     !c.ran_past_end && c.commands == static_cast<long long>(player.commands().size()) &&
                     poses.compared() == player.estimates().size();
  const auto opt = [](const std::optional<double>& t) { return t ? fmt::format("{:.2f}", *t) : std::string("null"); };
  result.json = fmt::format(
      "{{\n  \"log\": {},\n  \"identical\": {},\n  \"commands\": {},\n  \"recorded_commands\": {},\n"
      "  \"commands_differing\": {},\n  \"first_command_difference_s\": {},\n  \"first_command_difference\": {},\n"
      "  \"poses\": {},\n  \"recorded_poses\": {},\n  \"poses_differing\": {},\n  \"first_pose_difference_s\": "
      "{},\n"
      "  \"stereo_requests_differing\": {},\n  \"ran_past_end\": {}\n}}\n",
      io::jsonString(r.log), result.identical, c.commands, player.commands().size(), c.commands_differing,
      opt(c.first_difference_s), io::jsonString(c.first_difference), poses.compared(), player.estimates().size(),
      poses.differing(), opt(poses.first()), c.requests_differing, c.ran_past_end);
  if (result.identical) {
    result.summary = fmt::format("identical to the recording: {} commands, {} poses bit for bit", c.commands,
                                 poses.compared());
  } else {
    result.summary = fmt::format(
        "parts from the recording: {} of {} commands differ (first at {} s: {}), {} of {} poses differ "
        "(first at {} s), {} stereo requests differ{}",
        c.commands_differing, c.commands, opt(c.first_difference_s), c.first_difference, poses.differing(),
        poses.compared(), opt(poses.first()), c.requests_differing,
        c.ran_past_end ? "; the stack wanted more than the log holds and was stopped at its end" : "");
  }
  return result;
}

std::string describeReplay(const ReplayArgs& r, const log::LogPlayer& player, const RunArgs& a, const RunSetup& setup) {
  return fmt::format("replaying {} ({} sensor frames, {:.1f} s): world '{}', seed {}, {}", r.log, player.steps().size(),
                     player.steps().back().sensors.frame.time_s, setup.world.name, a.seed,
                     positioning::toString(setup.options.estimator));
}

void runReplay(const ReplayArgs& r, const std::string& out) {
  const log::LogPlayer player(r.log);
  const RunArgs a = replayRunArgs(r, player);
  const RunSetup setup = prepareRun(a);
  const std::filesystem::path dir(out);
  fmt::print("{}\n", describeReplay(r, player, a, setup));
  behavior::MissionControl control(false);
  mission::FrameWriter frames(dir);
  const ReplayResult result = replayLog(r, player, setup, control, {&frames});
  // As run's: a real robot's recording has no world under its map (the world file only framed it).
  const sim::World* world = player.truth().empty() ? nullptr : &setup.world;
  mission::writeRunReport(dir, mission::RunReport{world, setup.world.name, a.seed, setup.options, a.config,
                                                  result.outcome, frames.files()});
  io::writeFileAtomically(dir / "replay.json", result.json);
  printOutcome(result.outcome, setup.options);
  fmt::print("{:<22} {}\n", "replay", result.summary);
  fmt::print("wrote {}/{{report.json,report.md,trajectory.csv,map.png,replay.json,frames/}}\n", out);
}

/// The recording's true pose under the view's world map (a simulated recording's).
class RecordedTruthTrack final : public behavior::MissionObserver {
 public:
  RecordedTruthTrack(viewer::LiveView& live, const log::LogPlayer& player) : live_(live), player_(player) {}
  void onCycle(const behavior::CycleRecord& c) override {
    if (const auto p = player_.truthAt(c.time_s)) live_.onTruth(c.time_s, *p);
  }

 private:
  viewer::LiveView& live_;
  const log::LogPlayer& player_;
};

/// The replay's progress on a terminal, once a second of robot time.
class ReplayProgress final : public behavior::MissionObserver {
 public:
  ReplayProgress(double duration_s, bool enabled) : duration_s_(duration_s), enabled_(enabled) {}
  void onCycle(const behavior::CycleRecord& c) override {
    if (!enabled_ || c.time_s - last_s_ < 1.0) return;
    last_s_ = c.time_s;
    fmt::print(stderr, "\rreplaying: {:6.1f} of {:.1f} s", c.time_s, duration_s_);
  }
  void finish() const {
    if (enabled_) fmt::print(stderr, "\n");
  }

 private:
  double duration_s_, last_s_ = -1e9;
  bool enabled_;
};

void runView(const ReplayArgs& r, const std::string& serve, const std::string& token) {
  const log::LogPlayer player(r.log);
  const RunArgs a = replayRunArgs(r, player);
  const RunSetup setup = prepareRun(a);
  const double duration_s = player.steps().back().sensors.frame.time_s;
  viewer::LiveViewOptions o;
  o.address = viewer::parseServeAddress(serve);
  o.token = token;
  o.title = setup.world.name;
  o.recorded = true;
  o.recorded_duration_s = duration_s;
  if (!player.truth().empty()) {  // recorded in the simulator: its top view under the map
    const sim::TopView top = sim::drawTopView(setup.world, 60.0);
    o.backdrop = viewer::Backdrop{top.image, top.px_per_m, top.x0_m, top.y0_m};
  }
  behavior::MissionControl control(false);
  viewer::LiveView live(control, std::move(o));
  InterruptStop interrupt(control);  // Ctrl-C during the replay ends it, and then the view
  fmt::print("{}\nlive view: {}\n", describeReplay(r, player, a, setup), live.url());
  std::fflush(stdout);
  RecordedTruthTrack truth(live, player);
  ReplayProgress progress(duration_s, isatty(STDERR_FILENO) != 0);
  const ReplayResult result = replayLog(r, player, setup, control, {&live, &truth, &progress, &interrupt});
  progress.finish();
  live.openTimeline("replay " + result.summary);
  fmt::print("{:<22} {}\nthe page's time slider seeks the recording; Ctrl-C ends the view\n", "replay", result.summary);
  std::fflush(stdout);
  while (!InterruptStop::interrupted()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
}

void addReplayOptions(CLI::App& cmd, ReplayArgs& r) {
  cmd.add_option("log", r.log, "the MCAP log")->required();
  cmd.add_option("--estimator", r.estimator,
                 std::string("another positioning than the recording's: ") + mission::kEstimatorHelp);
  cmd.add_option("--config", r.config, "another robot config than the recording's");
  cmd.add_option_function<double>(
      "--goal-threshold", [&r](double t) { r.goal_threshold_m = t; },
      "another goal threshold than the recording's [m]");
  addComplexPositioningFlags(cmd, r.complex, /*trend_by_default=*/true);
}

/// The complex-positioning flags given on the command line replace the recording's.
void noticeComplexFlags(const CLI::App& cmd, ReplayArgs& r) {
  for (const char* flag : {"--averaging-distance", "--gate-deg", "--plain-mean"})
    if (cmd.count(flag) > 0) r.complex_given = true;
}

void runLogInfo(const std::string& path) {
  const log::LogPlayer player(path);
  const io::mcap::Summary& s = player.summary();
  const double duration_s = static_cast<double>(s.end_ns - s.start_ns) * 1e-9;
  fmt::print("{}: MCAP, {:.1f} MB, written by {}{}\n", path, static_cast<double>(s.file_bytes) / 1e6, s.library,
             s.profile.empty() ? "" : fmt::format(", profile {}", s.profile));
  fmt::print("  {} messages in {} chunks ({}), {:.2f} s from {:.2f} to {:.2f} s\n", s.messages, s.chunks,
             s.compression.empty() ? "uncompressed" : s.compression, duration_s, static_cast<double>(s.start_ns) * 1e-9,
             static_cast<double>(s.end_ns) * 1e-9);
  fmt::print("  {:<18} {:<26} {:>8} {:>9}\n", "channel", "schema", "messages", "rate Hz");
  for (const auto& [id, ch] : s.channels) {
    const auto count = s.message_counts.count(id) ? s.message_counts.at(id) : 0;
    const auto schema = s.schemas.find(ch.schema_id);
    fmt::print("  {:<18} {:<26} {:>8} {:>9.1f}\n", ch.topic, schema == s.schemas.end() ? "-" : schema->second.name,
               count, duration_s > 0 ? static_cast<double>(count) / duration_s : 0.0);
  }
  for (const io::mcap::Metadata& md : s.metadata) {
    fmt::print("  {}:\n", md.name);
    for (const auto& [k, v] : md.values) {
      if (k.ends_with("_yaml")) {
        fmt::print("    {:<20} {}\n", k, v.empty() ? "(none)" : fmt::format("({} bytes of YAML)", v.size()));
      } else {
        fmt::print("    {:<20} {}\n", k, v.empty() ? "(none)" : v);
      }
    }
  }
}

}  // namespace

void registerReplay(CLI::App& app) {
  auto r = std::make_shared<ReplayArgs>();
  auto out = std::make_shared<std::string>("stereonav-replay");
  CLI::App* cmd = app.add_subcommand(
      "replay",
      "play a recorded run (run --record) back through the stack: the same report, and where the decisions part");
  addReplayOptions(*cmd, *r);
  cmd->add_option("--out", *out, "output directory")->capture_default_str();
  cmd->callback([r, out, cmd] {
    noticeComplexFlags(*cmd, *r);
    runReplay(*r, *out);
  });
}

void registerView(CLI::App& app) {
  auto r = std::make_shared<ReplayArgs>();
  auto serve = std::make_shared<std::string>("127.0.0.1:8080");
  auto token = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "view", "a recorded run (run --record) in the live view's page, with a time slider: replayed through the "
              "stack, every moment kept");
  addReplayOptions(*cmd, *r);
  cmd->add_option("--serve", *serve, "serve the page at [ADDR:]PORT (0 = a free port)")->capture_default_str();
  cmd->add_option("--token", *token, "a token every request must carry (needed for a non-loopback address)");
  cmd->callback([r, serve, token, cmd] {
    noticeComplexFlags(*cmd, *r);
    runView(*r, *serve, *token);
  });
}

void registerLog(CLI::App& app) {
  CLI::App* log = app.add_subcommand("log", "MCAP logs of runs");
  log->require_subcommand(1);
  auto path = std::make_shared<std::string>();
  CLI::App* info =
      log->add_subcommand("info", "a log's channels, counts, duration, and what robot and config recorded it");
  info->add_option("log", *path, "the MCAP log")->required();
  info->callback([path] { runLogInfo(*path); });
}

}  // namespace stereonav::app
