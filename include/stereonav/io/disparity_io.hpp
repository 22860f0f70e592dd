#pragma once
// Ground-truth disparity files and the shared data's scene folders (../shared/data/README.md):
// PFM (float px, inf = unknown) or an integer PNG whose value / scale is the disparity.
#include <filesystem>
#include <optional>
#include <string>

#include "stereonav/core/image.hpp"

namespace stereonav::io {

/// PFM as it is; PNG (8- or 16-bit): value / scale px, value == unknown_value -> NaN. Throws Error.
DisparityImage readDisparity(const std::filesystem::path& path, double png_scale = 1.0, int unknown_value = 0);

/// A mask image: non-zero = evaluate. Colour masks are reduced to their first channel.
ImageU8 readMask(const std::filesystem::path& path);

/// One scene folder of shared/data/stereo/<set>/<scene>: left.png right.png disp_left.png meta.txt.
struct StereoScene {
  std::string name;
  std::filesystem::path left, right;
  DisparityImage ground_truth;      ///< left view, px, NaN = unknown
  std::optional<ImageU8> nonocc_mask;
  int num_disparities_16 = 0;       ///< smallest multiple of 16 above the largest disparity
};

/// Throws Error naming the folder and what is missing.
StereoScene readStereoScene(const std::filesystem::path& dir);

}  // namespace stereonav::io
