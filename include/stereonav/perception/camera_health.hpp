#pragma once
// Beyond the paper: whether a camera's image can show the robot anything. A lens cap, a dark room, a
// cable pulled out (a grabber that keeps delivering zeros) or a camera gone dead give a flat image:
// no disparity, hence no obstacles and no floor; a washed-out one, phantom obstacles. A robot that
// maps such frames drives on its memory and its encoders alone; the mission stops instead until the
// camera sees again (docs/faults.md).
#include "stereonav/core/image.hpp"

namespace stereonav::perception {

/// The standard deviation of the image's grey levels (every 4th pixel of every 4th row), in grey
/// levels; 0 for an empty image.
double greySpread(const ImageU8& image);

/// The share of the image's pixels (the same sample) at kSaturatedGrey or above: clipped white. A
/// lit indoor scene: none; a frame washed out by the sun or an exposure that overshoots: most of it.
double saturatedShare(const ImageU8& image);
inline constexpr int kSaturatedGrey = 250;

/// Whether the image's grey levels spread by at least `min_sigma` (a lit scene: tens of levels; a
/// black frame: 0; sensor noise behind a lens cap: about 1) and at most `max_saturated_share` of it
/// is clipped white (a washed-out frame shows as little, and what is left of it is the two cameras'
/// different clipping edges, which the matcher takes for obstacles: docs/faults.md).
inline bool imageSeesSomething(const ImageU8& image, double min_sigma, double max_saturated_share = 1.0) {
  return greySpread(image) >= min_sigma && (max_saturated_share >= 1.0 || saturatedShare(image) <= max_saturated_share);
}

}  // namespace stereonav::perception
