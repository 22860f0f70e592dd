#pragma once
// Pictures for people: a float map (disparity in px, depth in m) as a colour PNG with a legend bar
// that states the scale and unit; invalid (NaN) pixels are black.
#include <filesystem>
#include <string_view>

#include <opencv2/core/mat.hpp>

#include "stereonav/core/image.hpp"

namespace stereonav::io {

struct ColourScale {
  float min_value = 0.0f;  ///< maps to the first colour (dark blue, far for disparity)
  float max_value = 1.0f;  ///< maps to the last colour (red, near for disparity)
  std::string_view unit = "px";
};

/// Colour scale spanning the finite values of the image (a robust 1st..99th percentile).
ColourScale autoScale(const ImageF32& image, std::string_view unit);

/// Renders the image in the turbo colour map with a legend on the right. BGR, 8-bit.
cv::Mat colourise(const ImageF32& image, const ColourScale& scale);

void writeColourisedPng(const std::filesystem::path& path, const ImageF32& image, const ColourScale& scale);

}  // namespace stereonav::io
