// stereonav stereo-eval ESTIMATE.pfm GT [--gt-scale S] [--mask M]
#include <fmt/format.h>

#include "commands.hpp"
#include "stereonav/io/disparity_io.hpp"
#include "stereonav/stereo/evaluation.hpp"

namespace stereonav::app {
namespace {

struct EvalArgs {
  std::string estimate, ground_truth, mask;
  double gt_scale = 1.0;
  int gt_unknown = 0;
};

void printMetrics(const char* label, const stereo::DisparityMetrics& m) {
  fmt::print("{:<14} {:>9} {:>8.2f}% {:>8.2f}% {:>8.2f}% {:>8.2f}% {:>8.1f}% {:>8.3f}\n", label, m.evaluated_pixels,
             100 * m.bad_fraction[0], 100 * m.bad_fraction[1], 100 * m.bad_fraction[2], 100 * m.bad_fraction[3],
             100 * m.density, m.mean_abs_error_px);
}

void runEval(const EvalArgs& a) {
  const DisparityImage estimate = io::readDisparity(a.estimate, 1.0, -1);
  const DisparityImage gt = io::readDisparity(a.ground_truth, a.gt_scale, a.gt_unknown);
  std::optional<ImageU8> mask;
  if (!a.mask.empty()) mask = io::readMask(a.mask);
  const stereo::DisparityMetrics all = stereo::evaluateDisparity(estimate, gt);
  fmt::print("{:<14} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8}\n", "pixels", "count", "bad>0.5", "bad>1", "bad>2",
             "bad>4", "density", "MAE px");
  printMetrics("all with GT", all);
  if (mask) printMetrics("non-occluded", stereo::evaluateDisparity(estimate, gt, &*mask));
  fmt::print("(an invalid estimate counts as bad; MAE over the valid ones)\n");
}

}  // namespace

void registerStereoEval(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand("stereo-eval", "bad-pixel rates of a disparity map against ground truth");
  cmd->add_option("ESTIMATE", args->estimate, "estimated disparity (PFM, invalid = inf)")->required();
  cmd->add_option("GT", args->ground_truth, "ground truth: PFM, or an integer PNG (value / --gt-scale px)")->required();
  cmd->add_option("--gt-scale", args->gt_scale, "PNG ground truth: disparity = value / scale")->capture_default_str();
  cmd->add_option("--gt-unknown", args->gt_unknown, "PNG ground truth: the value meaning unknown")
      ->capture_default_str();
  cmd->add_option("--mask", args->mask, "non-occlusion mask (non-zero = evaluate)");
  cmd->callback([args] { runEval(*args); });
}

}  // namespace stereonav::app
