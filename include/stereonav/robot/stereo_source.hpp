#pragma once
// Where a real robot's stereo pairs come from, chosen by `--camera`: one interface for every source.
// `sim:SOCKET` reads the board emulator's rendered pairs over a Unix socket (the frame format is in
// docs/protocol.md, "The emulator's cameras").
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
};

/// `sim:SOCKET`; throws Error naming --camera for another or a broken spec, or a socket nobody serves.
std::unique_ptr<StereoSource> openStereoSource(const std::string& spec);

/// The emulator's side: one pair as the camera link's frame (header, left, right).
std::string encodeCameraFrame(const StereoFrame& frame, std::uint32_t t_ms);
inline constexpr int kMaxCameraSidePx = 4096;  ///< a frame's width and height are refused beyond this

}  // namespace stereonav::robot
