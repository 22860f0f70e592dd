#pragma once
// KITTI odometry's files (the layout of ../shared/data/sequences/): calib.txt with rows `P0: ...` and
// `P1: ...`, the 3x4 projection matrices of the rectified left and right grey cameras; poses.txt, one
// 3x4 row-major [R|t] a frame (the left camera in frame 0's camera frame: x right, y down, z forward);
// the image pairs in left/ and right/ (or KITTI's own image_0/ and image_1/), the same names in both.
#include <filesystem>
#include <vector>

#include <Eigen/Geometry>

#include "stereonav/core/stereo_geometry.hpp"

namespace stereonav::io {

/// The rectified geometry for images of `width_px` x `height_px`: focal and principal point from P0,
/// baseline -P1[0,3] / P1[0,0]. Throws Error naming the file and the missing or malformed row.
RectifiedGeometry readKittiCalibration(const std::filesystem::path& path, int width_px, int height_px);

/// Every row of a poses.txt (12 numbers, a rotation that is one to 1e-3); a missing final newline is
/// fine. Throws Error naming the file and line.
std::vector<Eigen::Isometry3d> readKittiPoses(const std::filesystem::path& path);

struct KittiSequence {
  std::filesystem::path dir;
  RectifiedGeometry geometry;
  std::vector<std::filesystem::path> left, right;  ///< a pair a frame, in name order
  std::vector<Eigen::Isometry3d> poses;            ///< the left camera's, one a frame (empty: no poses.txt)
  std::vector<double> times_s;                     ///< times.txt, or 10 Hz from 0 without one
};

/// Lists a sequence directory and checks it: every left image has its right, the first image's size
/// gives the geometry, poses.txt (when `require_poses`, or present) has one row a pair. Throws Error
/// with a one-line reason naming the file.
KittiSequence openKittiSequence(const std::filesystem::path& dir, bool require_poses);

}  // namespace stereonav::io
