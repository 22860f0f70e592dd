// Stereo visual odometry by keyframe tracking (see the header).
#include "stereonav/vo/visual_odometry.hpp"

#include <numeric>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/validate.hpp"

namespace stereonav::vo {

void VisualOdometryOptions::validate() const {
  requireThat(max_corners >= 10, "vo.max_corners", max_corners, ">= 10");
  requireThat(min_corner_distance_px > 0.0, "vo.min_corner_distance_px", min_corner_distance_px, "> 0");
  requireThat(stereo_window_px >= 3 && stereo_window_px % 2 == 1, "vo.stereo_window_px", stereo_window_px, "odd and >= 3");
  requireThat(max_disparity_px > 1.0, "vo.max_disparity_px", max_disparity_px, "> 1");
  requireThat(min_stereo_score > 0.0 && min_stereo_score < 1.0, "vo.min_stereo_score", min_stereo_score, "in (0, 1)");
  requireThat(max_depth_m > 0.0, "vo.max_depth_m", max_depth_m, "> 0");
  requireThat(bucket_px >= 0.0, "vo.bucket_px", bucket_px, ">= 0 (0: no buckets)");
  requireThat(track_window_px >= 5, "vo.track_window_px", track_window_px, ">= 5");
  requireThat(pyramid_levels >= 0 && pyramid_levels <= 6, "vo.pyramid_levels", pyramid_levels, "in [0, 6]");
  requireThat(max_forward_backward_px > 0.0, "vo.max_forward_backward_px", max_forward_backward_px, "> 0");
  requireThat(ransac_threshold_px > 0.0, "vo.ransac_threshold_px", ransac_threshold_px, "> 0");
  requireThat(min_inliers >= 6, "vo.min_inliers", min_inliers, ">= 6 (PnP needs more than 4)");
  requireThat(keyframe_min_tracks >= min_inliers, "vo.keyframe_min_tracks", keyframe_min_tracks, ">= vo.min_inliers");
}

namespace {

cv::Mat view(const ImageU8& image) {
  return cv::Mat(image.height(), image.width(), CV_8UC1, const_cast<std::uint8_t*>(image.data()));
}

geometry::Transform fromPlanar(const Pose2& p) {
  geometry::Transform t = geometry::Transform::Identity();
  t.linear() = Eigen::AngleAxisd(p.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.x_m, p.y_m, 0.0);
  return t;
}

/// The motion `m` (a pose of this frame in the previous one) scaled to `s` times its angle and length.
geometry::Transform scaled(const geometry::Transform& m, double s) {
  const Eigen::AngleAxisd aa(m.rotation());
  geometry::Transform t = geometry::Transform::Identity();
  t.linear() = Eigen::AngleAxisd(aa.angle() * s, aa.axis()).toRotationMatrix();
  t.translation() = m.translation() * s;
  return t;
}

/// Yaw of a robot-frame rotation (Z up), Z-Y-X Euler angles as Pose3.
double yawOf(const Eigen::Matrix3d& r) { return std::atan2(r(1, 0), r(0, 0)); }

/// The rectified geometry's pinhole matrix.
cv::Matx33d cameraMatrix(const RectifiedGeometry& g) {
  return {g.focal_px, 0, g.cx_px, 0, g.focal_px, g.cy_px, 0, 0, 1};
}

bool usable(const StereoFrame& f) {
  const RectifiedGeometry& g = f.geometry;
  return !f.left.empty() && sameSize(f.left, f.right) && g.focal_px > 0 && g.baseline_m > 0 && std::isfinite(f.time_s) &&
         f.left.width() == g.width_px && f.left.height() == g.height_px;
}

}  // namespace

struct VisualOdometry::State {
  bool has_keyframe = false;
  std::vector<cv::Point3f> key_points_robot;  ///< the keyframe's corners in its robot frame [m]
  std::vector<cv::Point2f> previous_pixels;   ///< where they were in the previous frame
  std::vector<cv::Mat> previous_pyramid;      ///< the previous frame's left image pyramid (owned)
  cv::Size previous_size;
  double previous_time_s = 0;
  geometry::Transform previous_in_keyframe = geometry::Transform::Identity();  ///< robot pose, keyframe frame
  std::optional<StereoFrame> previous_frame;      ///< kept to become the keyframe when the keyframe is lost
  geometry::Transform previous_left_to_robot = geometry::Transform::Identity();
  bool previous_is_keyframe = false;
  std::optional<geometry::Transform> last_motion;  ///< the last measured frame's motion, for the prior
  double last_motion_dt_s = 0;
};

VisualOdometry::VisualOdometry(const VisualOdometryOptions& options) : o_(options), state_(std::make_unique<State>()) {
  o_.validate();
}
VisualOdometry::~VisualOdometry() = default;
VisualOdometry::VisualOdometry(VisualOdometry&&) noexcept = default;
VisualOdometry& VisualOdometry::operator=(VisualOdometry&&) noexcept = default;

void VisualOdometry::reset() { *state_ = State{}; }

namespace {

/// Corners of the left image with a depth from a sparse stereo match along their row (eq. 9's
/// epipolar search, by normalised cross-correlation: the cameras' gains differ), in the robot frame.
void keyframeCorners(const StereoFrame& f, const geometry::Transform& left_to_robot, const VisualOdometryOptions& o,
                     std::vector<cv::Point2f>& pixels, std::vector<cv::Point3f>& points_robot) {
  pixels.clear();
  points_robot.clear();
  const cv::Mat left = view(f.left), right = view(f.right);
  const int h = o.stereo_window_px / 2, border = h + 2;
  std::vector<cv::Point2f> corners;
  if (o.bucket_px > 0.0) {
    // A share of the corners in each cell, each cell's own quality scale: weak texture (a road, a
    // painted wall) still gives some, and one bright tree does not take them all.
    const int cols = std::max(1, static_cast<int>(std::lround(left.cols / o.bucket_px)));
    const int rows = std::max(1, static_cast<int>(std::lround(left.rows / o.bucket_px)));
    const int per_cell = std::max(1, o.max_corners / (cols * rows));
    std::vector<cv::Point2f> cell_corners;
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const cv::Rect cell(c * left.cols / cols, r * left.rows / rows, (c + 1) * left.cols / cols - c * left.cols / cols,
                            (r + 1) * left.rows / rows - r * left.rows / rows);
        cv::goodFeaturesToTrack(left(cell), cell_corners, per_cell, 0.01, o.min_corner_distance_px);
        for (const cv::Point2f& p : cell_corners) corners.emplace_back(p.x + cell.x, p.y + cell.y);
      }
    }
  } else {
    cv::goodFeaturesToTrack(left, corners, o.max_corners, 0.01, o.min_corner_distance_px);
  }
  const RectifiedGeometry& g = f.geometry;
  const int max_d = static_cast<int>(std::ceil(o.max_disparity_px));
  cv::Mat scores;
  for (const cv::Point2f& c : corners) {
    const int u = cvRound(c.x), v = cvRound(c.y);
    if (u < border || v < border || u >= left.cols - border || v >= left.rows - border) continue;
    const int x_lo = std::max(0, u - max_d - h), x_hi = u + h + 1;  // right columns searched
    if (x_hi - x_lo < o.stereo_window_px + 2) continue;
    const cv::Mat patch = left(cv::Rect(u - h, v - h, o.stereo_window_px, o.stereo_window_px));
    const cv::Mat strip = right(cv::Rect(x_lo, v - h, x_hi - x_lo, o.stereo_window_px));
    cv::matchTemplate(strip, patch, scores, cv::TM_CCOEFF_NORMED);
    const float* s = scores.ptr<float>(0);
    int best = 0;
    for (int i = 1; i < scores.cols; ++i)
      if (s[i] > s[best]) best = i;
    if (!(s[best] >= o.min_stereo_score)) continue;
    // Unique: no other peak (beyond the best's neighbours) nearly as good; repeated texture is dropped.
    bool unique = true;
    for (int i = 0; i < scores.cols && unique; ++i) unique = std::abs(i - best) <= 2 || s[i] < s[best] - 0.05f;
    if (!unique) continue;
    double sub = 0.0;  // parabola through the peak and its neighbours
    if (best > 0 && best + 1 < scores.cols) {
      const double a = s[best - 1], b = s[best], cc = s[best + 1], den = a - 2 * b + cc;
      if (den < 0) sub = std::clamp(0.5 * (a - cc) / den, -0.5, 0.5);
    }
    const double x_right = x_lo + h + best + sub, d = c.x - x_right;
    const double z = g.depthFromDisparity(d);
    if (!(d > 0.5) || !(z > 0.0 && z <= o.max_depth_m)) continue;
    const Eigen::Vector3d p_cam((c.x - g.cx_px) * z / g.focal_px, (c.y - g.cy_px) * z / g.focal_px, z);  // eq. 11
    const Eigen::Vector3d p = left_to_robot * p_cam;
    pixels.push_back(c);
    points_robot.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
}

/// What tracking the keyframe's corners into a frame and solving its pose gave.
struct Solution {
  bool solved = false;
  int tracked = 0;
  geometry::Transform now_in_keyframe = geometry::Transform::Identity();  ///< robot pose, keyframe frame
  std::vector<cv::Point3f> points_robot;  ///< the inliers: keyframe points [m, keyframe's robot frame]
  std::vector<cv::Point2f> pixels;        ///< and where they are in this frame
};

/// Tracks the keyframe's corners from the previous image (`previous_pixels`) into this one, starting
/// where `guess_in_keyframe` puts them, and solves this frame's pose against the keyframe.
Solution trackAndSolve(const std::vector<cv::Point3f>& key_points_robot, const std::vector<cv::Point2f>& previous_pixels,
                       const std::vector<cv::Mat>& previous_pyramid, const std::vector<cv::Mat>& pyramid,
                       const geometry::Transform& guess_in_keyframe, const geometry::Transform& left_to_robot,
                       const cv::Matx33d& K, const VisualOdometryOptions& o) {
  Solution result;
  const cv::Size window(o.track_window_px, o.track_window_px);
  const geometry::Transform keyframe_to_camera = (guess_in_keyframe * left_to_robot).inverse();
  std::vector<cv::Point2f> next(previous_pixels.size());
  for (std::size_t i = 0; i < next.size(); ++i) {
    const cv::Point3f& p = key_points_robot[i];
    const Eigen::Vector3d c = keyframe_to_camera * Eigen::Vector3d(p.x, p.y, p.z);
    next[i] = c.z() > 0.05 ? cv::Point2f(static_cast<float>(K(0, 0) * c.x() / c.z() + K(0, 2)),
                                         static_cast<float>(K(1, 1) * c.y() / c.z() + K(1, 2)))
                           : previous_pixels[i];
  }
  if (next.empty()) return result;
  const cv::TermCriteria stop(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  std::vector<unsigned char> ok, ok_back;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(previous_pyramid, pyramid, previous_pixels, next, ok, err, window, o.pyramid_levels, stop,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  std::vector<cv::Point2f> back = previous_pixels;
  cv::calcOpticalFlowPyrLK(pyramid, previous_pyramid, next, back, ok_back, err, window, o.pyramid_levels, stop,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  std::vector<cv::Point3f> object;
  std::vector<cv::Point2f> image;
  const cv::Mat& level0 = pyramid[0];
  const cv::Rect2f inside(0, 0, static_cast<float>(level0.cols - 1), static_cast<float>(level0.rows - 1));
  for (std::size_t i = 0; i < next.size(); ++i) {
    if (!ok[i] || !ok_back[i] || !inside.contains(next[i])) continue;
    if (cv::norm(back[i] - previous_pixels[i]) > o.max_forward_backward_px) continue;
    object.push_back(key_points_robot[i]);
    image.push_back(next[i]);
  }
  result.tracked = static_cast<int>(image.size());
  if (result.tracked < o.min_inliers) return result;

  // The pose against the keyframe by iterative PnP (Levenberg-Marquardt) from the guess, the worst
  // tracks dropped and the solve repeated: deterministic, and no minimal-set solver to flip on a
  // nearly planar (floor) point set.
  std::vector<int> inliers(object.size());
  std::iota(inliers.begin(), inliers.end(), 0);
  Eigen::Matrix3d r = keyframe_to_camera.rotation();
  Eigen::Vector3d t = keyframe_to_camera.translation();
  cv::Mat R, rvec, tvec;
  cv::eigen2cv(r, R);
  cv::Rodrigues(R, rvec);
  cv::eigen2cv(t, tvec);
  std::vector<cv::Point3f> in_object;
  std::vector<cv::Point2f> in_image, projected;
  bool solved = false;
  for (int round = 0; round < 3; ++round) {
    in_object.clear();
    in_image.clear();
    for (const int i : inliers) {
      in_object.push_back(object[static_cast<std::size_t>(i)]);
      in_image.push_back(image[static_cast<std::size_t>(i)]);
    }
    solved = static_cast<int>(inliers.size()) >= o.min_inliers &&
             cv::solvePnP(in_object, in_image, K, cv::noArray(), rvec, tvec, /*useExtrinsicGuess=*/true, cv::SOLVEPNP_ITERATIVE);
    if (!solved) break;
    // Keep the tracks that agree with the pose: within the threshold, or 3x the median residual
    // while the first rounds still carry the outliers' pull.
    cv::projectPoints(object, rvec, tvec, K, cv::noArray(), projected);
    std::vector<double> residual(object.size());
    for (std::size_t i = 0; i < object.size(); ++i) residual[i] = cv::norm(projected[i] - image[i]);
    std::vector<double> sorted = residual;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double limit = round == 2 ? o.ransac_threshold_px : std::max(o.ransac_threshold_px, 3.0 * sorted[sorted.size() / 2]);
    inliers.clear();
    for (std::size_t i = 0; i < residual.size(); ++i)
      if (residual[i] <= limit) inliers.push_back(static_cast<int>(i));
  }
  if (!solved || static_cast<int>(inliers.size()) < o.min_inliers) return result;
  cv::Rodrigues(rvec, R);
  cv::cv2eigen(R, r);
  cv::cv2eigen(tvec, t);
  geometry::Transform keyframe_to_cam_solved = geometry::Transform::Identity();
  keyframe_to_cam_solved.linear() = r;
  keyframe_to_cam_solved.translation() = t;
  result.now_in_keyframe = keyframe_to_cam_solved.inverse() * left_to_robot.inverse();
  if (!result.now_in_keyframe.matrix().allFinite()) return result;
  result.solved = true;
  for (const int i : inliers) {
    result.points_robot.push_back(object[static_cast<std::size_t>(i)]);
    result.pixels.push_back(image[static_cast<std::size_t>(i)]);
  }
  return result;
}

}  // namespace

VisualOdometryResult VisualOdometry::process(const StereoFrame& frame, const geometry::Transform& left_to_robot,
                                             const std::optional<Pose2>& predicted_motion) {
  VisualOdometryResult result;
  State& st = *state_;
  if (!usable(frame)) {  // a dropped or broken frame: start again from the next good one
    reset();
    return result;
  }
  const cv::Mat left = view(frame.left);
  // The left image's pyramid, built once: the tracker uses it forwards and backwards, now and as the
  // previous frame next time.
  const cv::Size window(o_.track_window_px, o_.track_window_px);
  std::vector<cv::Mat> pyramid;
  // (Its own padded copy of the image at level 0, never a view of the caller's: it is kept.)
  cv::buildOpticalFlowPyramid(left, pyramid, window, o_.pyramid_levels, /*withDerivatives=*/true, cv::BORDER_REFLECT_101,
                              cv::BORDER_CONSTANT, /*tryReuseInputImage=*/false);
  const auto startKeyframe = [&] {
    std::vector<cv::Point2f> pixels;
    keyframeCorners(frame, left_to_robot, o_, pixels, st.key_points_robot);
    st.has_keyframe = static_cast<int>(pixels.size()) >= o_.min_inliers;
    st.previous_pixels = std::move(pixels);
    st.previous_in_keyframe = geometry::Transform::Identity();
    st.previous_is_keyframe = true;
    result.new_keyframe = st.has_keyframe;
  };
  const auto keepFrame = [&] {
    st.previous_pyramid = std::move(pyramid);
    st.previous_size = left.size();
    st.previous_time_s = frame.time_s;
    st.previous_frame = frame;
    st.previous_left_to_robot = left_to_robot;
  };
  if (!st.has_keyframe || st.previous_size != left.size() || !(frame.time_s > st.previous_time_s)) {
    startKeyframe();
    keepFrame();
    return result;
  }

  // Where the corners should be now, from the encoders' motion (or the last measured one): the tracker's start.
  const double dt_s = frame.time_s - st.previous_time_s;
  geometry::Transform motion = geometry::Transform::Identity();
  if (predicted_motion) {
    motion = fromPlanar(*predicted_motion);
  } else if (o_.constant_velocity_prior && st.last_motion && st.last_motion_dt_s > 0) {
    motion = scaled(*st.last_motion, dt_s / st.last_motion_dt_s);
  }
  const cv::Matx33d K = cameraMatrix(frame.geometry);
  Solution s = trackAndSolve(st.key_points_robot, st.previous_pixels, st.previous_pyramid, pyramid,
                             st.previous_in_keyframe * motion, left_to_robot, K, o_);
  geometry::Transform previous_in_keyframe = st.previous_in_keyframe;
  if (!s.solved && o_.reanchor_on_loss && !st.previous_is_keyframe && st.previous_frame) {
    // The keyframe's corners are lost (a sharp turn, a passing obstacle): the previous frame becomes
    // the keyframe and this one is measured against it, so the motion between the two is not lost.
    std::vector<cv::Point2f> pixels;
    std::vector<cv::Point3f> points;
    keyframeCorners(*st.previous_frame, st.previous_left_to_robot, o_, pixels, points);
    if (static_cast<int>(pixels.size()) >= o_.min_inliers) {
      s = trackAndSolve(points, pixels, st.previous_pyramid, pyramid, motion, left_to_robot, K, o_);
      previous_in_keyframe = geometry::Transform::Identity();
      result.reanchored = s.solved;
    }
  }
  result.tracked = s.tracked;
  if (!s.solved) {  // lost: this frame starts a new keyframe; the motion since the last one is unmeasured
    startKeyframe();
    keepFrame();
    return result;
  }
  result.measured = true;
  result.inliers = static_cast<int>(s.points_robot.size());
  result.robot_now_in_keyframe = s.now_in_keyframe;
  result.motion = previous_in_keyframe.inverse() * s.now_in_keyframe;
  result.reading.time_s = frame.time_s;
  result.reading.reference_time_s = st.previous_time_s;
  result.reading.yaw_change_rad =
      angleDifference(yawOf(s.now_in_keyframe.rotation()), yawOf(previous_in_keyframe.rotation()));
  result.reading.inliers = result.inliers;
  result.reading.forward_m = result.motion.translation().x();
  result.reading.left_m = result.motion.translation().y();
  st.last_motion = result.motion;
  st.last_motion_dt_s = dt_s;

  if (result.inliers < o_.keyframe_min_tracks) {
    startKeyframe();
  } else {
    st.key_points_robot = std::move(s.points_robot);
    st.previous_pixels = std::move(s.pixels);
    st.previous_in_keyframe = s.now_in_keyframe;
    st.previous_is_keyframe = false;
  }
  keepFrame();
  return result;
}

}  // namespace stereonav::vo
