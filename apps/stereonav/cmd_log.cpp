// stereonav replay | log info: a recorded run played back through the stack, and what a log holds.
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "cli_flags.hpp"
#include "commands.hpp"
#include "run_setup.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/json.hpp"
#include "stereonav/log/recorder.hpp"
#include "stereonav/log/replay.hpp"
#include "stereonav/mission/report.hpp"
#include "stereonav/sim/ground_truth.hpp"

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
    return sim::Collision{0.0, Eigen::Vector2d(p.x_m, p.y_m), it->second};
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
  std::string log, out = "stereonav-replay", estimator, config;
  std::optional<double> goal_threshold_m;
  positioning::ComplexOptions complex = behavior::missionComplexOptions();
  bool complex_given = false;
};

void runReplay(const ReplayArgs& r) {
  const log::LogPlayer player(r.log);
  RunArgs a = runArgsFromInfo(player.metadata(log::kRunMetadata), r.log);
  // Other options than the recording's: where the decisions part is what the replay shows.
  if (!r.estimator.empty()) a.estimator = r.estimator;
  if (!r.config.empty()) a.config = r.config, a.config_yaml.clear();
  if (r.goal_threshold_m) a.goal_threshold_m = *r.goal_threshold_m;
  if (r.complex_given) a.complex = r.complex;
  const RunSetup setup = prepareRun(a);
  const std::filesystem::path dir(r.out);
  fmt::print("replaying {} ({} sensor frames, {:.1f} s): world '{}', seed {}, {}\n", r.log, player.steps().size(),
             player.steps().back().sensors.frame.time_s, setup.world.name, a.seed,
             positioning::toString(setup.options.estimator));
  behavior::MissionControl control(false);
  log::ReplayRobotIO io(player, control, /*skip_first_goal=*/setup.goal.has_value());
  const RecordedTruth truth(player, io);
  mission::FrameWriter frames(dir);
  PoseComparison poses(player.estimates());
  mission::MissionOutcome m =
      mission::runMission(io, setup.world.start, setup.goal, setup.options,
                          mission::MissionRun{.keep_track = true,
                                              .observers = {&frames, &poses},
                                              .control = &control,
                                              .truth = player.truth().empty() ? nullptr : &truth,
                                              .on_truth = {}});
  if (setup.goal) {
    sim::World w = setup.world;
    w.goal = *setup.goal;
    m.shortest_m = sim::shortestPathLength(w, sim::RobotGeometry{});
  }
  mission::writeRunReport(
      dir, mission::RunReport{&setup.world, setup.world.name, a.seed, setup.options, a.config, m, frames.files()});
  const log::ReplayComparison& c = io.comparison();
  const bool identical = c.commands_differing == 0 && poses.differing() == 0 && c.requests_differing == 0 &&
                         !c.ran_past_end && c.commands == static_cast<long long>(player.commands().size()) &&
                         poses.compared() == player.estimates().size();
  const auto opt = [](const std::optional<double>& t) { return t ? fmt::format("{:.2f}", *t) : std::string("null"); };
  io::writeFileAtomically(
      dir / "replay.json",
      fmt::format(
          "{{\n  \"log\": {},\n  \"identical\": {},\n  \"commands\": {},\n  \"recorded_commands\": {},\n"
          "  \"commands_differing\": {},\n  \"first_command_difference_s\": {},\n  \"first_command_difference\": {},\n"
          "  \"poses\": {},\n  \"recorded_poses\": {},\n  \"poses_differing\": {},\n  \"first_pose_difference_s\": "
          "{},\n"
          "  \"stereo_requests_differing\": {},\n  \"ran_past_end\": {}\n}}\n",
          io::jsonString(r.log), identical, c.commands, player.commands().size(), c.commands_differing,
          opt(c.first_difference_s), io::jsonString(c.first_difference), poses.compared(), player.estimates().size(),
          poses.differing(), opt(poses.first()), c.requests_differing, c.ran_past_end));
  printOutcome(m, setup.options);
  if (identical) {
    fmt::print("{:<22} identical to the recording: {} commands, {} poses bit for bit\n", "replay", c.commands,
               poses.compared());
  } else {
    fmt::print(
        "{:<22} parts from the recording: {} of {} commands differ (first at {} s: {}), {} of {} poses differ "
        "(first at {} s), {} stereo requests differ{}\n",
        "replay", c.commands_differing, c.commands, opt(c.first_difference_s), c.first_difference, poses.differing(),
        poses.compared(), opt(poses.first()), c.requests_differing,
        c.ran_past_end ? "; the stack wanted more than the log holds and was stopped at its end" : "");
  }
  fmt::print("wrote {}/{{report.json,report.md,trajectory.csv,map.png,replay.json,frames/}}\n", r.out);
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
  CLI::App* cmd = app.add_subcommand(
      "replay",
      "play a recorded run (run --record) back through the stack: the same report, and where the decisions part");
  cmd->add_option("log", r->log, "the MCAP log")->required();
  cmd->add_option("--out", r->out, "output directory")->capture_default_str();
  cmd->add_option("--estimator", r->estimator,
                  std::string("another positioning than the recording's: ") + mission::kEstimatorHelp);
  cmd->add_option("--config", r->config, "another robot config than the recording's");
  cmd->add_option_function<double>(
      "--goal-threshold", [r](double t) { r->goal_threshold_m = t; },
      "another goal threshold than the recording's [m]");
  addComplexPositioningFlags(*cmd, r->complex, /*trend_by_default=*/true);
  cmd->callback([r, cmd] {
    for (const char* flag : {"--averaging-distance", "--gate-deg", "--plain-mean"})
      if (cmd->count(flag) > 0) r->complex_given = true;
    runReplay(*r);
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
