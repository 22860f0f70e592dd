#pragma once
// The stereo sources through OpenCV's VideoCapture (v4l2:, sbs:, video:, files:).
#include <memory>
#include <string>

#include "stereonav/robot/stereo_source.hpp"

namespace stereonav::robot {

std::unique_ptr<StereoSource> openCaptureSource(const std::string& spec, const StereoSourceOptions& options);

}  // namespace stereonav::robot
