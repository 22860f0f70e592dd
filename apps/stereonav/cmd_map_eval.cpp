// stereonav map-eval: local grids from rendered frames against the simulator's true traversability.

#include <fmt/format.h>

#include "cli_flags.hpp"
#include "commands.hpp"
#include "stereonav/eval/map_eval.hpp"
#include "stereonav/sim/world.hpp"

namespace stereonav::app {

namespace {

struct EvalArgs {
  std::vector<std::string> worlds;
  std::string out;
  eval::MapEvalOptions options;
};

void runMapEval(EvalArgs a) {
  if (a.worlds.empty()) a.worlds = {"room", "corridor", "table_ramp", "ferrous"};
  a.options.validate();
  const eval::MapEvalOptions& o = a.options;
  for (const auto& w : a.worlds) (void)sim::loadWorld(w);  // every world readable before the long part
  fmt::print("{} poses x {} seeds per world, tilt {:.0f} deg, pan within +-{:.0f} deg, cells of {:.0f} cm within {:.1f} m ahead\n",
             o.poses, o.seeds, o.tilt_deg, o.max_pan_deg, 100 * o.pipeline.window.cell_m, o.pipeline.window.range_m);
  fmt::print("{:<12} {:>6} {:>9} {:>7} {:>11} {:>9} {:>9} {:>9} {:>10} {:>10} {:>11} {:>8}\n", "world", "frames", "recall", "misses",
             "recall-obst", "missed", "false", "unknown", "recall=1c", "false=1c", "recall-left", "ms/frame");
  eval::MapTally total;
  std::vector<std::pair<std::string, eval::MapTally>> per_world;
  auto line = [](const std::string& name, const eval::MapTally& t) {
    fmt::print("{:<12} {:>6} {:>9.4f} {:>7} {:>11.4f} {:>9.4f} {:>9.4f} {:>9.3f} {:>10.4f} {:>10.4f} {:>11.4f} {:>8.1f}\n", name,
               t.frames, t.recall(), fmt::format("{}/{}", t.misses(), t.obstacles), eval::MapTally::ratio(t.found_obstacle, t.obstacles),
               eval::MapTally::ratio(t.missed_as_passable, t.obstacles), t.falseRate(), t.unknownShare(), eval::MapTally::ratio(t.found_exact, t.obstacles),
               eval::MapTally::ratio(t.false_exact, t.free), eval::MapTally::ratio(t.found_left_view, t.obstacles_left_view), t.time_sum.total() / t.frames);
  };
  for (const auto& w : a.worlds) {
    eval::MapTally t = eval::evaluateMapWorld(w, o);
    line(w, t);
    total.add(t);
    per_world.emplace_back(w, std::move(t));
  }
  line("all", total);
  for (const auto& [name, t] : per_world) {
    if (t.low_tops == 0) continue;
    fmt::print("{}: {} visible cells under low tops ({} with the top out of view), {:.4f} made impassable, {:.4f} called Passable; "
               "recall with only the obstacles in view {:.4f}\n",
               name, t.low_tops, t.low_tops_unseen, eval::MapTally::ratio(t.low_tops_found, t.low_tops),
               eval::MapTally::ratio(t.low_tops_passable, t.low_tops), t.recallTopsInView());
  }
  fmt::print("visible: the stereo pair sees the cell's true points (the left view's, less those the right camera cannot see);\n"
             "recall: visible true-obstacle cells the map makes impassable (Obstacle, an obstacle's robot mask, or a frontier),\n"
             "        where the obstacle was in view, and every visible cell under a top lower than the body;\n"
             "recall-obst: by obstacle evidence only (Obstacle or its mask); missed: called Passable (the rest are Unknown);\n"
             "false: known free cells marked Obstacle with no true obstacle within one cell; '=1c': the same cell only;\n"
             "recall-left: recall with 'visible' taken from the left view alone (cells the right camera cannot see count);\n"
             "misses: visible obstacle cells not made impassable / all (summary.json: a 95 % Wilson interval, which\n"
             "treats cells as independent; they are not quite, frames overlap, so the real uncertainty is wider)\n");
  if (!a.out.empty()) {
    eval::writeMapEvalReport(a.out, total, per_world);
    fmt::print("wrote {}/{{summary.json,misses.csv}}\n", a.out);
  }
}

}  // namespace

void registerMapEval(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand("map-eval", "local grids of rendered frames vs the true traversability (§III.C, §IV.A)");
  cmd->add_option("--world", a->worlds, "world(s) to evaluate (default: the four shipped ones); repeatable");
  cmd->add_option("--poses", a->options.poses, "random free poses per seed and world")->capture_default_str();
  cmd->add_option("--seeds", a->options.seeds, "seeds (pose draws and sensor noise)")->capture_default_str();
  cmd->add_option("--first-seed", a->options.first_seed, "the first seed")->capture_default_str();
  cmd->add_option("--tilt", a->options.tilt_deg, "head tilt [deg]")->capture_default_str();
  cmd->add_option("--max-pan", a->options.max_pan_deg, "head pan drawn within +- this [deg]")->capture_default_str();
  cmd->add_option("--out", a->out, "write DIR/summary.json and DIR/misses.csv (the obstacle cells missed)");
  addPipelineFlags(*cmd, a->options.pipeline);
  cmd->callback([a] { runMapEval(*a); });
}

}  // namespace stereonav::app
