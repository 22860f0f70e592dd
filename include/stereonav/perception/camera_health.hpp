#pragma once
// Beyond the paper: whether a camera's image can show the robot anything. A lens cap, a dark room, a
// cable pulled out (a grabber that keeps delivering zeros) or a camera gone dead give a flat image:
// no disparity, hence no obstacles and no floor. A robot that maps such frames drives on its memory
// and its encoders alone; the mission stops instead until the camera sees again (docs/faults.md).
#include "stereonav/core/image.hpp"

namespace stereonav::perception {

/// The standard deviation of the image's grey levels (every 4th pixel of every 4th row), in grey
/// levels; 0 for an empty image.
double greySpread(const ImageU8& image);

/// Whether the image's grey levels spread by at least `min_sigma` (a lit scene: tens of levels; a
/// black frame: 0; sensor noise behind a lens cap: about 1).
inline bool imageSeesSomething(const ImageU8& image, double min_sigma) { return greySpread(image) >= min_sigma; }

}  // namespace stereonav::perception
