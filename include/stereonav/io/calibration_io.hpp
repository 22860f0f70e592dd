#pragma once
// OpenCV stereo calibration files (YAML or XML, as cv::FileStorage writes them):
// M1 D1 M2 D2 R T, optionally R1 R2 P1 P2 Q, plus stereonav's image_width / image_height and
// T_unit ("m", "cm" or "mm"; metres when absent). See docs/formats.md.
#include <filesystem>

#include "stereonav/core/stereo_geometry.hpp"

namespace stereonav::io {

/// Throws Error naming the file and the missing or malformed field.
StereoCalibration readStereoCalibration(const std::filesystem::path& path);
/// Writes YAML (or XML when the extension is .xml) atomically, T in metres.
void writeStereoCalibration(const std::filesystem::path& path, const StereoCalibration& calib);

}  // namespace stereonav::io
