#pragma once
// §III.C: the local grid, built from one frame's 3D points. Per cell: the point count, the min/max
// height above the ground (the paper's note: the robot frame's origin is the wheel-axis centre, so the
// wheel radius is added back), and a 1 cm height histogram that obstacle evaluation reads. The points
// come either one by one (any source: tests, a lidar, a log), or straight from a disparity image
// through eq. 10-11 and eq. 12 in one pass, without a point cloud in between.
#include <cstdint>
#include <optional>
#include <vector>

#include "stereonav/core/image.hpp"
#include "stereonav/core/pose.hpp"
#include "stereonav/core/stereo_geometry.hpp"
#include "stereonav/geometry/camera_mount.hpp"
#include "stereonav/mapping/grid.hpp"

namespace stereonav::mapping {

/// Heights are binned from kHistogramFloorM to kHistogramFloorM + kHistogramBins cm; outside, they
/// land in the first or last bin (a hole, or something far above the robot).
inline constexpr int kHistogramBins = 144;
inline constexpr double kHistogramBinM = 0.01;
inline constexpr double kHistogramFloorM = -0.32;

/// How far stereo heights scatter with range (beyond the paper): a disparity error sigma_d gives a
/// depth error sigma_z = z^2 sigma_d / (B f), and along a ray that descends from the camera height H
/// over a horizontal distance r, a height error of about sigma_z H / r = r H sigma_d / (B f).
struct StereoNoise {
  double disparity_sigma_px = 0.25;
  double baseline_m = 0.12;
  double focal_px = 490.0;
  Eigen::Vector3d camera_level_m = Eigen::Vector3d(0.1, 0.0, 0.5);  ///< the camera in the level frame
  Eigen::Vector2d view_direction = Eigen::Vector2d::UnitX();        ///< its optical axis on the ground
  double heightSigmaAt(double x_m, double y_m) const;
};

/// Beyond the paper: obstacles the matcher cannot see. A plain painted wall, or a face nearer than
/// the matcher's disparity range, leaves no points, only a hole in the disparity image; but in an
/// image column the floor matched up to it and nothing matched right above it says that something
/// stands there, hiding the floor behind it (a free-space boundary, as stixels use). Each column that
/// ends its floor so votes for the cell where that floor would have continued.
struct OcclusionOptions {
  bool enabled = true;
  double floor_tolerance_m = 0.05;  ///< a point this close to the ground plane is floor
  int min_floor_px = 6;             ///< the floor run below the hole, at least (evidence the floor matches here)
  int min_gap_px = 12;              ///< the hole above it, at least (shorter ones are matching dropouts)
  /// A column with no floor at all below a hole that starts at the image's bottom edge: something
  /// nearer than the nearest ground in view, too near to match. Only columns from this one on count
  /// (left of it the matcher's disparity range leaves the near floor unmatched anyway; set it to the
  /// matcher's min + num disparities: -1, the default, asks the perception pipeline to). 0 = never.
  int near_from_column_px = -1;
  void validate() const;
};

struct FrameTransform {
  geometry::Transform camera_to_level;  ///< left camera -> level robot frame (heights above the ground)
  Eigen::Vector3d camera_level_m;       ///< the camera's position in the level frame
};

/// eq. 12 with the head's pan and tilt, then the robot's pitch and roll taken out (the level frame),
/// and the wheel radius added so that z is the height above the ground under the robot.
FrameTransform cameraToLevel(const geometry::CameraMount& mount, double pan_rad, double tilt_rad, double pitch_rad,
                             double roll_rad, double wheel_radius_m);

class LocalGrid {
 public:
  explicit LocalGrid(const GridGeometry& geometry = WindowOptions{}.geometry());

  /// Empties every cell (keeps the memory: a robot builds one grid per cycle).
  void clear();
  /// One point of the level frame: (x, y) on the ground, z = height above the ground [m]. Points
  /// outside the window and non-finite points are ignored; returns whether it was binned.
  bool addPoint(double x_m, double y_m, double z_m);
  /// Every valid pixel of a disparity image (every `stride`-th in u and v), eq. 10-11 then
  /// `frame.camera_to_level`; remembers the stereo noise model for obstacle evaluation. Returns the
  /// number of points binned.
  int addDisparity(const DisparityImage& disparity, const RectifiedGeometry& geometry, const FrameTransform& frame,
                   int stride = 1, double disparity_sigma_px = 0.25);
  /// How addDisparity infers unseen obstacles (OcclusionOptions).
  void setOcclusion(const OcclusionOptions& options);

  const GridGeometry& geometry() const { return geometry_; }
  int count(int cell) const { return static_cast<int>(count_[cell]); }
  float minHeight(int cell) const { return min_h_[cell]; }
  float maxHeight(int cell) const { return max_h_[cell]; }
  /// Image columns whose floor ended at this cell under a hole in the disparity (OcclusionOptions).
  int occluders(int cell) const { return occluders_[static_cast<std::size_t>(cell)]; }
  /// Of those, the columns with no floor at all below their hole (it starts at the image's bottom
  /// edge): something nearer than the nearest ground in view hides it.
  int nearOccluders(int cell) const { return near_occluders_[static_cast<std::size_t>(cell)]; }
  const std::uint16_t* histogram(int cell) const { return hist_.data() + static_cast<std::size_t>(cell) * kHistogramBins; }
  /// The noise model of the last addDisparity(), or none (exact points).
  const std::optional<StereoNoise>& noise() const { return noise_; }
  void setNoise(const std::optional<StereoNoise>& noise) { noise_ = noise; }

 private:
  void bin(int cell, float z_m);
  void histogramAdd(int cell, float z_m);
  // The occlusion scan (OcclusionOptions), one image row at a time from the bottom up.
  /// The occlusion scan's state, one entry per image column (structure of arrays, so that a row's
  /// update is branch-free and vectorises). done and from_bottom are 0 or 1.
  struct ColumnScans {
    std::vector<std::int32_t> floor_run, gap, gap_row, done, from_bottom, votes;
    int live = 0;  ///< columns not done
  };
  void startColumns(int n, int stride);
  /// One row of the scan; `cls` is each column's pixel: 0 no match, 1 floor, 2 something else.
  void scanColumnsUp(const std::uint8_t* cls, int v, int stride, const FrameTransform& frame, const RectifiedGeometry& geometry);
  void voteOccluder(int u, int v, bool near, const FrameTransform& frame, const RectifiedGeometry& geometry);

  GridGeometry geometry_;
  std::vector<std::uint32_t> count_;
  std::vector<float> min_h_, max_h_;
  std::vector<std::uint16_t> hist_;
  std::optional<StereoNoise> noise_;
  OcclusionOptions occlusion_;
  std::vector<std::uint16_t> occluders_, near_occluders_;
  ColumnScans columns_;
  int min_floor_rows_ = 0, min_gap_rows_ = 0;
  std::vector<int> row_cell_;  ///< addDisparity's per-row scratch
  std::vector<float> row_height_;
  std::vector<std::uint8_t> row_class_;
};

}  // namespace stereonav::mapping
