#pragma once
// A real robot behind RobotIO: the sensor/motor board over a serial line (docs/protocol.md) and a
// stereo source. Time is the board's clock (from its first state line, in seconds), so a cycle's
// advance() waits until the board has lived dt_s more. Whatever the line does (garbage, a bad
// checksum, lost lines, a late or silent board, an unplugged adapter) is counted and reported and
// never reaches the stack as a number: a silent board leaves the encoders' time behind, and the
// survive layer stops the robot on it (SurviveOptions::sensor_timeout_s).
#include <deque>
#include <memory>
#include <string>
#include <utility>

#include "stereonav/core/robot_io.hpp"
#include "stereonav/positioning/dead_reckoning.hpp"
#include "stereonav/robot/board_protocol.hpp"
#include "stereonav/robot/serial_port.hpp"
#include "stereonav/robot/stereo_source.hpp"

namespace stereonav::robot {

struct SerialRobotOptions {
  SerialSpec port;
  positioning::OdometryGeometry odometry;  ///< what the board's HELLO must agree with
  double declination_rad = 0.0;            ///< magnetic north east of true north
  double earth_field_nt = 50000.0;         ///< the compass's unit: the local earth field
  double handshake_timeout_s = 2.0;
  /// advance() waits at most this long past its dt_s for the board's state line (then the cycle
  /// goes on without fresh encoders: a late or silent board).
  double late_s = 0.2;
};

struct LinkCounters {
  long long lines = 0;  ///< good board lines
  long long bad_checksum = 0, bad_framing = 0, unknown_type = 0, bad_field = 0, overlong = 0;
  long long lost = 0;            ///< lines the sequence numbers say never arrived (garbled ones included)
  long long watchdog_stops = 0;  ///< the board's WD lines
  long long late_cycles = 0;     ///< cycles that ended without a fresh state line
  long long commands = 0;        ///< D lines sent
  long long stale_pairs = 0;     ///< stereo pairs taken too far from the cycle's time, dropped
  bool port_lost = false;        ///< the device went away
  long long dropped() const { return bad_checksum + bad_framing + unknown_type + bad_field + overlong; }
};

class SerialRobotIO final : public RobotIO {
 public:
  /// Opens the port and the link (HELLO); throws Error: the port (missing, busy), no answer, another
  /// protocol version, a board whose encoders disagree with the robot config.
  SerialRobotIO(const SerialRobotOptions& options, std::unique_ptr<StereoSource> camera);
  ~SerialRobotIO() override;  ///< stops the motors
  SerialRobotIO(const SerialRobotIO&) = delete;
  SerialRobotIO& operator=(const SerialRobotIO&) = delete;

  void command(const MotorCommand& command) override;
  SensorFrame advance(double dt_s, bool want_stereo) override;

  /// The stereo source, opened after the link (a busy port is refused before a camera is touched).
  void setCamera(std::unique_ptr<StereoSource> camera) { camera_ = std::move(camera); }
  const BoardHello& board() const { return hello_; }
  const LinkCounters& counters() const { return counters_; }
  const StereoSource* camera() const { return camera_.get(); }
  /// One line: the link's counters and the camera's, for the run's summary.
  std::string report() const;
  /// The same as a JSON object (the run's link.json).
  std::string countersJson() const;

 private:
  void send(const HostMessage& m);
  /// Reads what the board sent, waiting at most `wait_ms` for the first bytes.
  void pump(int wait_ms);
  void handle(const Parsed<BoardMessage>& p);
  double boardSeconds(std::uint32_t t_ms);

  SerialRobotOptions options_;
  std::unique_ptr<SerialPort> port_;
  std::unique_ptr<StereoSource> camera_;
  LineSplitter splitter_;
  BoardHello hello_;
  bool have_hello_ = false;
  std::uint16_t tx_seq_ = 0;
  std::optional<std::uint16_t> rx_seq_;
  LinkCounters counters_;
  // The board's clock unwrapped: its first state line is time 0.
  std::optional<std::uint32_t> first_ms_;
  std::uint32_t last_ms_ = 0;
  std::uint64_t wraps_ = 0;
  /// The last 0.64 s of state lines with their times (the newest last; never empty once constructed).
  std::deque<std::pair<double, StateLine>> history_;
  double stateTime() const { return history_.back().first; }
  std::optional<CompassReading> compass_;  ///< a reading not yet handed to the stack
  double time_s_ = 0;                      ///< the host's time of the last frame
};

}  // namespace stereonav::robot
