#pragma once
// Beyond the paper: whether a stereo pair's two images are of one moment. A rectified pair taken
// together shows every point on the same row in both images (eq. 10-11's model); a pair whose right
// image is from another moment (a grabber that hands over a stale frame, two free-running cameras)
// does not, wherever the robot moved between the two: driving forward moves the near floor down the
// image, a turn with the head tilted rolls the image about its centre. Its timestamps may agree all
// the same. The matcher searches along rows only, so such a pair gives wrong depths, not holes: a
// ramp's side that looks drivable (docs/faults.md). This check matches a few textured patches of the
// left image in the right one over a few rows either side, and calls the pair out of sync when too
// many of them match best off their own row. Its blind spot: a surface nearer than the disparities
// searched has its true match beyond them, and a look-alike on another row may win (a box face
// 0.35 m ahead gave 12 of 13 matches off their rows); so the mission checks only pairs taken after
// the robot or its head moved, when a stale image would matter at all.
#include <string>

#include "stereonav/core/image.hpp"

namespace stereonav::perception {

struct PairSyncOptions {
  int grid_cols = 8, grid_rows = 6;  ///< one patch at most per cell of this grid over the image
  int window_px = 9;                 ///< the patch, odd
  int max_disparity_px = 128;        ///< the columns searched to the left of the patch's own
  int search_rows_px = 4;            ///< the rows searched above and below its own
  /// A patch is used when the smaller eigenvalue of its gradients' structure tensor, per pixel, is at
  /// least this (grey levels squared): a corner, not an edge, whose best row is well defined.
  double min_corner_strength = 4.0;
  /// ... and when its correlation with itself off_row_px rows up or down is at most this: texture
  /// drawn out along the columns matches itself on other rows, whatever the pair.
  double max_row_self_similarity = 0.8;
  /// Normalised cross-correlation of a match to count. A surface nearer than the disparities searched
  /// has its true match beyond them; the look-alikes found instead score below this (a box face
  /// 0.35 m ahead: 17 of 32 patches at 0.85, 1 at 0.93), true matches of a rendered pair above it.
  double min_score = 0.85;
  int off_row_px = 2;         ///< a match this many rows or more off its own is off
  double max_off_share = 0.4; ///< more of the matches off than this: out of sync
  int min_matches = 12;       ///< fewer matches decide nothing (the pair is taken as in sync)
  void validate() const;
};

struct PairSyncCheck {
  int patches = 0;  ///< textured patches tried
  int matched = 0;  ///< ... that matched in the right image (score >= min_score)
  int off_row = 0;  ///< ... best |row offset| >= off_row_px
  bool out_of_sync = false;
  double offShare() const { return matched > 0 ? static_cast<double>(off_row) / matched : 0.0; }
  std::string describe() const;  ///< one line, for logs and reports
};

/// Matches the patches (normalised cross-correlation over a window of rows and disparities) and
/// decides. The two images must have the same size; an image smaller than a patch and its search
/// decides nothing.
PairSyncCheck checkPairSync(const ImageU8& left, const ImageU8& right, const PairSyncOptions& options = {});

}  // namespace stereonav::perception
