// stereonav bench-nav: many missions (one per thread at a time) and their statistics.
#include <cstdio>

#include <fmt/format.h>

#include "cli_flags.hpp"
#include "commands.hpp"
#include "stereonav/core/parallel.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/mission/bench.hpp"
#include "stereonav/mission/setup.hpp"
#include "stereonav/sim/random_world.hpp"

namespace stereonav::app {
namespace {

using mission::kEstimatorHelp;
using mission::kMatcherHelp;
using mission::kMissionEstimator;

struct BenchArgs {
  std::string worlds = "random:1..20", out = "stereonav-bench-nav";
  int jobs = 0;
  std::string estimator = kMissionEstimator, config;
  std::string matcher = "sad";
  std::string planner = "global";
  bool no_map_fixes = false;
  bool no_pair_check = false;
  bool no_side_steps = false, require_clearance = false;
  bool no_moving_tracker = false, no_watch_between_paces = false, backup_checks_tracks = false, near_cone = false;
  bool no_look_at_lost = false;
  std::string shard;
  FaultFlags faults;
};

struct MergeArgs {
  std::vector<std::string> dirs;
  std::string out = "stereonav-bench-nav";
};

void printSummary(const mission::BenchSummary& s, const std::string& out) {
  fmt::print("\n{:<26} {}\n{:<26} {:.1f} % (95 % interval {:.1f}-{:.1f} %, Wilson)\n{:<26} {}\n{:<26} {}\n{:<26} {}\n{:<26} {:.3f} m / {:.3f} m\n{:<26} {:.3f}\n"
             "{:<26} {:.2f} ms / {:.2f} ms\n",
             "missions", s.missions, "success rate", 100.0 * s.success_rate, 100.0 * s.success_ci95.lo,
             100.0 * s.success_ci95.hi, "collisions", s.collisions, "timeouts", s.timeouts,
             "unreachable", s.unreachable, "goal error median / p95", s.median_goal_error_m, s.p95_goal_error_m, "SPL", s.spl,
             "cycle mean / worst", s.mean_cycle_ms, s.worst_cycle_ms);
  if (s.person_collisions + s.person_stops_standing + s.person_stops_moving > 0) {
    fmt::print("{:<26} {} of the collisions; {} stopped at the robot standing, {} at it moving\n", "people", s.person_collisions,
               s.person_stops_standing, s.person_stops_moving);
  }
  fmt::print("wrote {}/{{results.csv,summary.json}}\n", out);
}

void runBenchNav(const BenchArgs& a) {
  const mission::BenchShard shard = a.shard.empty() ? mission::BenchShard{} : mission::parseShard(a.shard);
  const robot::FaultSpec faults = a.faults.spec();
  const std::vector<mission::BenchMission> missions = mission::benchMissions(a.worlds, shard, faults);
  const int jobs = resolveJobs(a.jobs);
  behavior::MissionOptions options = mission::defaultMissionOptions();
  options.perception.matcher.kind = mission::parseMatcherKind(a.matcher);
  mission::applyPlannerName(options, a.planner);
  mission::applyRobotConfig(options, a.config, a.estimator, options.complex);
  options.map_registration.enabled = !a.no_map_fixes;
  options.check_pair_sync = !a.no_pair_check;
  options.perception.obstacles.steps_across_rows = !a.no_side_steps;
  options.perception.require_clearance = a.require_clearance;
  if (a.no_moving_tracker) options.moving_tracker.enabled = false;
  if (a.no_watch_between_paces) behavior::watchForPeople(options, false);
  if (a.backup_checks_tracks) behavior::checkBackUpsForTracks(options);
  if (a.near_cone) behavior::nearCone(options);
  if (a.no_look_at_lost) behavior::lookForStandingPeople(options, false);
  const std::filesystem::path dir(a.out);
  io::ensureDirectory(dir);
  fmt::print("{} missions{} on {} thread{}\n", missions.size(),
             shard.whole() ? "" : fmt::format(" (shard {}/{} of {})", shard.index, shard.count, mission::expandWorlds(a.worlds).size()),
             jobs, jobs == 1 ? "" : "s");
  const auto progress = [](std::size_t done, std::size_t total, const mission::BenchRow& row, const std::string& error) {
    fmt::print("[{:>3}/{}] {:<22} {:<12} goal error {:.3f} m  {:.1f} s sim / {:.1f} s wall\n", done, total, row.world,
               error.empty() ? std::string(behavior::toString(row.status)) : "error: " + error, row.goal_error_m,
               row.time_s, row.wall_s);
    std::fflush(stdout);  // progress shows in a log file (a batch job's) as it happens
  };
  const std::vector<mission::BenchRow> rows = mission::runBench(missions, options, jobs, progress);
  const mission::BenchSummary s = mission::summarizeBench(rows);
  mission::writeBenchReport(dir, rows, s, mission::BenchSetup::of(a.worlds, options, a.config, shard, faults));
  printSummary(s, a.out);
}

void runMerge(const MergeArgs& a) {
  std::vector<std::filesystem::path> dirs(a.dirs.begin(), a.dirs.end());
  const mission::MergedBench merged = mission::mergeBenchShards(dirs);
  const mission::BenchSummary s = mission::summarizeBench(merged.rows);
  mission::writeBenchReport(a.out, merged.rows, s, merged.setup);
  fmt::print("merged {} shards of --worlds {}", dirs.size(), merged.setup.worlds_spec);
  printSummary(s, a.out);
}

}  // namespace

void registerBenchNav(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand("bench-nav", "many missions in random worlds: success, collisions, goal error, SPL (§V)");
  cmd->add_option("--worlds", a->worlds, std::string(sim::kRandomWorldsSyntax) + ", or worlds separated by commas")
      ->capture_default_str();
  cmd->add_option("--jobs", a->jobs, "missions at a time (0 = one per core)")->capture_default_str();
  cmd->add_option("--estimator", a->estimator, kEstimatorHelp)
      ->capture_default_str();
  cmd->add_option("--matcher", a->matcher, kMatcherHelp)->capture_default_str();
  cmd->add_option("--planner", a->planner, mission::kPlannerHelp)->capture_default_str();
  cmd->add_flag("--no-map-fixes", a->no_map_fixes, "do not fix the position on the world grid (map_registration.hpp; for comparisons)");
  cmd->add_flag("--no-pair-check", a->no_pair_check,
                "use every stereo pair that sees, without checking that its two images are of one moment (pair_sync.hpp; for comparisons)");
  cmd->add_flag("--no-side-steps", a->no_side_steps, kNoSideStepsHelp);
  cmd->add_flag("--require-clearance", a->require_clearance, kRequireClearanceHelp);
  cmd->add_flag("--no-moving-tracker", a->no_moving_tracker,
                "do not track what moves, nor plan round it where the camera cannot see it (moving_tracker.hpp, docs/planning.md; "
                "for comparisons; a robot config's moving_tracker: false does the same)");
  cmd->add_flag("--no-watch-between-paces", a->no_watch_between_paces,
                "turn off the settings for a robot among people, on by default: looking at the stereo pairs between the paces "
                "for something coming into the way, tracking a person nearer than the floor in view, giving way to what moves "
                "(docs/planning.md; for comparisons; a robot config's watch_between_paces: false does the same)");
  cmd->add_flag("--backup-checks-tracks", a->backup_checks_tracks,
                "no back-up into a track seen standing behind the robot, nor into one that ended so in the last 60 s "
                "(off by default; docs/planning.md, \"Backing up\"; for comparisons)");
  cmd->add_flag("--near-cone", a->near_cone,
                "stamp a track last seen nearer than the floor in view as the cone to the robot, and do not count recovery "
                "steps blocked only by what moves towards giving up (off by default; docs/planning.md, \"The held-out crowd "
                "worlds\"; for comparisons)");
  cmd->add_flag("--no-look-at-lost", a->no_look_at_lost,
                "do not look, before driving on, where a person last seen standing within 1.2 m of the robot stood "
                "(docs/planning.md, \"Looking where people stood\"; for comparisons; a robot config's "
                "look_where_people_stood: false does the same)");
  addRobotConfigFlag(*cmd, a->config);
  addFaultFlags(*cmd, a->faults);
  cmd->add_option("--shard", a->shard,
                  "K/N: run only shard K of N (missions i with i mod N = K-1, seeds as in the whole run); "
                  "combine the shards with bench-nav merge (docs/cluster.md)");
  cmd->add_option("--out", a->out, "output directory")->capture_default_str();
  auto m = std::make_shared<MergeArgs>();
  CLI::App* merge = cmd->add_subcommand("merge", "combine the shards' results and summary, exactly as one run would have written them");
  merge->add_option("DIRS", m->dirs, "the shards' --out directories, every shard of one run once")->required();
  merge->add_option("--out", m->out, "output directory")->capture_default_str();
  merge->callback([m] { runMerge(*m); });
  cmd->callback([a, merge] {
    if (!merge->parsed()) runBenchNav(*a);
  });
}

}  // namespace stereonav::app
