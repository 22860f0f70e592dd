// stereonav bench-nav: many missions (one per thread at a time) and their statistics.
#include <fmt/format.h>

#include "cli_flags.hpp"
#include "commands.hpp"
#include "stereonav/core/parallel.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/mission/bench.hpp"
#include "stereonav/mission/setup.hpp"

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
};

void runBenchNav(const BenchArgs& a) {
  const std::vector<std::string> names = mission::expandWorlds(a.worlds);
  std::vector<sim::World> worlds;
  for (const auto& n : names) worlds.push_back(sim::loadWorld(n));  // every world readable before any mission
  const int jobs = resolveJobs(a.jobs);
  behavior::MissionOptions options = mission::defaultMissionOptions();
  options.perception.matcher.kind = mission::parseMatcherKind(a.matcher);
  mission::applyRobotConfig(options, a.config, a.estimator, options.complex);
  const std::filesystem::path dir(a.out);
  io::ensureDirectory(dir);
  fmt::print("{} missions on {} thread{}\n", worlds.size(), jobs, jobs == 1 ? "" : "s");
  const auto progress = [](std::size_t done, std::size_t total, const mission::BenchRow& row, const std::string& error) {
    const mission::MissionOutcome& m = row.outcome;
    fmt::print("[{:>3}/{}] {:<22} {:<12} goal error {:.3f} m  {:.1f} s sim / {:.1f} s wall\n", done, total, row.world,
               error.empty() ? std::string(behavior::toString(m.result.status)) : "error: " + error, m.goal_error_m,
               m.result.time_s, m.wall_s);
  };
  const std::vector<mission::BenchRow> rows = mission::runBench(names, worlds, options, jobs, progress);
  const mission::BenchSummary s = mission::summarizeBench(rows);
  mission::writeBenchReport(dir, rows, s, a.worlds, options, a.config);
  fmt::print("\n{:<26} {}\n{:<26} {:.1f} % (95 % interval {:.1f}-{:.1f} %, Wilson)\n{:<26} {}\n{:<26} {}\n{:<26} {}\n{:<26} {:.3f} m / {:.3f} m\n{:<26} {:.3f}\n"
             "{:<26} {:.2f} ms / {:.2f} ms\n",
             "missions", s.missions, "success rate", 100.0 * s.success_rate, 100.0 * s.success_ci95.lo,
             100.0 * s.success_ci95.hi, "collisions", s.collisions, "timeouts", s.timeouts,
             "unreachable", s.unreachable, "goal error median / p95", s.median_goal_error_m, s.p95_goal_error_m, "SPL", s.spl,
             "cycle mean / worst", s.mean_cycle_ms, s.worst_cycle_ms);
  fmt::print("wrote {}/{{results.csv,summary.json}}\n", a.out);
}

}  // namespace

void registerBenchNav(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand("bench-nav", "many missions in random worlds: success, collisions, goal error, SPL (§V)");
  cmd->add_option("--worlds", a->worlds, "random:FIRST..LAST[:easy|default|hard], or worlds separated by commas")
      ->capture_default_str();
  cmd->add_option("--jobs", a->jobs, "missions at a time (0 = one per core)")->capture_default_str();
  cmd->add_option("--estimator", a->estimator, kEstimatorHelp)
      ->capture_default_str();
  cmd->add_option("--matcher", a->matcher, kMatcherHelp)->capture_default_str();
  addRobotConfigFlag(*cmd, a->config);
  cmd->add_option("--out", a->out, "output directory")->capture_default_str();
  cmd->callback([a] { runBenchNav(*a); });
}

}  // namespace stereonav::app
