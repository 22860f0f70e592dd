// Stereo visual odometry by keyframe tracking (see the header).
#include "stereonav/vo/visual_odometry.hpp"

#include <array>
#include <deque>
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
  requireThat(revise_spans >= 0 && revise_spans <= 200, "vo.revise_spans", revise_spans, "in [0, 200] (0: never)");
  requireThat(max_disparity_offset_px >= 0.0 && max_disparity_offset_px <= 16.0, "vo.max_disparity_offset_px",
              max_disparity_offset_px, "in [0, 16]");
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

/// The offset moved by more than this: the depths made with the old one are made again.
constexpr double kOffsetMovedPx = 0.05;

/// A frame's solve against its keyframe, kept to be measured again when the disparity offset moves:
/// the inliers' stereo matches in the keyframe and where the frame saw them.
struct Span {
  std::vector<cv::Point3f> stereo;
  std::vector<cv::Point2f> image;
  geometry::Transform key_left_to_robot = geometry::Transform::Identity();
  geometry::Transform left_to_robot = geometry::Transform::Identity();
  RectifiedGeometry geometry;
  geometry::Transform end_in_keyframe = geometry::Transform::Identity();  ///< the frame's robot pose, keyframe frame
  double offset_px = 0;  ///< the disparity offset end_in_keyframe was measured with
};

}  // namespace

struct VisualOdometry::State {
  bool has_keyframe = false;
  std::vector<cv::Point3f> key_points_robot;  ///< the keyframe's corners in its robot frame [m]
  std::vector<cv::Point3f> key_stereo;        ///< and their stereo match: column, row, disparity [px]
  geometry::Transform key_left_to_robot = geometry::Transform::Identity();  ///< the keyframe's camera
  double key_offset_px = 0;                   ///< the disparity offset its points were made with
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
  // The disparity offset's evidence, a sum of the frames' quadratics (decaying), and the offset in use.
  double offset_information = 0, offset_weighted_px = 0;
  double disparity_offset_px = 0;
  // The chain of the last keyframes (each one's pose in the one before, as measured at the frame that
  // took the next keyframe), measured again when the offset moves; the chain's base is the oldest
  // span's keyframe.
  std::deque<Span> spans;
  std::optional<Span> previous_solve;  ///< the previous frame's, to close its span when it becomes the keyframe
  geometry::Transform reported_in_base = geometry::Transform::Identity();  ///< the last frame's pose as reported
};

VisualOdometry::VisualOdometry(const VisualOdometryOptions& options) : o_(options), state_(std::make_unique<State>()) {
  o_.validate();
}
VisualOdometry::~VisualOdometry() = default;
VisualOdometry::VisualOdometry(VisualOdometry&&) noexcept = default;
VisualOdometry& VisualOdometry::operator=(VisualOdometry&&) noexcept = default;

void VisualOdometry::reset() { *state_ = State{}; }

namespace {

/// The robot-frame point of a stereo match (column, row, disparity [px]) whose disparity is taken
/// `offset_px` larger (eq. 10-11); nullopt where that leaves no depth.
std::optional<cv::Point3f> pointFromStereo(const cv::Point3f& match, double offset_px, const RectifiedGeometry& g,
                                           const geometry::Transform& left_to_robot) {
  const double d = match.z + offset_px;
  if (!(d > 0.5)) return std::nullopt;
  const double z = g.depthFromDisparity(d);
  const Eigen::Vector3d p_cam((match.x - g.cx_px) * z / g.focal_px, (match.y - g.cy_px) * z / g.focal_px, z);  // eq. 11
  const Eigen::Vector3d p = left_to_robot * p_cam;
  return cv::Point3f(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
}

/// Corners of the left image with a depth from a sparse stereo match along their row (eq. 9's
/// epipolar search, by normalised cross-correlation: the cameras' gains differ), in the robot frame,
/// the disparities taken `offset_px` larger; `stereo` keeps each one's match as measured.
void keyframeCorners(const StereoFrame& f, const geometry::Transform& left_to_robot, const VisualOdometryOptions& o,
                     double offset_px, std::vector<cv::Point2f>& pixels, std::vector<cv::Point3f>& points_robot,
                     std::vector<cv::Point3f>& stereo) {
  pixels.clear();
  points_robot.clear();
  stereo.clear();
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
    const cv::Point3f match(c.x, c.y, static_cast<float>(d));
    const std::optional<cv::Point3f> p = pointFromStereo(match, offset_px, g, left_to_robot);
    if (!p || !(g.depthFromDisparity(d + offset_px) <= o.max_depth_m)) continue;
    pixels.push_back(c);
    points_robot.push_back(*p);
    stereo.push_back(match);
  }
}

/// The keyframe's corners that the tracker followed into this frame.
struct Tracks {
  std::vector<cv::Point3f> object;  ///< keyframe points [m, keyframe's robot frame]
  std::vector<cv::Point2f> image;   ///< where they are in this frame
  std::vector<cv::Point3f> stereo;  ///< their stereo matches in the keyframe [px]
};

/// The camera's pose against the keyframe (keyframe robot frame -> this frame's left camera).
struct CameraPose {
  cv::Mat rvec, tvec;
};

CameraPose cameraPoseOf(const geometry::Transform& now_in_keyframe, const geometry::Transform& left_to_robot) {
  const geometry::Transform keyframe_to_camera = (now_in_keyframe * left_to_robot).inverse();
  const Eigen::Matrix3d r = keyframe_to_camera.rotation();
  const Eigen::Vector3d t = keyframe_to_camera.translation();
  CameraPose pose;
  cv::Mat R;
  cv::eigen2cv(r, R);
  cv::Rodrigues(R, pose.rvec);
  cv::eigen2cv(t, pose.tvec);
  return pose;
}

/// The robot's pose in the keyframe's robot frame from the camera's pose against it (cameraPoseOf's inverse).
geometry::Transform robotPoseOf(const CameraPose& pose, const geometry::Transform& left_to_robot) {
  cv::Mat R;
  cv::Rodrigues(pose.rvec, R);
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  cv::cv2eigen(R, r);
  cv::cv2eigen(pose.tvec, t);
  geometry::Transform keyframe_to_camera = geometry::Transform::Identity();
  keyframe_to_camera.linear() = r;
  keyframe_to_camera.translation() = t;
  return keyframe_to_camera.inverse() * left_to_robot.inverse();
}

/// Tracks the keyframe's corners from the previous image (`previous_pixels`) into this one, starting
/// where the camera pose `guess` puts them; forward-backward checked.
Tracks track(const std::vector<cv::Point3f>& key_points_robot, const std::vector<cv::Point3f>& key_stereo,
             const std::vector<cv::Point2f>& previous_pixels, const std::vector<cv::Mat>& previous_pyramid,
             const std::vector<cv::Mat>& pyramid, const CameraPose& guess, const cv::Matx33d& K,
             const VisualOdometryOptions& o) {
  Tracks tracks;
  if (previous_pixels.empty()) return tracks;
  std::vector<cv::Point2f> next;
  cv::projectPoints(key_points_robot, guess.rvec, guess.tvec, K, cv::noArray(), next);
  cv::Mat R;
  cv::Rodrigues(guess.rvec, R);
  const cv::Matx33d rotation(R);
  const cv::Vec3d translation(guess.tvec);
  for (std::size_t i = 0; i < next.size(); ++i) {  // behind the camera: start where it was
    const cv::Point3f& p = key_points_robot[i];
    const double z = rotation(2, 0) * p.x + rotation(2, 1) * p.y + rotation(2, 2) * p.z + translation[2];
    if (!(z > 0.05)) next[i] = previous_pixels[i];
  }
  const cv::Size window(o.track_window_px, o.track_window_px);
  const cv::TermCriteria stop(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  std::vector<unsigned char> ok, ok_back;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(previous_pyramid, pyramid, previous_pixels, next, ok, err, window, o.pyramid_levels, stop,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  std::vector<cv::Point2f> back = previous_pixels;
  cv::calcOpticalFlowPyrLK(pyramid, previous_pyramid, next, back, ok_back, err, window, o.pyramid_levels, stop,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  const cv::Mat& level0 = pyramid[0];
  const cv::Rect2f inside(0, 0, static_cast<float>(level0.cols - 1), static_cast<float>(level0.rows - 1));
  for (std::size_t i = 0; i < next.size(); ++i) {
    if (!ok[i] || !ok_back[i] || !inside.contains(next[i])) continue;
    if (cv::norm(back[i] - previous_pixels[i]) > o.max_forward_backward_px) continue;
    tracks.object.push_back(key_points_robot[i]);
    tracks.stereo.push_back(key_stereo[i]);
    tracks.image.push_back(next[i]);
  }
  return tracks;
}

/// The reprojection errors of the tracks at `pose` [px].
std::vector<double> residuals(const Tracks& tracks, const cv::Matx33d& K, const CameraPose& pose) {
  std::vector<cv::Point2f> projected;
  cv::projectPoints(tracks.object, pose.rvec, pose.tvec, K, cv::noArray(), projected);
  std::vector<double> residual(tracks.object.size());
  for (std::size_t i = 0; i < residual.size(); ++i) residual[i] = cv::norm(projected[i] - tracks.image[i]);
  return residual;
}

/// The pose against the keyframe by iterative PnP (Levenberg-Marquardt) from `pose`, the worst
/// tracks dropped and the solve repeated: deterministic, and no minimal-set solver to flip on a
/// nearly planar (floor) point set. `trusted_start`: `pose` is already right (a RANSAC solve), so the
/// first round keeps only the tracks that agree with it. Returns the inliers' indices (empty: no
/// solution).
std::vector<int> refinePose(const Tracks& tracks, const cv::Matx33d& K, const VisualOdometryOptions& o, CameraPose& pose,
                            bool trusted_start) {
  std::vector<int> inliers;
  if (trusted_start) {
    const std::vector<double> residual = residuals(tracks, K, pose);
    for (std::size_t i = 0; i < residual.size(); ++i)
      if (residual[i] <= 2.0 * o.ransac_threshold_px) inliers.push_back(static_cast<int>(i));
  } else {
    inliers.resize(tracks.object.size());
    std::iota(inliers.begin(), inliers.end(), 0);
  }
  std::vector<cv::Point3f> in_object;
  std::vector<cv::Point2f> in_image;
  for (int round = 0; round < 3; ++round) {
    if (static_cast<int>(inliers.size()) < o.min_inliers) return {};
    in_object.clear();
    in_image.clear();
    for (const int i : inliers) {
      in_object.push_back(tracks.object[static_cast<std::size_t>(i)]);
      in_image.push_back(tracks.image[static_cast<std::size_t>(i)]);
    }
    if (!cv::solvePnP(in_object, in_image, K, cv::noArray(), pose.rvec, pose.tvec, /*useExtrinsicGuess=*/true,
                      cv::SOLVEPNP_ITERATIVE))
      return {};
    // Keep the tracks that agree with the pose: within the threshold, or 3x the median residual
    // while the first rounds still carry the outliers' pull.
    const std::vector<double> residual = residuals(tracks, K, pose);
    std::vector<double> sorted = residual;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double limit = round == 2 ? o.ransac_threshold_px : std::max(o.ransac_threshold_px, 3.0 * sorted[sorted.size() / 2]);
    inliers.clear();
    for (std::size_t i = 0; i < residual.size(); ++i)
      if (residual[i] <= limit) inliers.push_back(static_cast<int>(i));
  }
  if (static_cast<int>(inliers.size()) < o.min_inliers) return {};
  return inliers;
}

/// What tracking the keyframe's corners into a frame and solving its pose gave.
struct Solution {
  bool solved = false;
  int tracked = 0;
  geometry::Transform now_in_keyframe = geometry::Transform::Identity();  ///< robot pose, keyframe frame
  Tracks tracks;             ///< all the tracks the solve chose from
  std::vector<int> inliers;  ///< which of them agree with the pose
  bool recovered = false;    ///< the guess was off: solved on a second pass from the first tracks' pose
};

/// The tracks at `indices`.
Tracks subset(const Tracks& t, const std::vector<int>& indices) {
  Tracks out;
  for (const int i : indices) {
    const auto k = static_cast<std::size_t>(i);
    out.object.push_back(t.object[k]);
    out.image.push_back(t.image[k]);
    out.stereo.push_back(t.stereo[k]);
  }
  return out;
}

/// Tracks the keyframe's corners into this frame from `guess_in_keyframe` and solves its pose. When
/// the guess is too far off for the refinement (no prior yet, a sudden turn), a RANSAC solve over
/// minimal sets finds the pose among the tracks that did follow, and the corners are tracked again
/// from it: the tracks the wrong start lost come back.
Solution trackAndSolve(const std::vector<cv::Point3f>& key_points_robot, const std::vector<cv::Point3f>& key_stereo,
                       const std::vector<cv::Point2f>& previous_pixels,
                       const std::vector<cv::Mat>& previous_pyramid, const std::vector<cv::Mat>& pyramid,
                       const geometry::Transform& guess_in_keyframe, const geometry::Transform& left_to_robot,
                       const cv::Matx33d& K, const VisualOdometryOptions& o) {
  Solution result;
  CameraPose pose = cameraPoseOf(guess_in_keyframe, left_to_robot);
  Tracks tracks = track(key_points_robot, key_stereo, previous_pixels, previous_pyramid, pyramid, pose, K, o);
  result.tracked = static_cast<int>(tracks.image.size());
  std::vector<int> inliers = refinePose(tracks, K, o, pose, /*trusted_start=*/false);
  // A start for the second pass needs only a few agreeing tracks: what it gives is kept only when
  // min_inliers tracks agree with it after the second pass.
  constexpr int kMinStartTracks = 8;
  if (o.ransac_recovery && static_cast<int>(inliers.size()) < o.keyframe_min_tracks &&
      static_cast<int>(tracks.image.size()) >= kMinStartTracks) {
    // Few inliers: the start was off. A pose the tracks agree on (this solve's, or else RANSAC's
    // over minimal sets) starts the tracker again, and the better of the two solutions is kept.
    CameraPose start = pose;
    bool have_start = !inliers.empty();
    if (!have_start) {
      start = cameraPoseOf(guess_in_keyframe, left_to_robot);
      std::vector<int> ransac_inliers;
      // (OpenCV's RANSAC draws from a fixed seed: the same frames give the same pose.)
      have_start = cv::solvePnPRansac(tracks.object, tracks.image, K, cv::noArray(), start.rvec, start.tvec,
                                      /*useExtrinsicGuess=*/false, 200, static_cast<float>(2.0 * o.ransac_threshold_px),
                                      0.999, ransac_inliers, cv::SOLVEPNP_AP3P) &&
                   static_cast<int>(ransac_inliers.size()) >= kMinStartTracks;
    }
    if (have_start) {
      Tracks again = track(key_points_robot, key_stereo, previous_pixels, previous_pyramid, pyramid, start, K, o);
      std::vector<int> again_inliers = refinePose(again, K, o, start, /*trusted_start=*/true);
      if (again_inliers.size() > inliers.size()) {
        tracks = std::move(again);
        inliers = std::move(again_inliers);
        pose = start;
        result.tracked = static_cast<int>(tracks.image.size());
        result.recovered = true;
      }
    }
  }
  if (inliers.empty()) return result;
  result.now_in_keyframe = robotPoseOf(pose, left_to_robot);
  if (!result.now_in_keyframe.matrix().allFinite()) return result;
  result.solved = true;
  result.tracks = std::move(tracks);
  result.inliers = std::move(inliers);
  return result;
}

/// The span's pose solved again (iterative PnP from the old one) with its keyframe points at
/// `offset_px`; false, leaving it as it was, where too few points keep a depth or the solve fails.
bool remeasure(Span& span, double offset_px, int min_points) {
  std::vector<cv::Point3f> object;
  std::vector<cv::Point2f> image;
  for (std::size_t i = 0; i < span.stereo.size(); ++i) {
    const std::optional<cv::Point3f> p = pointFromStereo(span.stereo[i], offset_px, span.geometry, span.key_left_to_robot);
    if (!p) continue;
    object.push_back(*p);
    image.push_back(span.image[i]);
  }
  if (static_cast<int>(object.size()) < min_points) return false;
  CameraPose pose = cameraPoseOf(span.end_in_keyframe, span.left_to_robot);
  if (!cv::solvePnP(object, image, cameraMatrix(span.geometry), cv::noArray(), pose.rvec, pose.tvec,
                    /*useExtrinsicGuess=*/true, cv::SOLVEPNP_ITERATIVE))
    return false;
  const geometry::Transform end = robotPoseOf(pose, span.left_to_robot);
  if (!end.matrix().allFinite()) return false;
  span.end_in_keyframe = end;
  span.offset_px = offset_px;
  return true;
}

/// One frame's evidence on the disparity offset: the disparity that every stereo match should be
/// taken larger by (a rectification whose principal points disagree by a pixel, as real ones do).
/// A wrong offset moves the inverse depths of all points by the same amount, which a rotation and a
/// translation cannot explain at once for near and far points: the pose is solved again with the
/// keyframe's points re-triangulated at the offset -h, 0, +h around `offset_px`, and a parabola
/// through the three residuals gives the best offset and its information (its curvature over twice
/// the residual's variance).
struct OffsetEvidence {
  double offset_px = 0, information = 0;
};

std::optional<OffsetEvidence> disparityOffsetEvidence(const Solution& s, const geometry::Transform& key_left_to_robot,
                                                      const geometry::Transform& left_to_robot,
                                                      const RectifiedGeometry& g, const cv::Matx33d& K,
                                                      double offset_px) {
  constexpr double kStepPx = 1.0;
  constexpr double kGatePx = 3.0;  // the tracks weighed: within this of the solved pose, and the cost's cap
  constexpr int kMinPoints = 20;
  const Tracks& t = s.tracks;
  if (static_cast<int>(t.stereo.size()) < kMinPoints) return std::nullopt;
  // The tracks near the solved pose, not only its inliers: those were chosen at the offset in use
  // and would hold the estimate there.
  const CameraPose solved = cameraPoseOf(s.now_in_keyframe, left_to_robot);
  const std::vector<double> at_solved = residuals(t, K, solved);
  std::vector<cv::Point2f> image;
  std::array<std::vector<cv::Point3f>, 3> object;
  for (std::size_t i = 0; i < t.stereo.size(); ++i) {
    if (!(at_solved[i] <= kGatePx)) continue;
    std::array<std::optional<cv::Point3f>, 3> p;
    for (int k = 0; k < 3; ++k) p[k] = pointFromStereo(t.stereo[i], offset_px + (k - 1) * kStepPx, g, key_left_to_robot);
    if (!p[0] || !p[1] || !p[2]) continue;
    for (int k = 0; k < 3; ++k) object[static_cast<std::size_t>(k)].push_back(*p[k]);
    image.push_back(t.image[i]);
  }
  const int n = static_cast<int>(image.size());
  if (n < kMinPoints) return std::nullopt;
  std::array<double, 3> cost{};
  std::vector<cv::Point2f> projected;
  for (std::size_t k = 0; k < 3; ++k) {
    CameraPose pose = solved;
    if (!cv::solvePnP(object[k], image, K, cv::noArray(), pose.rvec, pose.tvec, /*useExtrinsicGuess=*/true,
                      cv::SOLVEPNP_ITERATIVE))
      return std::nullopt;
    cv::projectPoints(object[k], pose.rvec, pose.tvec, K, cv::noArray(), projected);
    for (std::size_t i = 0; i < image.size(); ++i) {
      const cv::Point2f e = projected[i] - image[i];
      cost[k] += std::min<double>(e.dot(e), kGatePx * kGatePx);
    }
  }
  const double curvature = (cost[0] + cost[2] - 2.0 * cost[1]) / (kStepPx * kStepPx);  // [px^2 / px^2]
  if (!(curvature > 0.0)) return std::nullopt;
  const double variance = std::max(cost[1] / (n - 7), 1e-4);  // [px^2], the 7 fitted numbers
  OffsetEvidence e;
  // The parabola's minimum, kept within a step beyond the three points (farther, it is a guess).
  e.offset_px = offset_px + std::clamp(-(cost[2] - cost[0]) / (2.0 * kStepPx * curvature), -2.0 * kStepPx, 2.0 * kStepPx);
  e.information = curvature / (2.0 * variance);
  return std::isfinite(e.offset_px) && std::isfinite(e.information) ? std::optional(e) : std::nullopt;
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
    keyframeCorners(frame, left_to_robot, o_, st.disparity_offset_px, pixels, st.key_points_robot, st.key_stereo);
    st.key_left_to_robot = left_to_robot;
    st.key_offset_px = st.disparity_offset_px;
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
  const auto breakChain = [&] {  // the chain starts again at this frame, the new keyframe
    st.spans.clear();
    st.previous_solve.reset();
    st.reported_in_base = geometry::Transform::Identity();
  };
  if (!st.has_keyframe || st.previous_size != left.size() || !(frame.time_s > st.previous_time_s)) {
    startKeyframe();
    breakChain();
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
  Solution s = trackAndSolve(st.key_points_robot, st.key_stereo, st.previous_pixels, st.previous_pyramid, pyramid,
                             st.previous_in_keyframe * motion, left_to_robot, K, o_);
  geometry::Transform previous_in_keyframe = st.previous_in_keyframe;
  geometry::Transform key_left_to_robot = st.key_left_to_robot;
  double key_offset_px = st.key_offset_px;
  if (!s.solved && o_.reanchor_on_loss && !st.previous_is_keyframe && st.previous_frame) {
    // The keyframe's corners are lost (a sharp turn, a passing obstacle): the previous frame becomes
    // the keyframe and this one is measured against it, so the motion between the two is not lost.
    std::vector<cv::Point2f> pixels;
    std::vector<cv::Point3f> points, stereo;
    keyframeCorners(*st.previous_frame, st.previous_left_to_robot, o_, st.disparity_offset_px, pixels, points, stereo);
    if (static_cast<int>(pixels.size()) >= o_.min_inliers) {
      s = trackAndSolve(points, stereo, pixels, st.previous_pyramid, pyramid, motion, left_to_robot, K, o_);
      previous_in_keyframe = geometry::Transform::Identity();
      key_left_to_robot = st.previous_left_to_robot;
      key_offset_px = st.disparity_offset_px;
      result.reanchored = s.solved;
    }
  }
  result.tracked = s.tracked;
  result.recovered = s.recovered;
  if (!s.solved) {  // lost: this frame starts a new keyframe; the motion since the last one is unmeasured
    startKeyframe();
    breakChain();
    keepFrame();
    return result;
  }
  result.measured = true;
  result.inliers = static_cast<int>(s.inliers.size());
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
  geometry::Transform reported_now = st.reported_in_base * result.motion;
  if (result.reanchored) {  // the old keyframe's span ended at the previous frame, the new keyframe
    if (st.previous_solve) {
      st.spans.push_back(std::move(*st.previous_solve));
    } else {  // the chain starts again at the previous frame
      st.spans.clear();
      st.reported_in_base = geometry::Transform::Identity();
      reported_now = s.now_in_keyframe;
    }
  }
  st.previous_solve.reset();
  Tracks inlier_tracks = subset(s.tracks, s.inliers);
  Span now_solve{inlier_tracks.stereo, inlier_tracks.image, key_left_to_robot, left_to_robot,
                 frame.geometry,       s.now_in_keyframe,   key_offset_px};
  if (o_.estimate_disparity_offset) {
    // The frames' quadratics summed, older ones fading (frames against one keyframe share its
    // matches, so their evidence is not independent), and the offset taken once it is known to a
    // tenth of a pixel: the next keyframes' depths use it.
    const std::optional<OffsetEvidence> e =
        disparityOffsetEvidence(s, key_left_to_robot, left_to_robot, frame.geometry, K, st.disparity_offset_px);
    if (e) {
      constexpr double kFade = 0.95, kKnownInformation = 100.0;  // (a standard deviation of 0.1 px)
      st.offset_information = kFade * st.offset_information + e->information;
      st.offset_weighted_px = kFade * st.offset_weighted_px + e->information * e->offset_px;
      if (st.offset_information >= kKnownInformation)
        st.disparity_offset_px = std::clamp(st.offset_weighted_px / st.offset_information, -o_.max_disparity_offset_px,
                                            o_.max_disparity_offset_px);
    }
  }
  result.disparity_offset_px = st.disparity_offset_px;

  // The chain of spans: this frame closes one when it becomes the keyframe. When the offset moved,
  // the spans measured with another are measured again, and the motion reported takes the change
  // of the whole chain, so a caller that chains the motions ends where the revised chain does.
  const bool keyframe_here = result.inliers < o_.keyframe_min_tracks;
  geometry::Transform here_in_keyframe = s.now_in_keyframe;
  if (keyframe_here) {
    st.spans.push_back(std::move(now_solve));
    here_in_keyframe = geometry::Transform::Identity();
  } else {
    st.previous_solve = std::move(now_solve);
  }
  bool revised = false;
  for (Span& span : st.spans) {
    if (o_.revise_spans > 0 && std::abs(st.disparity_offset_px - span.offset_px) > kOffsetMovedPx)
      revised = remeasure(span, st.disparity_offset_px, o_.min_inliers) || revised;
  }
  if (revised) {
    geometry::Transform now_in_base = geometry::Transform::Identity();
    for (const Span& span : st.spans) now_in_base = now_in_base * span.end_in_keyframe;
    reported_now = now_in_base * here_in_keyframe;
    result.motion = st.reported_in_base.inverse() * reported_now;
    result.revised = true;
  }
  while (static_cast<int>(st.spans.size()) > o_.revise_spans) {  // the base moves to the next keyframe
    reported_now = st.spans.front().end_in_keyframe.inverse() * reported_now;
    st.spans.pop_front();
  }
  st.reported_in_base = reported_now;

  if (keyframe_here) {
    startKeyframe();
  } else {
    st.key_points_robot = std::move(inlier_tracks.object);
    st.key_stereo = std::move(inlier_tracks.stereo);
    st.previous_pixels = std::move(inlier_tracks.image);
    st.key_left_to_robot = key_left_to_robot;
    st.key_offset_px = key_offset_px;
    if (std::abs(st.disparity_offset_px - st.key_offset_px) > kOffsetMovedPx) {
      // The offset moved: the keyframe's points again from their matches, so the frames still to be
      // measured against it (and their sum since it) take the new depths.
      std::size_t kept = 0;
      for (std::size_t i = 0; i < st.key_stereo.size(); ++i) {
        const std::optional<cv::Point3f> q =
            pointFromStereo(st.key_stereo[i], st.disparity_offset_px, frame.geometry, st.key_left_to_robot);
        if (!q) continue;
        st.key_points_robot[kept] = *q;
        st.key_stereo[kept] = st.key_stereo[i];
        st.previous_pixels[kept] = st.previous_pixels[i];
        ++kept;
      }
      st.key_points_robot.resize(kept);
      st.key_stereo.resize(kept);
      st.previous_pixels.resize(kept);
      st.key_offset_px = st.disparity_offset_px;
    }
    st.previous_in_keyframe = s.now_in_keyframe;
    st.previous_is_keyframe = false;
  }
  keepFrame();
  return result;
}

}  // namespace stereonav::vo
