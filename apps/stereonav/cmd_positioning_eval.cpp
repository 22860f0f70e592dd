// stereonav positioning-eval --world W [--route square:S|FILE] [--seeds N] --out DIR: dead reckoning,
// compass alone, complex positioning and the EKF, fed the same simulated sensors, against the truth.
#include <fmt/format.h>

#include "cli_flags.hpp"
#include "commands.hpp"
#include "stereonav/eval/positioning_eval.hpp"

namespace stereonav::app {
namespace {

struct EvalArgs {
  eval::PositioningEvalOptions options;
  std::string out;
};

void runEval(const EvalArgs& args) {
  const eval::PositioningEvalOptions& a = args.options;
  const eval::PositioningEvalSummary s = eval::runPositioningEval(a, args.out);
  fmt::print("positioning on world '{}', route {}, {} seeds, {:.1f} m each on average{}\n", s.world, a.route, a.seeds,
             s.mean_distance_m, s.collisions ? fmt::format(" ({} runs ended in a collision)", s.collisions) : "");
  fmt::print("{:<16} {:>14} {:>19} {:>16} {:>15}\n", "estimator", "final error m", "% distance (± s.e.)", "mean heading deg",
             "max heading deg");
  for (const eval::EstimatorErrors& e : s.estimators) {
    fmt::print("{:<16} {:>14.3f} {:>11.2f}% ± {:.2f} {:>16.2f} {:>15.1f}\n", toString(e.kind), e.final_error_m, e.error_pct,
               e.error_pct_standard_error, e.mean_heading_error_deg, e.max_heading_error_deg);
  }
  if (a.visual) {
    const double share = static_cast<double>(s.frames_measured) / static_cast<double>(std::max(1LL, s.frames));
    fmt::print("complex_vo, ekf_vo: the camera measured {:.1f} % of {} frames ({} s apart, head tilted {} deg)\n", 100.0 * share,
               s.frames, a.frame_interval_s, a.tilt_deg);
  }
  if (a.oracle_iron_deg) {
    const double share = static_cast<double>(s.compass_withheld) / static_cast<double>(std::max(1LL, s.compass_readings));
    fmt::print("oracle: {:.1f} % of the compass readings, those the simulator's iron turns by more than {} deg, were withheld from "
               "complex, EKF{} (a diagnostic: no estimator can know this)\n",
               100.0 * share, *a.oracle_iron_deg, a.visual ? ", complex_vo and ekf_vo" : "");
  }
  fmt::print("wrote {}/{{{}..{}.csv,summary.json,tracks.png}}\n", args.out, a.first_seed, a.first_seed + a.seeds - 1);
}

}  // namespace

void registerPositioningEval(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand("positioning-eval", "dead reckoning, compass, complex positioning and EKF vs ground truth (§II)");
  cmd->add_option("--world", a->options.world, "built-in world or world file")->capture_default_str();
  cmd->add_option("--route", a->options.route, "square:SIDE (repeated to --min-distance) or a commands CSV")->capture_default_str();
  cmd->add_option("--seeds", a->options.seeds, "number of seeded runs")->capture_default_str();
  cmd->add_option("--first-seed", a->options.first_seed, "seed of the first run")->capture_default_str();
  cmd->add_option("--min-distance", a->options.min_distance_m, "square routes: repeat to at least this distance [m]")->capture_default_str();
  cmd->add_option("--out", a->out, "output directory")->required();
  cmd->add_option("--jobs", a->options.jobs, "seeds at a time (0 = one per core)")->capture_default_str();
  cmd->add_flag("--visual", a->options.visual, "also complex_vo and ekf_vo: complex positioning and the EKF with the camera's heading changes (stereo visual odometry)");
  cmd->add_option("--frame-interval", a->options.frame_interval_s, "--visual: seconds between stereo frames")->capture_default_str()->check(CLI::Range(0.01, 5.0));
  cmd->add_option("--tilt", a->options.tilt_deg, "--visual: the head's tilt [deg, > 0 looks down]")->capture_default_str()->check(CLI::Range(-30.0, 60.0));
  cmd->add_option("--oracle-iron-deg", a->options.oracle_iron_deg,
                  "diagnostic: withhold from complex and EKF the compass readings the simulator knows iron turns by more than this [deg] "
                  "(the bound for any iron detector)")
      ->check(CLI::Range(0.1, 180.0));
  addRobotErrorFlags(*cmd, a->options.errors);
  addComplexPositioningFlags(*cmd, a->options.complex, /*trend_by_default=*/false);
  addRobotConfigFlag(*cmd, a->options.config);  // (its estimator key is not used: all four are compared)
  cmd->callback([a] { runEval(*a); });
}

}  // namespace stereonav::app
