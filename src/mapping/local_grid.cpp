#include "stereonav/mapping/local_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stereonav/core/validate.hpp"

namespace stereonav::mapping {

std::optional<int> GridGeometry::cellAt(double x_m, double y_m) const {
  // The tiny bias keeps points on a cell boundary (0.3 / 0.1 is 2.9999999999999996) in the cell above it.
  constexpr double kBoundary = 1e-9;
  const double fi = std::floor((x_m - x_min_m) / cell_m + kBoundary), fj = std::floor((y_m - y_min_m) / cell_m + kBoundary);
  if (!(fi >= 0 && fj >= 0 && fi < cols && fj < rows)) return std::nullopt;  // NaN fails too
  return index(static_cast<int>(fi), static_cast<int>(fj));
}

void WindowOptions::validate() const {
  requireThat(cell_m >= 0.01 && cell_m <= 1.0, "map.cell_m", cell_m, "in [0.01, 1] m");
  requireThat(range_m > cell_m && range_m <= 20.0, "map.range_m", range_m, "in (cell_m, 20] m");
  requireThat(behind_m >= 0.0 && behind_m <= 5.0, "map.behind_m", behind_m, "in [0, 5] m");
  requireThat(half_width_m >= cell_m && half_width_m <= 20.0, "map.half_width_m", half_width_m, "in [cell_m, 20] m");
}

GridGeometry WindowOptions::geometry() const {
  validate();
  GridGeometry g;
  g.cell_m = cell_m;
  g.x_min_m = -behind_m;
  g.y_min_m = -half_width_m;
  g.cols = static_cast<int>(std::ceil((behind_m + range_m) / cell_m - 1e-9));
  g.rows = static_cast<int>(std::ceil(2.0 * half_width_m / cell_m - 1e-9));
  return g;
}

double StereoNoise::heightSigmaAt(double x_m, double y_m) const {
  const double r = std::hypot(x_m - camera_level_m.x(), y_m - camera_level_m.y());
  return r * std::max(camera_level_m.z(), 0.0) * disparity_sigma_px / (baseline_m * focal_px);
}

FrameTransform cameraToLevel(const geometry::CameraMount& mount, double pan_rad, double tilt_rad, double pitch_rad,
                             double roll_rad, double wheel_radius_m) {
  const Pose3 tilt_only{0.0, 0.0, wheel_radius_m, 0.0, pitch_rad, roll_rad};  // Ry(pitch) Rx(roll), lifted
  FrameTransform f;
  f.camera_to_level = geometry::robotToWorld(tilt_only) * geometry::cameraToRobot(mount, pan_rad, tilt_rad);
  f.camera_level_m = f.camera_to_level.translation();
  return f;
}

void OcclusionOptions::validate() const {
  requireThat(floor_tolerance_m > 0 && floor_tolerance_m < 0.5, "occlusion.floor_tolerance_m", floor_tolerance_m,
              "in (0, 0.5) m");
  requireInRange("occlusion.min_floor_px", min_floor_px, 1, 1000);
  requireInRange("occlusion.min_gap_px", min_gap_px, 1, 1000);
  requireInRange("occlusion.near_from_column_px", near_from_column_px, -1, 100000);
}

void LocalGrid::setOcclusion(const OcclusionOptions& options) {
  options.validate();
  occlusion_ = options;
}

LocalGrid::LocalGrid(const GridGeometry& geometry) : geometry_(geometry) {
  STEREONAV_CHECK(geometry.cols > 0 && geometry.rows > 0 && geometry.cell_m > 0, "empty grid geometry");
  const auto n = static_cast<std::size_t>(geometry.size());
  count_.resize(n);
  min_h_.resize(n);
  max_h_.resize(n);
  hist_.resize(n * kHistogramBins);
  occluders_.resize(n);
  near_occluders_.resize(n);
  clear();
}

void LocalGrid::clear() {
  std::fill(count_.begin(), count_.end(), 0u);
  std::fill(min_h_.begin(), min_h_.end(), std::numeric_limits<float>::infinity());
  std::fill(max_h_.begin(), max_h_.end(), -std::numeric_limits<float>::infinity());
  std::fill(hist_.begin(), hist_.end(), std::uint16_t{0});
  std::fill(occluders_.begin(), occluders_.end(), std::uint16_t{0});
  std::fill(near_occluders_.begin(), near_occluders_.end(), std::uint16_t{0});
  noise_.reset();
}

inline void LocalGrid::bin(int cell, float z_m) {
  ++count_[cell];
  min_h_[cell] = std::min(min_h_[cell], z_m);
  max_h_[cell] = std::max(max_h_[cell], z_m);
  histogramAdd(cell, z_m);
}

inline void LocalGrid::histogramAdd(int cell, float z_m) {
  const int b = std::clamp(static_cast<int>((z_m - static_cast<float>(kHistogramFloorM)) * (1.0f / kHistogramBinM)), 0,
                           kHistogramBins - 1);
  std::uint16_t& h = hist_[static_cast<std::size_t>(cell) * kHistogramBins + b];
  if (h != 0xFFFF) ++h;
}

bool LocalGrid::addPoint(double x_m, double y_m, double z_m) {
  if (!std::isfinite(z_m)) return false;
  const auto cell = geometry_.cellAt(x_m, y_m);
  if (!cell) return false;
  bin(*cell, static_cast<float>(z_m));
  return true;
}

namespace {

struct ScanRowResult {
  std::int32_t any_vote = 0, live = 0;
};

/// Whether a column's hole is long enough, over enough floor (or from the image's bottom edge), to
/// vote: 0 or 1, without branches so that the row update vectorises.
inline std::int32_t holeVotes(std::int32_t gap, std::int32_t floor_run, std::int32_t from_bottom, std::int32_t min_gap,
                              std::int32_t min_floor) {
  return (gap >= min_gap) & ((floor_run >= min_floor) | from_bottom);
}

// One row of the column scans, branch-free; restrict-qualified parameters let GCC vectorise it.
ScanRowResult scanRow(std::size_t n, const std::uint8_t* __restrict cls, std::int32_t* __restrict floor_run,
                      std::int32_t* __restrict gap, std::int32_t* __restrict gap_row, std::int32_t* __restrict done,
                      std::int32_t* __restrict from_bottom, std::int32_t* __restrict votes, std::int32_t v,
                      std::int32_t min_gap, std::int32_t min_floor) {
  std::int32_t any_vote = 0, live = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::int32_t on = 1 - done[k], kind = cls[k];
    const std::int32_t no_match = on & (kind == 0), floor = on & (kind == 1), other = on & (kind == 2);
    const std::int32_t opens = no_match & ((floor_run[k] > 0) | from_bottom[k]);  // a hole above floor grows
    gap_row[k] = (opens & (gap[k] == 0)) ? v : gap_row[k];
    const std::int32_t vote = other & holeVotes(gap[k], floor_run[k], from_bottom[k], min_gap, min_floor);
    gap[k] = (gap[k] + opens) * (1 - floor);
    floor_run[k] += floor;
    from_bottom[k] &= 1 - floor;  // floor below after all: a dropout at the bottom edge
    done[k] |= other;
    votes[k] = vote;
    any_vote |= vote;
    live += 1 - done[k];
  }
  return {any_vote, live};
}

}  // namespace

int LocalGrid::addDisparity(const DisparityImage& disparity, const RectifiedGeometry& g, const FrameTransform& frame,
                            int stride, double disparity_sigma_px) {
  requireThat(stride >= 1 && stride <= 16, "map.pixel_stride", stride, "in [1, 16]");
  // Every frame passes here: the message is formatted only when the size is wrong.
  if (disparity.width() != g.width_px || disparity.height() != g.height_px) {
    requireThat(false, "disparity size", fmt::format("{}x{}", disparity.width(), disparity.height()),
                fmt::format("the calibration's {}x{}", g.width_px, g.height_px));
  }
  requireThat(g.focal_px > 0 && g.baseline_m > 0, "stereo geometry", g.focal_px, "a positive focal length and baseline");
  noise_ = StereoNoise{disparity_sigma_px, g.baseline_m, g.focal_px, frame.camera_level_m,
                       frame.camera_to_level.linear().col(2).head<2>().normalized()};

  // eq. 10-11 and 12 folded together: p_level = t + z * (R (u - cx, v - cy, f) / f), z = B f / (d + doffs).
  const Eigen::Matrix3f R = frame.camera_to_level.linear().cast<float>();
  const Eigen::Vector3f t = frame.camera_to_level.translation().cast<float>();
  const float inv_f = static_cast<float>(1.0 / g.focal_px), bf = static_cast<float>(g.baseline_m * g.focal_px);
  const float doffs = static_cast<float>(g.doffs_px), cx = static_cast<float>(g.cx_px);
  const Eigen::Vector3f du = R.col(0) * inv_f;
  const float x0 = static_cast<float>(geometry_.x_min_m), y0 = static_cast<float>(geometry_.y_min_m);
  const float inv_cell = static_cast<float>(1.0 / geometry_.cell_m);
  const int cols = geometry_.cols, rows = geometry_.rows;
  // Per row, first the arithmetic for every pixel (branch-free, so the compiler vectorises it), then
  // the binning (a scatter) of those that land in the window.
  const int n = (disparity.width() + stride - 1) / stride;
  row_cell_.resize(static_cast<std::size_t>(n));
  row_height_.resize(static_cast<std::size_t>(n));
  row_class_.resize(static_cast<std::size_t>(n));
  int* cell_of = row_cell_.data();
  float* height_of = row_height_.data();
  std::uint8_t* class_of = row_class_.data();
  const float floor_tolerance = static_cast<float>(occlusion_.floor_tolerance_m);
  const float fcols = static_cast<float>(cols), frows = static_cast<float>(rows);
  if (occlusion_.enabled) startColumns(n, stride);
  int binned = 0;
  // Bottom-up (the order does not matter to the bins; the occlusion scan walks up each column).
  const int last_row = (disparity.height() - 1) / stride * stride;
  for (int v = last_row; v >= 0; v -= stride) {
    const float* d = disparity.row(v);
    const Eigen::Vector3f ray0 = R.col(2) + R.col(1) * ((static_cast<float>(v) - static_cast<float>(g.cy_px)) * inv_f);
    for (int k = 0; k < n; ++k) {
      const int u = k * stride;
      const float dd = d[u] + doffs;
      const bool valid = dd > 0.0f;  // false for NaN (invalid) and behind the camera
      const float z = bf / (valid ? dd : 1.0f);
      const float du_px = static_cast<float>(u) - cx;
      const float rx = ray0.x() + du.x() * du_px, ry = ray0.y() + du.y() * du_px, rz = ray0.z() + du.z() * du_px;
      const float fi = (t.x() + z * rx - x0) * inv_cell, fj = (t.y() + z * ry - y0) * inv_cell;
      const bool inside = valid & (fi >= 0.0f) & (fj >= 0.0f) & (fi < fcols) & (fj < frows);  // & not &&: no branches
      cell_of[k] = inside ? static_cast<int>(fj) * cols + static_cast<int>(fi) : -1;
      const float h = t.z() + z * rz;
      height_of[k] = h;
      class_of[k] = static_cast<std::uint8_t>(valid) * static_cast<std::uint8_t>(1 + (std::abs(h) > floor_tolerance));
    }
    if (occlusion_.enabled && columns_.live > 0) scanColumnsUp(class_of, v, stride, frame, g);
    // Neighbouring pixels mostly fall in the same cell: count, min and max are kept in registers
    // along a run and written once, which breaks the store-to-load chain through memory.
    int run_cell = -1;
    std::uint32_t run_count = 0;
    float run_min = 0, run_max = 0;
    auto flush = [&] {
      if (run_cell < 0) return;
      count_[run_cell] += run_count;
      min_h_[run_cell] = std::min(min_h_[run_cell], run_min);
      max_h_[run_cell] = std::max(max_h_[run_cell], run_max);
      binned += static_cast<int>(run_count);
    };
    for (int k = 0; k < n; ++k) {
      const int cell = cell_of[k];
      if (cell < 0) continue;
      const float h = height_of[k];
      if (cell != run_cell) {
        flush();
        run_cell = cell, run_count = 0, run_min = h, run_max = h;
      }
      ++run_count;
      run_min = std::min(run_min, h);
      run_max = std::max(run_max, h);
      histogramAdd(cell, h);
    }
    flush();
  }
  if (occlusion_.enabled) {
    for (std::size_t k = 0; k < static_cast<std::size_t>(n); ++k)
      if (!columns_.done[k] && holeVotes(columns_.gap[k], columns_.floor_run[k], columns_.from_bottom[k], min_gap_rows_, min_floor_rows_))
        voteOccluder(static_cast<int>(k) * stride, columns_.gap_row[k], columns_.floor_run[k] == 0, frame, g);
  }
  return binned;
}

void LocalGrid::startColumns(int n, int stride) {
  ColumnScans& c = columns_;
  const auto size = static_cast<std::size_t>(n);
  for (auto* v : {&c.floor_run, &c.gap, &c.done, &c.from_bottom, &c.votes}) v->assign(size, 0);
  c.gap_row.assign(size, -1);
  if (occlusion_.near_from_column_px > 0) {
    for (int k = 0; k < n; ++k) c.from_bottom[static_cast<std::size_t>(k)] = k * stride >= occlusion_.near_from_column_px;
  }
  c.live = n;
  min_floor_rows_ = (occlusion_.min_floor_px + stride - 1) / stride;
  min_gap_rows_ = (occlusion_.min_gap_px + stride - 1) / stride;
}

// Up each column from the bottom of the image: a floor run, then a hole of no matches that ends in
// something not floor or at the top of the image (then something hides the floor beyond the run).
// Where the floor resumes above a hole, the hole was a matching dropout, or something so low that
// the floor shows over it: one run goes on. The update is written without branches (the rare
// votes are collected and cast after it).
void LocalGrid::scanColumnsUp(const std::uint8_t* cls, int v, int stride, const FrameTransform& frame,
                              const RectifiedGeometry& g) {
  ColumnScans& c = columns_;
  const ScanRowResult r = scanRow(c.done.size(), cls, c.floor_run.data(), c.gap.data(), c.gap_row.data(), c.done.data(),
                                  c.from_bottom.data(), c.votes.data(), v, min_gap_rows_, min_floor_rows_);
  c.live = r.live;
  if (!r.any_vote) return;
  for (std::size_t k = 0; k < c.votes.size(); ++k)
    if (c.votes[k]) voteOccluder(static_cast<int>(k) * stride, c.gap_row[k], c.floor_run[k] == 0, frame, g);
}

void LocalGrid::voteOccluder(int u, int v, bool near, const FrameTransform& frame, const RectifiedGeometry& g) {
  // Where the floor seen through pixel (u, v) would be: its ray meets the ground plane.
  const Eigen::Matrix3d& R = frame.camera_to_level.linear();
  const Eigen::Vector3d& t = frame.camera_to_level.translation();
  const Eigen::Vector3d ray = R * Eigen::Vector3d((u - g.cx_px) / g.focal_px, (v - g.cy_px) / g.focal_px, 1.0);
  if (ray.z() >= -1e-6 || t.z() <= 0) return;  // at or above the horizon: no floor to hide
  const double s = -t.z() / ray.z();
  if (const auto cell = geometry_.cellAt(t.x() + s * ray.x(), t.y() + s * ray.y())) {
    const auto i = static_cast<std::size_t>(*cell);
    if (occluders_[i] != 0xFFFF) ++occluders_[i];
    if (near && near_occluders_[i] != 0xFFFF) ++near_occluders_[i];
  }
}

}  // namespace stereonav::mapping
