// stereonav vo-eval --sequence DIR --out DIR [--encoder-noise S]: the visual odometry on a real rectified
// stereo sequence (KITTI's layout) against its ground-truth poses.
#include <unistd.h>

#include <cstdio>

#include <fmt/format.h>

#include "commands.hpp"
#include "stereonav/eval/vo_eval.hpp"

namespace stereonav::app {
namespace {

struct VoEvalArgs {
  std::string sequence, out;
  eval::VoEvalOptions options;
  std::optional<double> encoder_noise;
};

void runVoEvalCommand(VoEvalArgs& args) {
  args.options.encoder_noise = args.encoder_noise;
  const bool tty = isatty(STDERR_FILENO) != 0;
  const eval::VoEvalSummary s = eval::runVoEval(args.sequence, args.options, args.out, [tty](int done, int total) {
    if (tty) fmt::print(stderr, "\rframe {}/{}{}", done, total, done == total ? "\n" : "");
  });
  fmt::print("visual odometry on {} ({} frames, {:.1f} m), {}\n", args.sequence, s.frames, s.distance_m,
             args.encoder_noise ? fmt::format("seeded by simulated encoders (noise {})", *args.encoder_noise)
             : args.options.visual.constant_velocity_prior
                 ? std::string("unseeded (its own motion prior: the last measured motion)")
                 : std::string("unseeded, no motion prior"));
  fmt::print(
      "placed {} of {} frames ({} keyframes, {} tracked a second time from their first pose), {:.0f} corners "
      "tracked and {:.0f} inliers a frame on average\n",
      s.placed, s.frames, s.keyframes, s.recovered, s.mean_tracked, s.mean_inliers);
  if (s.disparity_offset_px != 0.0)
    fmt::print("disparity offset estimated from the motion: {:+.2f} px (the stereo matches are taken that much larger); "
               "{} frames solved the last keyframes again as it moved\n",
               s.disparity_offset_px, s.revised);
  fmt::print(
      "end: translation {:.3f} m = {:.2f} % of distance, heading {:+.3f} deg, rotation {:.3f} deg = {:.4f} deg/m\n",
      s.end_translation_error_m, s.end_translation_pct, s.end_heading_error_deg, s.end_rotation_error_deg,
      s.end_rotation_deg_per_m);
  for (const eval::VoWindowError& w : s.windows) {
    if (w.windows == 0) {
      fmt::print("windows of {:>2} frames: none (the run is shorter)\n", w.frames);
      continue;
    }
    fmt::print("windows of {:>2} frames ({:>3}): translation {:.2f} %, rotation {:.4f} deg/m\n", w.frames, w.windows,
               w.translation_pct, w.rotation_deg_per_m);
  }
  fmt::print("frame-to-frame heading change error {:.3f} deg rms; {:.1f} ms a frame on average, {:.1f} ms at most\n",
             s.heading_change_rms_deg, s.mean_ms, s.max_ms);
  if (s.essential_end_heading_error_deg) {
    fmt::print(
        "cross-check: the essential matrices' heading changes, summed, end {:+.3f} deg from the truth ({} pairs "
        "unsolved)\n",
        *s.essential_end_heading_error_deg, s.essential_failed);
  }
  fmt::print("wrote {}/{{frames.csv,summary.json,tracks.png}}\n", args.out);
}

}  // namespace

void registerVoEval(CLI::App& app) {
  auto a = std::make_shared<VoEvalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "vo-eval", "the visual odometry on a real rectified stereo sequence (KITTI layout) vs its ground-truth poses");
  cmd->add_option("--sequence", a->sequence,
                  "sequence directory: left/ right/ (or image_0/ image_1/), calib.txt, poses.txt")
      ->required();
  cmd->add_option("--out", a->out, "output directory")->required();
  cmd->add_option(
         "--encoder-noise", a->encoder_noise,
         "seed each frame with the true motion as encoders would see it: distance x (1 + S n1), heading + S n2 rad/m")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--seed", a->options.seed, "seed of the encoder noise")->capture_default_str();
  cmd->add_option("--first-frame", a->options.first_frame, "start at this frame (its pose is the origin)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-frames", a->options.max_frames, "at most N frames (0: all)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--step", a->options.step, "every N-th frame (2: half the frame rate, twice the motion a frame)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--cross-check", a->options.cross_check,
                "also each frame pair's heading change from its essential matrix (left images only, no depth): where "
                "the images and the ground truth part");
  vo::VisualOdometryOptions& v = a->options.visual;
  cmd->add_option("--max-corners", v.max_corners, "corners a keyframe")->capture_default_str();
  cmd->add_option("--max-depth", v.max_depth_m, "farther corners are dropped [m]")
      ->capture_default_str();
  cmd->add_option("--bucket", v.bucket_px,
                  "pick corners per cell of this size, over the whole image (0: no cells) [px]")
      ->capture_default_str();
  cmd->add_flag("!--no-motion-prior", v.constant_velocity_prior,
                "unseeded: start each frame from no motion instead of the last measured one");
  cmd->add_flag("!--no-recovery", v.ransac_recovery,
                "a frame whose prior was wrong is not tracked again from the pose its first tracks give");
  cmd->add_flag("!--no-offset-estimate", v.estimate_disparity_offset,
                "do not estimate a disparity offset from the motion (take the calibration's disparities as they are)");
  cmd->add_option("--revise-spans", v.revise_spans,
                  "when the offset moves, solve the last N keyframes' poses again with it (0: never)")
      ->capture_default_str()
      ->check(CLI::Range(0, 200));
  cmd->add_option("--max-disparity", v.max_disparity_px, "the sparse stereo match's range [px]")->capture_default_str();
  cmd->add_option("--keyframe-min-tracks", v.keyframe_min_tracks, "fewer inliers left: a new keyframe")
      ->capture_default_str();
  cmd->add_option("--track-window", v.track_window_px, "Lucas-Kanade window [px]")->capture_default_str();
  cmd->add_option("--pyramid-levels", v.pyramid_levels, "Lucas-Kanade pyramid levels")->capture_default_str();
  cmd->add_option("--stereo-window", v.stereo_window_px, "the sparse stereo match's window [px, odd]")
      ->capture_default_str();
  cmd->add_option("--ransac-threshold", v.ransac_threshold_px, "reprojection error of an inlier [px]")
      ->capture_default_str();
  cmd->callback([a] { runVoEvalCommand(*a); });
}

}  // namespace stereonav::app
