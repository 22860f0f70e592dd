#pragma once
// Stereo pairs with exactly known disparity, for the matcher's tests and benchmarks: a continuous
// texture seen through a disparity field made of planar vertical strips (fronto-parallel, slanted,
// steps with their occluded strips). Scenes of 3D worlds come from sim::StereoRenderer.
#include <cstdint>
#include <vector>

#include "stereonav/core/image.hpp"

namespace stereonav::sim {

/// d(u, v) = d0_px + du * u + dv * v for left-image columns u in [u_begin, u_end).
struct DisparityStrip {
  double u_begin = 0, u_end = 1e9;
  double d0_px = 0, du = 0, dv = 0;
  double at(double u, double v) const { return d0_px + du * u + dv * v; }
};

struct SyntheticStereo {
  ImageU8 left, right;
  DisparityImage disparity;  ///< ground truth of the left view (px); NaN where unknown
  ImageU8 occluded;          ///< 255 where the left pixel is not visible in the right view
};

/// Left(u, v) = T(u, v); right(u_r, v) = T(u, v) of the nearest strip with u - d(u, v) = u_r.
/// noise_sigma: Gaussian sensor noise added to both views (grey levels).
SyntheticStereo makeShiftedTexturePair(int width, int height, const std::vector<DisparityStrip>& strips,
                                       std::uint64_t seed, double feature_px = 3.0, double noise_sigma = 0.0);

}  // namespace stereonav::sim
