// vo-eval: the visual odometry on a real stereo sequence against its ground truth (see the header).
#include "stereonav/eval/vo_eval.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/core/rng.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/csv.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/io/json.hpp"
#include "stereonav/io/kitti.hpp"

namespace stereonav::eval {
namespace {

using Transform = geometry::Transform;

/// KITTI's camera axes (x right, y down, z forward) in the robot frame (X forward, Y left, Z up): the
/// left camera is the robot's origin, so a KITTI pose becomes a robot pose in frame 0's robot frame.
Transform cameraToRobot() {
  Transform t = Transform::Identity();
  t.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return t;
}

double yawOf(const Transform& t) { return std::atan2(t.linear()(1, 0), t.linear()(0, 0)); }

double rotationAngle(const Eigen::Matrix3d& r) { return Eigen::AngleAxisd(r).angle(); }

Pose2 planar(const Transform& t) { return Pose2{t.translation().x(), t.translation().y(), yawOf(t)}; }

/// The heading change from left image `a` to `b` by their essential matrix (OpenCV's five-point solver
/// in RANSAC, on Lucas-Kanade tracks of Shi-Tomasi corners); nullopt when it cannot be solved.
std::optional<double> essentialHeadingChange(const cv::Mat& a, const cv::Mat& b, const RectifiedGeometry& g,
                                             const Transform& camera_to_robot) {
  std::vector<cv::Point2f> pa, pb;
  cv::goodFeaturesToTrack(a, pa, 1500, 0.01, 8);
  if (pa.size() < 20) return std::nullopt;
  std::vector<unsigned char> ok;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(a, b, pa, pb, ok, err, cv::Size(21, 21), 3);
  std::vector<cv::Point2f> qa, qb;
  for (std::size_t i = 0; i < pa.size(); ++i)
    if (ok[i]) qa.push_back(pa[i]), qb.push_back(pb[i]);
  if (qa.size() < 20) return std::nullopt;
  const cv::Matx33d k(g.focal_px, 0, g.cx_px, 0, g.focal_px, g.cy_px, 0, 0, 1);
  cv::Mat mask, r, t;
  const cv::Mat e = cv::findEssentialMat(qa, qb, k, cv::RANSAC, 0.999, 0.5, mask);
  if (e.rows != 3 || e.cols != 3) return std::nullopt;  // several solutions stacked: ambiguous
  if (cv::recoverPose(e, qa, qb, k, r, t, mask) < 20) return std::nullopt;
  Eigen::Matrix3d r_ab;  // x_b = R x_a + t: camera b's orientation in a is R^T
  cv::cv2eigen(r, r_ab);
  Transform rotation = Transform::Identity();
  rotation.linear() = camera_to_robot.linear() * r_ab.transpose() * camera_to_robot.linear().transpose();
  return yawOf(rotation);
}

/// One picture: both tracks seen from above (equal scales) over the heading against the frame.
void drawTracks(const std::vector<Transform>& est, const std::vector<Transform>& truth, const std::vector<bool>& placed,
                const VoEvalSummary& s, const std::filesystem::path& path) {
  double x_lo = 1e9, x_hi = -1e9, y_lo = 1e9, y_hi = -1e9;
  for (const auto* track : {&est, &truth}) {
    for (const Transform& t : *track) {
      x_lo = std::min(x_lo, t.translation().x()), x_hi = std::max(x_hi, t.translation().x());
      y_lo = std::min(y_lo, t.translation().y()), y_hi = std::max(y_hi, t.translation().y());
    }
  }
  // Forward (robot X) to the right, left (robot Y) up, one scale for both; the top panel as high as
  // the tracks need (a straight road is a thin strip).
  const int w = 900, bottom_h = 260, margin = 40;
  const double span = std::max({x_hi - x_lo, y_hi - y_lo, 1.0});
  const double scale = (w - 2.0 * margin) / span;
  const int top_h = std::clamp(static_cast<int>((y_hi - y_lo) * scale) + 2 * margin + 40, 220, 900);
  cv::Mat img(top_h + bottom_h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const double cx = 0.5 * (x_lo + x_hi), cy = 0.5 * (y_lo + y_hi);
  const auto px = [&](const Transform& t) {
    return cv::Point(cvRound(w / 2.0 + (t.translation().x() - cx) * scale),
                     cvRound(top_h / 2.0 - (t.translation().y() - cy) * scale));
  };
  // A 1 m (or 10 m) grid.
  const double step = span > 30 ? 10.0 : 1.0;
  for (double g = std::floor(x_lo / step) * step; g <= x_hi + step; g += step) {
    const int u = cvRound(w / 2.0 + (g - cx) * scale);
    cv::line(img, {u, 0}, {u, top_h}, cv::Scalar(235, 235, 235));
  }
  for (double g = std::floor(y_lo / step) * step - step; g <= y_hi + step; g += step) {
    const int v = cvRound(top_h / 2.0 - (g - cy) * scale);
    if (v >= 0 && v < top_h) cv::line(img, {0, v}, {w, v}, cv::Scalar(235, 235, 235));
  }
  const auto polyline = [&](const std::vector<Transform>& track, cv::Scalar colour) {
    std::vector<cv::Point> pts;
    for (const Transform& t : track) pts.push_back(px(t));
    cv::polylines(img, pts, false, colour, 2, cv::LINE_AA);
  };
  polyline(truth, cv::Scalar(60, 60, 60));
  polyline(est, cv::Scalar(200, 90, 0));
  for (std::size_t i = 0; i < est.size(); ++i)
    if (!placed[i]) cv::circle(img, px(est[i]), 5, cv::Scalar(0, 0, 230), 2, cv::LINE_AA);
  const auto text = [&](const std::string& t, cv::Point at, cv::Scalar c = cv::Scalar(20, 20, 20)) {
    cv::putText(img, t, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, c, 1, cv::LINE_AA);
  };
  text(fmt::format("from above ({} m grid): grey truth, blue visual odometry, red circles: frames not placed", step),
       {10, 20});
  text(fmt::format("{} of {} frames placed; end: {:.2f} % of {:.1f} m, heading {:+.3f} deg; forward ->", s.placed,
                   s.frames, s.end_translation_pct, s.distance_m, s.end_heading_error_deg),
       {10, top_h - 12});
  // Heading against the frame.
  cv::line(img, {0, top_h}, {w, top_h}, cv::Scalar(180, 180, 180));
  double h_lo = 1e9, h_hi = -1e9;
  std::vector<double> he, ht;
  for (std::size_t i = 0; i < est.size(); ++i) {
    he.push_back(radToDeg(yawOf(est[i])));
    ht.push_back(radToDeg(yawOf(truth[i])));
    h_lo = std::min({h_lo, he.back(), ht.back()}), h_hi = std::max({h_hi, he.back(), ht.back()});
  }
  const double h_mid = 0.5 * (h_lo + h_hi), h_span = std::max(h_hi - h_lo, 1.0) * 1.2;
  const int y0 = top_h + 30, plot_h = bottom_h - 60;
  const auto hp = [&](std::size_t i, double deg) {
    const double n = est.size() > 1 ? static_cast<double>(i) / static_cast<double>(est.size() - 1) : 0.0;
    return cv::Point(cvRound(margin + n * (w - 2 * margin)),
                     cvRound(y0 + plot_h / 2.0 - (deg - h_mid) / h_span * plot_h));
  };
  for (const auto& [series, colour] :
       {std::pair{&ht, cv::Scalar(60, 60, 60)}, std::pair{&he, cv::Scalar(200, 90, 0)}}) {
    std::vector<cv::Point> pts;
    for (std::size_t i = 0; i < series->size(); ++i) pts.push_back(hp(i, (*series)[i]));
    cv::polylines(img, pts, false, colour, 2, cv::LINE_AA);
  }
  text(fmt::format("heading [deg] against the frame: {:.2f} .. {:.2f}", h_mid - h_span / 2, h_mid + h_span / 2),
       {10, top_h + 20});
  text(fmt::format("frame 0 .. {}", est.size() - 1), {10, top_h + bottom_h - 10});
  io::writePng(path, img);
}

}  // namespace

VoEvalSummary runVoEval(const std::filesystem::path& sequence, const VoEvalOptions& options,
                        const std::filesystem::path& dir, const VoEvalProgress& progress) {
  options.visual.validate();
  if (options.encoder_noise && !(*options.encoder_noise >= 0.0 && *options.encoder_noise <= 1.0)) {
    throw Error(fmt::format("--encoder-noise {}: must be in [0, 1] (a relative error)", *options.encoder_noise));
  }
  for (int f : options.windows_frames)
    if (f < 1) throw Error(fmt::format("a window of {} frames: must be >= 1", f));
  const io::KittiSequence seq = io::openKittiSequence(sequence, /*require_poses=*/true);
  const std::size_t first = static_cast<std::size_t>(std::max(0, options.first_frame));
  if (first + 2 > seq.left.size()) {
    throw Error(
        fmt::format("--first-frame {}: the sequence has {} frames; at least two must follow", first, seq.left.size()));
  }
  if (options.step < 1) throw Error(fmt::format("--step {}: must be >= 1", options.step));
  const std::size_t step = static_cast<std::size_t>(options.step);
  const std::size_t left_after = (seq.left.size() - first + step - 1) / step;
  if (left_after < 2) throw Error(fmt::format("--step {}: fewer than two frames left", options.step));
  const std::size_t n = options.max_frames > 0 ? std::min<std::size_t>(left_after, options.max_frames) : left_after;
  io::ensureDirectory(dir);
  const Transform c = cameraToRobot();
  std::vector<Transform> truth(n), est(n);
  const Transform origin = seq.poses[first].inverse();
  for (std::size_t i = 0; i < n; ++i) truth[i] = c * origin * seq.poses[first + i * step] * c.inverse();

  vo::VisualOdometry odometry(options.visual);
  Rng rng(options.seed);
  std::vector<bool> placed(n, false);
  io::CsvWriter csv({"frame", "time_s", "placed", "new_keyframe", "tracked", "inliers", "est_x_m", "est_y_m", "est_z_m",
                     "est_heading_deg", "true_x_m", "true_y_m", "true_z_m", "true_heading_deg",
                     "heading_change_error_deg", "process_ms", "disparity_offset_px",
                     "essential_heading_change_error_deg"});
  cv::Mat previous_left;
  double essential_heading_rad = 0;
  VoEvalSummary s;
  s.frames = static_cast<int>(n);
  double sum_ms = 0, sum_sq_heading = 0;
  long long sum_tracked = 0, sum_inliers = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = first + i * step;
    StereoFrame frame{seq.times_s[k], io::readGreyImage(seq.left[k]), io::readGreyImage(seq.right[k]), seq.geometry};
    if (frame.left.width() != seq.geometry.width_px || frame.left.height() != seq.geometry.height_px ||
        !sameSize(frame.left, frame.right)) {
      throw Error(fmt::format("{}: {}x{}, but the sequence's first image is {}x{}", seq.left[k].string(),
                              frame.left.width(), frame.left.height(), seq.geometry.width_px, seq.geometry.height_px));
    }
    std::optional<Pose2> seed;
    if (options.encoder_noise && i > 0) {
      const Pose2 m = planar(truth[i - 1].inverse() * truth[i]);
      const double d = std::hypot(m.x_m, m.y_m), k = 1.0 + *options.encoder_noise * rng.normal();
      seed = Pose2{m.x_m * k, m.y_m * k, m.yaw_rad + *options.encoder_noise * rng.normal() * d};
    }
    const auto t0 = std::chrono::steady_clock::now();
    const vo::VisualOdometryResult r = odometry.process(frame, c, seed);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    sum_ms += ms;
    s.max_ms = std::max(s.max_ms, ms);
    if (i == 0) {
      est[i] = Transform::Identity();
      placed[i] = true;
    } else if (r.measured) {
      est[i] = est[i - 1] * r.motion;  // (the same as the keyframe's pose times the pose against it)
      placed[i] = true;
    } else {
      // Not placed: carried by the seed, or at the last motion's pace (a constant velocity).
      const Transform m = seed     ? geometry::Transform(Eigen::Translation3d(seed->x_m, seed->y_m, 0) *
                                                         Eigen::AngleAxisd(seed->yaw_rad, Eigen::Vector3d::UnitZ()))
                          : i >= 2 ? est[i - 2].inverse() * est[i - 1]
                                   : Transform::Identity();
      est[i] = est[i - 1] * m;
    }
    s.placed += placed[i];
    s.keyframes += r.new_keyframe;
    s.recovered += r.measured && r.recovered;
    s.revised += r.measured && r.revised;
    s.disparity_offset_px = r.disparity_offset_px;
    sum_tracked += r.tracked;
    sum_inliers += r.inliers;
    std::optional<double> change_error;
    if (i > 0) {
      change_error =
          radToDeg(angleDifference(yawOf(est[i - 1].inverse() * est[i]), yawOf(truth[i - 1].inverse() * truth[i])));
      sum_sq_heading += *change_error * *change_error;
      s.distance_m += (truth[i].translation() - truth[i - 1].translation()).norm();
    }
    std::optional<double> essential_error;
    if (options.cross_check) {
      cv::Mat now = io::toMat(frame.left);
      if (i > 0) {
        const std::optional<double> change = essentialHeadingChange(previous_left, now, seq.geometry, c);
        if (change) {
          essential_heading_rad += *change;
          essential_error = radToDeg(angleDifference(*change, yawOf(truth[i - 1].inverse() * truth[i])));
        } else {
          ++s.essential_failed;
        }
      }
      previous_left = std::move(now);
    }
    const Eigen::Vector3d pe = est[i].translation(), pt = truth[i].translation();
    csv.addRow({static_cast<double>(k), frame.time_s, placed[i] ? 1.0 : 0.0, r.new_keyframe ? 1.0 : 0.0,
                static_cast<double>(r.tracked), static_cast<double>(r.inliers), pe.x(), pe.y(), pe.z(),
                radToDeg(yawOf(est[i])), pt.x(), pt.y(), pt.z(), radToDeg(yawOf(truth[i])), change_error, ms,
                r.disparity_offset_px, essential_error});
    if (progress) progress(static_cast<int>(i + 1), static_cast<int>(n));
  }
  s.mean_ms = sum_ms / static_cast<double>(n);
  s.mean_tracked = static_cast<double>(sum_tracked) / static_cast<double>(n);
  s.mean_inliers = static_cast<double>(sum_inliers) / static_cast<double>(n);
  s.heading_change_rms_deg = n > 1 ? std::sqrt(sum_sq_heading / static_cast<double>(n - 1)) : 0.0;
  const Transform end_error = truth[n - 1].inverse() * est[n - 1];
  s.end_translation_error_m = (est[n - 1].translation() - truth[n - 1].translation()).norm();
  s.end_translation_pct = s.distance_m > 0 ? 100.0 * s.end_translation_error_m / s.distance_m : 0.0;
  s.end_heading_error_deg = radToDeg(angleDifference(yawOf(est[n - 1]), yawOf(truth[n - 1])));
  s.end_rotation_error_deg = radToDeg(rotationAngle(end_error.linear()));
  s.end_rotation_deg_per_m = s.distance_m > 0 ? s.end_rotation_error_deg / s.distance_m : 0.0;
  if (options.cross_check) {
    s.essential_end_heading_error_deg = radToDeg(angleDifference(essential_heading_rad, yawOf(truth[n - 1])));
  }
  // KITTI's metric over sub-sequences (by frames here: the excerpts are short): every start frame.
  std::vector<double> along(n, 0.0);
  for (std::size_t i = 1; i < n; ++i)
    along[i] = along[i - 1] + (truth[i].translation() - truth[i - 1].translation()).norm();
  for (const int len : options.windows_frames) {
    VoWindowError w;
    w.frames = len;
    for (std::size_t i = 0; i + static_cast<std::size_t>(len) < n; ++i) {
      const std::size_t j = i + static_cast<std::size_t>(len);
      const double d = along[j] - along[i];
      if (!(d > 0.1)) continue;  // standing still: % of distance means nothing
      const Transform e = (truth[i].inverse() * truth[j]).inverse() * (est[i].inverse() * est[j]);
      w.translation_pct += 100.0 * e.translation().norm() / d;
      w.rotation_deg_per_m += radToDeg(rotationAngle(e.linear())) / d;
      ++w.windows;
    }
    if (w.windows) w.translation_pct /= w.windows, w.rotation_deg_per_m /= w.windows;
    s.windows.push_back(w);
  }
  csv.save(dir / "frames.csv");
  std::string json = fmt::format(
      "{{\n  \"sequence\": {},\n  \"first_frame\": {},\n  \"seeded\": {},\n  \"encoder_noise\": {},\n  \"frames\": "
      "{},\n  \"placed\": {},\n"
      "  \"keyframes\": {},\n  \"recovered\": {},\n  \"revised\": {},\n  \"disparity_offset_px\": {:.3f},\n  \"distance_m\": {:.3f},\n"
      "  \"end_translation_error_m\": {:.4f},\n"
      "  \"end_translation_pct\": {:.4f},\n  \"end_heading_error_deg\": {:.4f},\n  \"end_rotation_error_deg\": "
      "{:.4f},\n"
      "  \"end_rotation_deg_per_m\": {:.6f},\n  \"heading_change_rms_deg\": {:.4f},\n  \"windows\": [",
      io::jsonString(sequence.string()), first, options.encoder_noise ? "true" : "false",
      options.encoder_noise ? fmt::format("{}", *options.encoder_noise) : std::string("null"), s.frames, s.placed,
      s.keyframes, s.recovered, s.revised, s.disparity_offset_px, s.distance_m, s.end_translation_error_m, s.end_translation_pct,
      s.end_heading_error_deg, s.end_rotation_error_deg, s.end_rotation_deg_per_m, s.heading_change_rms_deg);
  for (std::size_t k = 0; k < s.windows.size(); ++k) {
    const VoWindowError& w = s.windows[k];
    const auto number = [&](double v, int digits) {
      return w.windows ? fmt::format("{:.{}f}", v, digits) : std::string("null");
    };
    json +=
        fmt::format("{}\n    {{\"frames\": {}, \"windows\": {}, \"translation_pct\": {}, \"rotation_deg_per_m\": {}}}",
                    k ? "," : "", w.frames, w.windows, number(w.translation_pct, 4), number(w.rotation_deg_per_m, 6));
  }
  json += fmt::format("\n  ],\n  \"step\": {},\n  \"cross_check\": {}", step,
                      s.essential_end_heading_error_deg
                          ? fmt::format("{{\"end_heading_error_deg\": {:.4f}, \"failed_pairs\": {}}}",
                                        *s.essential_end_heading_error_deg, s.essential_failed)
                          : std::string("null"));
  json += fmt::format(
      ",\n  \"mean_tracked\": {:.1f},\n  \"mean_inliers\": {:.1f},\n  \"mean_ms\": {:.3f},\n  \"max_ms\": {:.3f}\n}}\n",
      s.mean_tracked, s.mean_inliers, s.mean_ms, s.max_ms);
  io::writeFileAtomically(dir / "summary.json", json);
  drawTracks(est, truth, placed, s, dir / "tracks.png");
  return s;
}

}  // namespace stereonav::eval
