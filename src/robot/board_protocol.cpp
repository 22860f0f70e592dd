#include "stereonav/robot/board_protocol.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <initializer_list>
#include <numbers>
#include <vector>

#include "stereonav/core/angles.hpp"

namespace stereonav::robot {
namespace {

std::uint8_t checksum(std::string_view body) {
  std::uint8_t x = 0;
  for (const char c : body) x ^= static_cast<std::uint8_t>(c);
  return x;
}

std::string frame(std::uint16_t seq, const std::string& body) {
  const std::string inner = fmt::format("{},{}", seq, body);
  return fmt::format("${}*{:02X}\n", inner, checksum(inner));
}

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

/// The fields of a line whose framing and checksum are good: SEQ, TYPE, then the values.
struct Fields {
  std::vector<std::string_view> f;
  std::string error;
  template <class T>
  bool get(std::size_t i, T& out, long long lo, long long hi) {
    if (i >= f.size()) return fail(fmt::format("field {} missing", i));
    long long v = 0;
    const auto [end, ec] = std::from_chars(f[i].data(), f[i].data() + f[i].size(), v);
    if (ec != std::errc() || end != f[i].data() + f[i].size() || v < lo || v > hi) {
      return fail(fmt::format("field {} '{}' is not an integer in [{}, {}]", i, f[i], lo, hi));
    }
    out = static_cast<T>(v);
    return true;
  }
  bool fail(std::string what) {
    if (error.empty()) error = std::move(what);
    return false;
  }
  bool count(std::size_t n) { return f.size() == n || fail(fmt::format("{} fields, expected {}", f.size(), n)); }
};

constexpr long long kU32 = 0xFFFFFFFFll;
constexpr long long kI32 = 0x7FFFFFFFll;

/// Checks `$...*CK` and splits the inside at commas; the sequence number is field 0.
template <class Message>
bool unframe(std::string_view line, Fields& fields, Parsed<Message>& out) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  const std::size_t star = line.rfind('*');
  if (line.size() < 4 || line.front() != '$' || star == std::string_view::npos || star + 3 != line.size()) {
    out.error = LineError::kFraming;
    out.detail = "not $...*CK";
    return false;
  }
  const std::string_view inner = line.substr(1, star - 1);
  unsigned ck = 0;
  const auto [end, ec] = std::from_chars(line.data() + star + 1, line.data() + line.size(), ck, 16);
  if (ec != std::errc() || end != line.data() + line.size()) {
    out.error = LineError::kFraming;
    out.detail = "checksum is not two hex digits";
    return false;
  }
  if (ck != checksum(inner)) {
    out.error = LineError::kChecksum;
    out.detail = fmt::format("checksum {:02X}, computed {:02X}", ck, checksum(inner));
    return false;
  }
  std::size_t start = 0;
  for (std::size_t i = 0; i <= inner.size(); ++i) {
    if (i == inner.size() || inner[i] == ',') {
      fields.f.push_back(inner.substr(start, i - start));
      start = i + 1;
    }
  }
  if (fields.f.size() < 2 || !fields.get(0, out.seq, 0, 65535)) {
    out.error = LineError::kFraming;
    out.detail = "no sequence number and type";
    return false;
  }
  return true;
}

template <class Message>
Parsed<Message> finish(Parsed<Message> out, Fields& fields, std::optional<Message> message) {
  if (!fields.error.empty() || !message) {
    out.error = LineError::kBadField;
    out.detail = fields.error.empty() ? "bad fields" : fields.error;
    return out;
  }
  out.message = std::move(message);
  return out;
}

/// Unframes `line`, refuses a type not in `types`, and decodes the fields with `decode`.
template <class Message, class Decode>
Parsed<Message> parseLine(std::string_view line, std::initializer_list<std::string_view> types, Decode decode) {
  Parsed<Message> out;
  Fields f;
  if (!unframe(line, f, out)) return out;
  const std::string_view type = f.f[1];
  if (std::find(types.begin(), types.end(), type) == types.end()) {
    out.error = LineError::kUnknownType;
    out.detail = fmt::format("type '{}'", type);
    return out;
  }
  return finish(std::move(out), f, decode(type, f));
}

}  // namespace

std::string_view toString(LineError e) {
  switch (e) {
    case LineError::kNone:
      return "none";
    case LineError::kFraming:
      return "framing";
    case LineError::kChecksum:
      return "checksum";
    case LineError::kUnknownType:
      return "unknown type";
    case LineError::kBadField:
      return "bad field";
  }
  return "?";
}

std::string formatLine(std::uint16_t seq, const BoardMessage& message) {
  return frame(seq, std::visit(Overloaded{
                                   [](const BoardHello& h) {
                                     return fmt::format("HELLO,{},{},{},{},{}", h.version, h.firmware, h.encoder_bits,
                                                        h.ticks_per_rev, h.watchdog_ms);
                                   },
                                   [](const StateLine& s) {
                                     return fmt::format("S,{},{},{},{},{},{},{}", s.t_ms, s.left_ticks, s.right_ticks,
                                                        s.pan_mrad, s.tilt_mrad, s.bumper ? 1 : 0, s.battery_mv);
                                   },
                                   [](const ImuLine& m) {
                                     return fmt::format("M,{},{},{},{},{},{},{}", m.t_ms, m.field_nt[0], m.field_nt[1],
                                                        m.field_nt[2], m.accel_mg[0], m.accel_mg[1], m.accel_mg[2]);
                                   },
                                   [](const WatchdogLine& w) { return fmt::format("WD,{}", w.t_ms); },
                               },
                               message));
}

std::string formatLine(std::uint16_t seq, const HostMessage& message) {
  return frame(seq,
               std::visit(Overloaded{
                              [](const HostHello& h) { return fmt::format("HELLO,{}", h.version); },
                              [](const DriveCommand& d) { return fmt::format("D,{},{}", d.v_mmps, d.omega_mradps); },
                              [](const HeadCommand& h) { return fmt::format("H,{},{}", h.pan_mrad, h.tilt_mrad); },
                              [](const EmergencyStop&) { return std::string("E"); },
                              [](const Resume&) { return std::string("R"); },
                          },
                          message));
}

Parsed<BoardMessage> parseBoardLine(std::string_view line) {
  return parseLine<BoardMessage>(line, {"HELLO", "S", "M", "WD"}, [](std::string_view type, Fields& f) {
    std::optional<BoardMessage> m;
    if (type == "HELLO" && f.count(7)) {
      BoardHello h;
      h.firmware = std::string(f.f[3]);
      if (f.get(2, h.version, 0, 9999) && (h.firmware.size() <= 24 || f.fail("firmware name over 24 characters")) &&
          f.get(4, h.encoder_bits, 8, 32) && f.get(5, h.ticks_per_rev, 1, 1000000) &&
          f.get(6, h.watchdog_ms, 10, 10000))
        m = h;
    } else if (type == "S" && f.count(9)) {
      StateLine s;
      int bumper = 0;
      if (f.get(2, s.t_ms, 0, kU32) && f.get(3, s.left_ticks, 0, kU32) && f.get(4, s.right_ticks, 0, kU32) &&
          f.get(5, s.pan_mrad, -4000, 4000) && f.get(6, s.tilt_mrad, -4000, 4000) && f.get(7, bumper, 0, 1) &&
          f.get(8, s.battery_mv, 0, 100000)) {
        s.bumper = bumper == 1;
        m = s;
      }
    } else if (type == "M" && f.count(9)) {
      ImuLine i;
      if (f.get(2, i.t_ms, 0, kU32) && f.get(3, i.field_nt[0], -kI32, kI32) && f.get(4, i.field_nt[1], -kI32, kI32) &&
          f.get(5, i.field_nt[2], -kI32, kI32) && f.get(6, i.accel_mg[0], -16000, 16000) &&
          f.get(7, i.accel_mg[1], -16000, 16000) && f.get(8, i.accel_mg[2], -16000, 16000))
        m = i;
    } else if (type == "WD" && f.count(3)) {
      WatchdogLine w;
      if (f.get(2, w.t_ms, 0, kU32)) m = w;
    }
    return m;
  });
}

Parsed<HostMessage> parseHostLine(std::string_view line) {
  return parseLine<HostMessage>(line, {"HELLO", "D", "H", "E", "R"}, [](std::string_view type, Fields& f) {
    std::optional<HostMessage> m;
    if (type == "HELLO" && f.count(3)) {
      HostHello h;
      if (f.get(2, h.version, 0, 9999)) m = h;
    } else if (type == "D" && f.count(4)) {
      DriveCommand d;
      if (f.get(2, d.v_mmps, -10000, 10000) && f.get(3, d.omega_mradps, -100000, 100000)) m = d;
    } else if (type == "H" && f.count(4)) {
      HeadCommand h;
      if (f.get(2, h.pan_mrad, -4000, 4000) && f.get(3, h.tilt_mrad, -4000, 4000)) m = h;
    } else if (type == "E" && f.count(2)) {
      m = EmergencyStop{};
    } else if (type == "R" && f.count(2)) {
      m = Resume{};
    }
    return m;
  });
}

void LineSplitter::feed(std::string_view bytes) {
  for (const char c : bytes) {
    if (c == '\n') {
      if (!discarding_ && !pending_.empty()) {
        if (pending_.back() == '\r') pending_.pop_back();
        buffer_ += pending_;
        buffer_ += '\n';
        ++ready_;
      }
      pending_.clear();
      discarding_ = false;
      continue;
    }
    if (discarding_) continue;
    if (pending_.empty() && c != '$') continue;  // noise between lines
    if (pending_.size() >= kMaxLineBytes) {
      ++overlong_;
      discarding_ = true;
      pending_.clear();
      continue;
    }
    pending_ += c;
  }
}

std::optional<std::string> LineSplitter::next() {
  if (ready_ == 0) return std::nullopt;
  const std::size_t end = buffer_.find('\n');
  std::string line = buffer_.substr(0, end);
  buffer_.erase(0, end + 1);
  --ready_;
  return line;
}

CompassReading compassFromImu(const ImuLine& imu, double time_s, double declination_rad, double earth_field_nt) {
  const Eigen::Vector3d up(imu.accel_mg[0], imu.accel_mg[1], imu.accel_mg[2]);
  CompassReading c;
  c.time_s = time_s;
  // Up in the body frame is (-sin p, sin r cos p, cos r cos p) for the body rotation Rz(yaw) Ry(p) Rx(r).
  c.pitch_rad = std::atan2(-up.x(), std::hypot(up.y(), up.z()));
  c.roll_rad = std::atan2(up.y(), up.z());
  c.field_body = Eigen::Vector3d(imu.field_nt[0], imu.field_nt[1], imu.field_nt[2]) / earth_field_nt;
  const Eigen::Vector3d h = (Eigen::AngleAxisd(c.pitch_rad, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(c.roll_rad, Eigen::Vector3d::UnitX())) *
                            c.field_body;
  c.yaw_rad = wrapAngle(0.5 * std::numbers::pi - declination_rad - std::atan2(h.y(), h.x()));
  return c;
}

std::array<int, 3> gravityMg(double pitch_rad, double roll_rad) {
  return {static_cast<int>(std::lround(-1000.0 * std::sin(pitch_rad))),
          static_cast<int>(std::lround(1000.0 * std::sin(roll_rad) * std::cos(pitch_rad))),
          static_cast<int>(std::lround(1000.0 * std::cos(roll_rad) * std::cos(pitch_rad)))};
}

}  // namespace stereonav::robot
