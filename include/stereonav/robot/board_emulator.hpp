#pragma once
// The board emulator: the simulator behind a pseudo-terminal, speaking docs/protocol.md exactly as
// the firmware would (HELLO, S every 10 ms, M every 50 ms, the watchdog, the emergency stop), and
// serving its rendered stereo pairs on a Unix socket (the camera link). `stereonav sim board` runs
// it; `stereonav run --robot serial:PTY --camera sim:SOCKET` drives it from another process.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "stereonav/sim/simulated_robot_io.hpp"
#include "stereonav/sim/world.hpp"

namespace stereonav::robot {

struct BoardEmulatorOptions {
  double line_noise = 0.0;  ///< the share of board lines garbled on the way (one byte changed) [0, 1]
  double speed = 1.0;       ///< board seconds per wall second (tests run faster than real time)
  int watchdog_ms = 300;
  std::uint64_t noise_seed = 1;
  std::string camera_socket;  ///< the camera link's path ("" = no cameras)
  double earth_field_nt = 50000.0;
  void validate() const;
};

struct EmulatorCounters {
  long long lines_sent = 0, garbled = 0, unsent = 0;  ///< unsent: the host did not read (buffer full)
  long long host_lines = 0, host_bad = 0;
  long long watchdog_stops = 0, pairs = 0;
};

class BoardEmulator {
 public:
  /// Opens the pseudo-terminal and the camera socket; throws Error (no pty, a socket path in use).
  BoardEmulator(const sim::World& world, const sim::SimulationOptions& simulation, const BoardEmulatorOptions& options);
  ~BoardEmulator();
  BoardEmulator(const BoardEmulator&) = delete;
  BoardEmulator& operator=(const BoardEmulator&) = delete;

  const std::string& devicePath() const;  ///< the host's end: /dev/pts/N
  const std::string& cameraSocket() const;
  /// Serves until `stop` is set (looked at every few milliseconds).
  void run(const std::atomic<bool>& stop);

  const sim::SimulatedRobotIO& simulator() const;
  const EmulatorCounters& counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stereonav::robot
