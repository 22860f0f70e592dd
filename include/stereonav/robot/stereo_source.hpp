#pragma once
// Where a real robot's stereo pairs come from, chosen by `--camera`: one interface for every source.
//   v4l2:/dev/video0,/dev/video1   two cameras, grabbed together, their timestamps compared
//   sbs:/dev/video0 | sbs:FILE     one side-by-side device or video (left half, right half)
//   video:L.avi,R.avi              two video files
//   files:DIR | files:L%02d.png,R%02d.png   an image sequence (DIR/left/, DIR/right/, as in ../shared/data/sequences)
//   sim:SOCKET                     the board emulator's rendered pairs (docs/protocol.md, "The emulator's cameras")
// All but sim: through OpenCV's VideoCapture; raw frames are rectified with a calibration from
// `stereonav calibrate`, already rectified ones take their geometry from a KITTI calib.txt.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "stereonav/core/robot_io.hpp"

namespace stereonav::robot {

struct StereoSourceCounters {
  long long pairs = 0;    ///< delivered
  long long failed = 0;   ///< asked for, none came (time-out, a broken frame)
  long long dropped = 0;  ///< came too far from the time they were asked for
};

class StereoSource {
 public:
  virtual ~StereoSource() = default;
  /// A rectified pair, taken at `board_ms` on the board's clock where the source is triggered (the
  /// emulator's), else now; its time_s is the board's clock [s] where the source knows it. Empty
  /// when none came (counted).
  virtual std::optional<StereoFrame> grab(std::uint32_t board_ms) = 0;
  virtual const StereoSourceCounters& counters() const = 0;
  virtual std::string describe() const = 0;
  /// The pairs' time_s is the board's clock (the emulator's); else the host stamps them.
  virtual bool boardClock() const { return false; }
};

struct StereoSourceOptions {
  /// A raw source's calibration (stereonav calibrate's YAML or XML: the pairs are rectified with it),
  /// or a KITTI calib.txt for pairs already rectified ("" = DIR/calib.txt for files:DIR).
  std::string calib;
  double max_skew_s = 0.02;  ///< two cameras' frames further apart than this are not a pair (dropped)
  void validate() const;
};

/// Opens the source of `spec` and reads its first pair (to check the size against the calibration).
/// Throws Error naming --camera (or --calib): a broken spec, a device or file that cannot be opened
/// or gives no frame, a missing calibration, a calibration for another image size, two cameras of
/// different sizes, a socket nobody serves.
std::unique_ptr<StereoSource> openStereoSource(const std::string& spec, const StereoSourceOptions& options = {});

/// The emulator's side: one pair as the camera link's frame (header, left, right).
std::string encodeCameraFrame(const StereoFrame& frame, std::uint32_t t_ms);
inline constexpr int kMaxCameraSidePx = 4096;  ///< a frame's width and height are refused beyond this

}  // namespace stereonav::robot
