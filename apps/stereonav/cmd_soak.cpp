// stereonav soak: a long patrol in the simulator, goal after goal, sampled every simulated minute:
// memory, cycle time, positioning error (docs/soak.md).
#include <cstdio>

#include <fmt/format.h>

#include "cli_flags.hpp"
#include "commands.hpp"
#include "interrupt.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/mission/patrol.hpp"
#include "stereonav/mission/setup.hpp"
#include "stereonav/sim/random_world.hpp"

namespace stereonav::app {
namespace {

struct SoakArgs {
  std::string world = "room", goals = "random", duration = "2h", out = "stereonav-soak";
  std::uint64_t seed = 1;
  double sample_period_s = 60;
  std::string estimator = mission::kMissionEstimator, config, matcher = "sad", planner = "global";
  bool no_map_fixes = false;
  bool require_clearance = false;
  positioning::ComplexOptions complex = behavior::missionComplexOptions();
  FaultFlags faults;
};

void runSoak(const SoakArgs& a) {
  // Every input is checked before DIR exists.
  mission::PatrolOptions patrol;
  patrol.goals = mission::parsePatrolGoals(a.goals, a.seed);
  patrol.duration_s = mission::parseDurationSeconds(a.duration);
  patrol.sample_period_s = a.sample_period_s;
  const sim::World world = sim::loadWorld(a.world);
  mission::checkPatrol(world, patrol);
  behavior::MissionOptions options = mission::defaultMissionOptions();
  options.perception.matcher.kind = mission::parseMatcherKind(a.matcher);
  mission::applyPlannerName(options, a.planner);
  mission::applyRobotConfig(options, a.config, a.estimator, a.complex);
  options.map_registration.enabled = !a.no_map_fixes;
  options.perception.require_clearance = a.require_clearance;
  const robot::FaultSpec faults = a.faults.spec();
  io::ensureDirectory(a.out);

  fmt::print("soak in world '{}' ({}): {} for {:.0f} simulated min, seed {}, {}\n", world.name, world.source,
             patrol.goals.waypoints.empty() ? "random goals" : fmt::format("{} waypoints", patrol.goals.waypoints.size()),
             patrol.duration_s / 60.0, a.seed, a.estimator);
  std::fflush(stdout);
  behavior::MissionControl control(/*pixel_goals=*/false);
  InterruptStop interrupt(control);
  mission::SimulatedMissionOptions run{.seed = a.seed, .keep_track = false, .observers = {&interrupt}, .control = &control,
                                       .on_truth = {}, .wrap_io = {}, .faults = faults};
  const auto progress = [](const mission::PatrolSample& s, double duration_s) {
    fmt::print("[{:>5.0f}/{:.0f} min] legs {:>4}  {:>7.1f} m  est. error {:.3f} m {:5.2f} deg  cycle {:5.2f} ms (worst {:5.1f})  "
               "RSS {:6.1f} MB  map fixes {:>5}  wall {:6.0f} s\n",
               s.time_s / 60.0, duration_s / 60.0, s.legs_reached, s.distance_m, s.est_error_m, s.heading_error_deg,
               s.mean_cycle_ms, s.worst_cycle_ms, s.rss_mb, s.map_fixes, s.wall_s);
    std::fflush(stdout);  // progress shows in a log file as it happens
  };
  const mission::PatrolOutcome p = mission::runPatrol(world, options, patrol, run, progress);
  mission::writePatrolReport(a.out, p, world, a.seed, a.estimator);
  const mission::PatrolTrend t = mission::patrolTrend(p.samples);
  fmt::print("\n{:<24} {}\n", "verdict", p.verdict());
  fmt::print("{:<24} {} of {} within 0.2 m in truth, {:.0f} m driven in {:.0f} simulated s ({:.0f} s wall)\n", "legs", p.legsSucceeded(),
             p.legs.size(), p.mission.path_length_m, p.mission.result.time_s, p.mission.wall_s);
  fmt::print("{:<24} {:.1f} -> {:.1f} MB ({:+.1f} %)\n", "resident memory", t.rss_first_mb, t.rss_last_mb, t.rss_growth_pct);
  fmt::print("{:<24} first 10 min {:.2f} ms, last 10 min {:.2f} ms ({:+.1f} %)\n", "stack time per cycle", t.cycle_first_ms,
             t.cycle_last_ms, t.cycle_change_pct);
  fmt::print("{:<24} worst {:.3f} m, {:.2f} deg; at the end {:.3f} m\n", "positioning error", t.max_est_error_m,
             t.max_heading_error_deg, p.mission.est_error_m);
  fmt::print("wrote {}/{{samples.csv,legs.csv,summary.json,soak.png,map.png}}\n", a.out);
  if (!p.passed()) throw Error(fmt::format("soak did not pass: {}", p.verdict()));
}

}  // namespace

void registerSoak(CLI::App& app) {
  auto a = std::make_shared<SoakArgs>();
  CLI::App* cmd = app.add_subcommand(
      "soak", "a long patrol in the simulator, goal after goal: memory, cycle time and positioning error over time");
  cmd->add_option("--world", a->world, std::string("built-in world, a world file, or ") + sim::kRandomWorldSyntax)->capture_default_str();
  cmd->add_option("--goals", a->goals,
                  "random (a new random goal after each), random:N (N legs, then stop) or X,Y;X,Y;... (a loop of waypoints)")
      ->capture_default_str();
  cmd->add_option("--duration", a->duration, "simulated time: 7200, 7200s, 120min or 2h")->capture_default_str();
  cmd->add_option("--sample-period", a->sample_period_s, "simulated seconds between samples")->capture_default_str();
  cmd->add_option("--seed", a->seed, "simulation seed (sensor noise, slip, the random goals)")->capture_default_str();
  cmd->add_option("--estimator", a->estimator, mission::kEstimatorHelp)->capture_default_str();
  addComplexPositioningFlags(*cmd, a->complex, /*trend_by_default=*/true);
  cmd->add_option("--matcher", a->matcher, mission::kMatcherHelp)->capture_default_str();
  cmd->add_option("--planner", a->planner, mission::kPlannerHelp)->capture_default_str();
  cmd->add_flag("--no-map-fixes", a->no_map_fixes, "do not fix the position on the world grid (map_registration.hpp; for comparisons)");
  cmd->add_flag("--require-clearance", a->require_clearance, kRequireClearanceHelp);
  addRobotConfigFlag(*cmd, a->config);
  addFaultFlags(*cmd, a->faults);
  cmd->add_option("--out", a->out, "output directory")->capture_default_str();
  cmd->callback([a] { runSoak(*a); });
}

}  // namespace stereonav::app
