// stereonav fault-matrix: every fault kind at two severities against the same worlds (docs/faults.md).
#include <cstdio>

#include <fmt/format.h>

#include "cli_flags.hpp"
#include "commands.hpp"
#include "stereonav/core/parallel.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/mission/fault_matrix.hpp"
#include "stereonav/mission/setup.hpp"
#include "stereonav/sim/random_world.hpp"

namespace stereonav::app {
namespace {

struct FaultMatrixArgs {
  std::string worlds = "random:1..20", out = "stereonav-fault-matrix";
  std::string kinds, severity = "both";
  int jobs = 0;
  std::string estimator = mission::kMissionEstimator, config, matcher = "sad", planner = "global";
};

void runFaultMatrixCommand(const FaultMatrixArgs& a) {
  const std::vector<mission::FaultCase> cases = mission::selectFaultCases(mission::faultMatrixCases(), a.kinds, a.severity);
  const std::vector<mission::BenchMission> worlds = mission::benchMissions(a.worlds);
  const int jobs = resolveJobs(a.jobs);
  behavior::MissionOptions options = mission::defaultMissionOptions();
  options.perception.matcher.kind = mission::parseMatcherKind(a.matcher);
  mission::applyPlannerName(options, a.planner);
  mission::applyRobotConfig(options, a.config, a.estimator, options.complex);
  io::ensureDirectory(a.out);
  fmt::print("{} cases x {} worlds = {} missions on {} thread{}\n", cases.size(), worlds.size(), cases.size() * worlds.size(),
             jobs, jobs == 1 ? "" : "s");
  const auto progress = [](std::size_t done, std::size_t total, const mission::FaultMissionRow& r) {
    fmt::print("[{:>4}/{}] {:<18} {:<4} {:<14} {:<12} goal error {:.3f} m, positioning error {:.3f} m\n", done, total, r.fault,
               r.severity, r.row.world, r.error.empty() ? std::string(behavior::toString(r.row.status)) : "crash: " + r.error,
               r.row.goal_error_m, r.row.est_error_m);
    std::fflush(stdout);  // progress shows in a log file as it happens
  };
  const std::vector<mission::FaultMissionRow> rows = mission::runFaultMatrix(worlds, cases, options, jobs, progress);
  const std::vector<mission::FaultCell> cells = mission::summarizeFaultMatrix(rows, cases);
  mission::writeFaultMatrix(a.out, rows, cells, a.worlds);
  fmt::print("\n{:<18} {:<5} {:>8} {:>10} {:>6} {:>6} {:>10}  {}\n", "fault", "sev.", "success", "collisions", "NaN", "crash",
             "est. error", "ended");
  for (const mission::FaultCell& c : cells) {
    fmt::print("{:<18} {:<5} {:>7.0f}% {:>10} {:>6} {:>6} {:>8.3f} m  {}\n", c.fault, c.severity, 100 * c.success_rate,
               c.collisions, c.nan_poses, c.crashes, c.median_est_error_m, c.statuses);
  }
  fmt::print("wrote {}/{{missions.csv,matrix.csv,matrix.json,matrix.png}}\n", a.out);
}

}  // namespace

void registerFaultMatrix(CLI::App& app) {
  auto a = std::make_shared<FaultMatrixArgs>();
  CLI::App* cmd = app.add_subcommand("fault-matrix", "every fault kind at two severities in the same worlds: what each does to a mission");
  cmd->add_option("--worlds", a->worlds, std::string(sim::kRandomWorldsSyntax) + ", or worlds separated by commas")->capture_default_str();
  cmd->add_option("--kinds", a->kinds, "only these fault kinds, comma-separated (default: all): " + robot::faultKindNames());
  cmd->add_option("--severity", a->severity, "low, high or both")->capture_default_str();
  cmd->add_option("--jobs", a->jobs, "missions at a time (0 = one per core)")->capture_default_str();
  cmd->add_option("--estimator", a->estimator, mission::kEstimatorHelp)->capture_default_str();
  cmd->add_option("--matcher", a->matcher, mission::kMatcherHelp)->capture_default_str();
  cmd->add_option("--planner", a->planner, mission::kPlannerHelp)->capture_default_str();
  addRobotConfigFlag(*cmd, a->config);
  cmd->add_option("--out", a->out, "output directory")->capture_default_str();
  cmd->callback([a] { runFaultMatrixCommand(*a); });
}

}  // namespace stereonav::app
