#pragma once
// The plain-loop reference of the matcher, written for clarity, not speed: eq. 9 evaluated window by
// window, then the same filters as SadMatcher (except speckle removal), each in its most direct
// form. Tests require the optimised matcher to equal it exactly. Border rule shared with SadMatcher:
// pixels outside the image replicate the nearest edge pixel; a disparity whose match would leave
// the right image (u - d < 0) is not a candidate; ties go to the smaller disparity.
#include "stereonav/core/image.hpp"
#include "stereonav/stereo/sad_matcher.hpp"

namespace stereonav::stereo {

/// Honours every option but speckle_window_px and threads. Slow (O(w h D m^2)); for tests.
DisparityImage referenceMatch(const ImageU8& left, const ImageU8& right, const SadMatcherOptions& options);

/// eq. 9 alone: winner takes all, integer disparities, no prefilter and no filters.
DisparityImage referenceSad(const ImageU8& left, const ImageU8& right, int min_disparity_px, int num_disparities,
                            int block_size);

}  // namespace stereonav::stereo
