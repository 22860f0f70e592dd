#pragma once
// Stereo products as files: disparity.pfm / disparity.png, depth.pfm / depth.png, points.ply.
#include <filesystem>
#include <string>
#include <vector>

#include "stereonav/core/stereo_products.hpp"

namespace stereonav::io {

/// Writes disparity.pfm and disparity.png (colour scale 0..num_disparities), and depth.pfm,
/// depth.png and points.ply where present; each file atomically. Returns the file names written.
std::vector<std::string> writeStereoProducts(const std::filesystem::path& dir, const StereoProducts& products,
                                             int num_disparities);

}  // namespace stereonav::io
