#pragma once
// The line protocol between the host and the robot's sensor/motor board (docs/protocol.md, version
// 1): ASCII lines `$SEQ,TYPE,FIELD,...*CK` with a per-direction sequence number and an XOR checksum,
// integers in stated units so that a microcontroller parses them without floating point. This file
// formats and parses every line of both directions; the board emulator and the serial driver share it.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "stereonav/core/sensors.hpp"

namespace stereonav::robot {

inline constexpr int kProtocolVersion = 1;
inline constexpr std::size_t kMaxLineBytes = 120;  ///< longer is garbage: counted and dropped

// Board -> host.
struct BoardHello {  ///< `HELLO`: the answer to the host's HELLO
  int version = kProtocolVersion;
  std::string firmware;       ///< no commas, at most 24 characters
  int encoder_bits = 16;      ///< the counters wrap at 2^encoder_bits
  int ticks_per_rev = 2048;
  int watchdog_ms = 300;      ///< the motors stop when no command came for this long
};
struct StateLine {  ///< `S`: encoders, head, bumper, battery, every 10 ms
  std::uint32_t t_ms = 0;     ///< the board's clock (wraps at 2^32)
  std::uint32_t left_ticks = 0, right_ticks = 0;
  int pan_mrad = 0, tilt_mrad = 0;  ///< the head's measured angles
  bool bumper = false;
  int battery_mv = 0;
};
struct ImuLine {  ///< `M`: magnetometer and accelerometer, every 50 ms
  std::uint32_t t_ms = 0;
  std::array<int, 3> field_nt{};  ///< body frame (x forward, y left, z up) [nT]
  std::array<int, 3> accel_mg{};  ///< the accelerometer at rest: +1000 mg along the body's up [mg]
};
struct WatchdogLine {  ///< `WD`: the watchdog stopped the motors
  std::uint32_t t_ms = 0;
};

// Host -> board.
struct HostHello {  ///< `HELLO`: opens the link; the board answers with its BoardHello
  int version = kProtocolVersion;
};
struct DriveCommand {  ///< `D`: body speeds (eq. 1), the board turns them into wheel speeds
  int v_mmps = 0, omega_mradps = 0;
};
struct HeadCommand {  ///< `H`: the pan-tilt head's targets
  int pan_mrad = 0, tilt_mrad = 0;
};
struct EmergencyStop {};  ///< `E`: motors off at once, latched until `R`
struct Resume {};         ///< `R`

using BoardMessage = std::variant<BoardHello, StateLine, ImuLine, WatchdogLine>;
using HostMessage = std::variant<HostHello, DriveCommand, HeadCommand, EmergencyStop, Resume>;

/// `$SEQ,...*CK\n` with CK the XOR of the bytes between `$` and `*`, two upper-case hex digits.
std::string formatLine(std::uint16_t seq, const BoardMessage& message);
std::string formatLine(std::uint16_t seq, const HostMessage& message);

enum class LineError { kNone, kFraming, kChecksum, kUnknownType, kBadField };
std::string_view toString(LineError e);

template <class Message>
struct Parsed {
  std::uint16_t seq = 0;
  std::optional<Message> message;
  LineError error = LineError::kNone;
  std::string detail;  ///< what was wrong, for the log
};
/// One line without its line ending. Never throws: a bad line is an error value.
Parsed<BoardMessage> parseBoardLine(std::string_view line);
Parsed<HostMessage> parseHostLine(std::string_view line);

/// Splits a byte stream into lines (LF or CRLF). A line longer than kMaxLineBytes is dropped and
/// counted; bytes before a `$` are skipped.
class LineSplitter {
 public:
  void feed(std::string_view bytes);
  std::optional<std::string> next();
  long long overlong() const { return overlong_; }

 private:
  std::string buffer_, pending_;
  bool discarding_ = false;
  long long overlong_ = 0;
  std::size_t ready_ = 0;
};

/// The compass reading of eq. 5's sensor from the board's magnetometer and accelerometer: pitch and
/// roll from gravity, the field levelled with them (tilt compensation), the heading from north with
/// the local declination; field in units of `earth_field_nt` (the stack's unit: the earth's field).
CompassReading compassFromImu(const ImuLine& imu, double time_s, double declination_rad, double earth_field_nt);
/// The accelerometer at rest for a body at `pitch_rad`, `roll_rad` (the inverse of compassFromImu's
/// tilt), in mg: what the board emulator sends.
std::array<int, 3> gravityMg(double pitch_rad, double roll_rad);

}  // namespace stereonav::robot
