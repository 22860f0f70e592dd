#include "stereonav/mapping/clearance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "stereonav/core/validate.hpp"

namespace stereonav::mapping {

std::uint16_t bodyBands(const ObstacleOptions& options) {
  const int n = std::clamp(static_cast<int>(std::ceil(options.overhang_limit_m / kClearanceBandM - 1e-9)), 2, kMaxClearanceBands);
  return static_cast<std::uint16_t>(((1u << n) - 1u) & ~1u);
}

double freeClearanceM(std::uint16_t free_bands) {
  int b = 1;
  while (b < kMaxClearanceBands && (free_bands >> b & 1u)) ++b;
  return b > 1 ? b * kClearanceBandM : 0.0;
}

namespace {

/// Every second pixel of every second row, holes (no match) taking the disparity of the nearest match
/// below them in their column; NaN where there is none (the image's bottom edge unmatched).
void fillHolesUpwards(const DisparityImage& disparity, float doffs, std::vector<float>& filled, int& fw, int& fh) {
  fw = (disparity.width() + 1) / 2;
  fh = (disparity.height() + 1) / 2;
  filled.resize(static_cast<std::size_t>(fw) * static_cast<std::size_t>(fh));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int r = fh - 1; r >= 0; --r) {
    const float* d = disparity.row(2 * r);
    float* out = filled.data() + static_cast<std::size_t>(r) * fw;
    const float* below = r + 1 < fh ? out + fw : nullptr;
    for (int c = 0; c < fw; ++c) {
      const float v = d[2 * c];
      const bool valid = v + doffs > 0.0f;  // false for NaN
      out[c] = valid ? v : (below ? below[c] : nan);
    }
  }
}

}  // namespace

void observeClearance(const DisparityImage& disparity, const RectifiedGeometry& g, const FrameTransform& frame,
                      const ObstacleOptions& options, double disparity_sigma_px, TerrainMap& map,
                      std::vector<float>& filled) {
  requireThat(g.focal_px > 0 && g.baseline_m > 0, "stereo geometry", g.focal_px, "a positive focal length and baseline");
  const std::uint16_t bands = bodyBands(options);
  const float doffs = static_cast<float>(g.doffs_px), bf = static_cast<float>(g.baseline_m * g.focal_px);
  int fw = 0, fh = 0;
  fillHolesUpwards(disparity, doffs, filled, fw, fh);
  // level -> camera: q = R^T (p - t).
  const Eigen::Matrix3f Rt = frame.camera_to_level.linear().transpose().cast<float>();
  const Eigen::Vector3f t = frame.camera_to_level.translation().cast<float>();
  const float f = static_cast<float>(g.focal_px), cx = static_cast<float>(g.cx_px), cy = static_cast<float>(g.cy_px);
  const float width = static_cast<float>(disparity.width()), height = static_cast<float>(disparity.height());
  const GridGeometry& grid = map.geometry;
  const float half_cell = static_cast<float>(0.5 * grid.cell_m), step = static_cast<float>(options.step_limit_m);
  const float sigma_per_z2 = static_cast<float>(disparity_sigma_px) / bf;
  constexpr float kBeyondM = 0.02f;  // the match must lie this far (plus 3 sigma of depth) past the band
  for (int cell = 0; cell < grid.size(); ++cell) {
    const Eigen::Vector2d c = grid.centre(cell);
    const float ground = std::isfinite(map.ground_m[cell]) ? map.ground_m[cell] : 0.0f;
    const Eigen::Vector2f centre(static_cast<float>(c.x()), static_cast<float>(c.y()));
    std::uint16_t free = 0;
    for (int b = 1; b < kMaxClearanceBands; ++b) {
      if (!(bands >> b & 1u)) continue;
      const Eigen::Vector3f sample(centre.x(), centre.y(), ground + static_cast<float>((b + 0.5) * kClearanceBandM));
      const Eigen::Vector3f q = Rt * (sample - t);
      if (q.z() < 0.1f) continue;  // behind or beside the camera
      const float u = f * q.x() / q.z() + cx, v = f * q.y() / q.z() + cy;
      if (!(u >= 0.0f && v >= 0.0f && u < width && v < height)) continue;
      const int col = std::min(static_cast<int>(u * 0.5f + 0.5f), fw - 1), row = std::min(static_cast<int>(v * 0.5f + 0.5f), fh - 1);
      const float d = filled[static_cast<std::size_t>(row) * fw + col];
      if (!(d + doffs > 0.0f)) continue;  // nothing matched at or below it: not seen
      const float z = bf / (d + doffs);
      if (z <= q.z() + kBeyondM + 3.0f * sigma_per_z2 * z * z) continue;  // the ray ended at or before the band
      // Where the ray ended: an obstacle in this very cell (above the climbable step) is not free space
      // beyond it; the floor of the cell, or anything past the cell, is.
      const Eigen::Vector3f end = t + (z / q.z()) * (sample - t);
      const bool in_cell = std::abs(end.x() - centre.x()) < half_cell && std::abs(end.y() - centre.y()) < half_cell;
      if (in_cell && end.z() - ground > step) continue;
      free = static_cast<std::uint16_t>(free | (1u << b));
    }
    map.free_bands[cell] = free;
  }
}

}  // namespace stereonav::mapping
