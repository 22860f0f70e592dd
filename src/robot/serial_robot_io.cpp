#include "stereonav/robot/serial_robot_io.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"
#include "stereonav/io/json.hpp"

namespace stereonav::robot {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kMaxPairAge_s = 0.1;  ///< a pair further than this from the cycle's time is dropped

int msLeft(Clock::time_point deadline) {
  return static_cast<int>(
      std::max<long long>(0, std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count()));
}

int clampedMilli(double value) { return static_cast<int>(std::lround(std::clamp(value * 1000.0, -1e9, 1e9))); }

}  // namespace

SerialRobotIO::SerialRobotIO(const SerialRobotOptions& options, std::unique_ptr<StereoSource> camera)
    : options_(options),
      port_(std::make_unique<SerialPort>(options.port.path, options.port.baud)),
      camera_(std::move(camera)) {
  const std::string& path = options_.port.path;
  send(HostHello{});
  const auto deadline = Clock::now() + std::chrono::milliseconds(clampedMilli(options_.handshake_timeout_s));
  while (!have_hello_ && msLeft(deadline) > 0) pump(msLeft(deadline));
  if (!have_hello_) {
    throw Error(
        fmt::format("board at {}: no HELLO answer within {:.1f} s (the wrong port, the wrong baud rate, or no "
                    "firmware?)",
                    path, options_.handshake_timeout_s));
  }
  if (hello_.version != kProtocolVersion) {
    throw Error(
        fmt::format("board at {}: it speaks protocol version {}, this stereonav version {} (update its firmware "
                    "or stereonav; docs/protocol.md)",
                    path, hello_.version, kProtocolVersion));
  }
  const positioning::OdometryGeometry& o = options_.odometry;
  if (hello_.encoder_bits != o.counter_bits || hello_.ticks_per_rev != o.ticks_per_rev) {
    throw Error(
        fmt::format("board at {}: its encoders count {} ticks per revolution on {}-bit counters, the robot "
                    "config says {} on {}: set odometry.ticks_per_rev and odometry.counter_bits to the board's",
                    path, hello_.ticks_per_rev, hello_.encoder_bits, o.ticks_per_rev, o.counter_bits));
  }
  // The first state line starts the clock.
  const auto first = Clock::now() + std::chrono::milliseconds(clampedMilli(options_.handshake_timeout_s));
  while (history_.empty() && msLeft(first) > 0) pump(msLeft(first));
  if (history_.empty()) throw Error(fmt::format("board at {}: answered HELLO but sends no state lines", path));
}

SerialRobotIO::~SerialRobotIO() {
  send(DriveCommand{});  // when the port went away, the board's watchdog stops the motors
}

void SerialRobotIO::send(const HostMessage& m) {
  if (counters_.port_lost) return;
  try {
    port_->write(formatLine(tx_seq_++, m));
  } catch (const Error& e) {
    counters_.port_lost = true;
    fmt::print(stderr, "{}\n", e.what());
  }
}

void SerialRobotIO::command(const MotorCommand& c) {
  // Non-finite commands never go out: the stack's NaN would be the board's garbage.
  const auto finite = [](double x) { return std::isfinite(x) ? x : 0.0; };
  send(DriveCommand{clampedMilli(finite(c.v_mps)), clampedMilli(finite(c.omega_radps))});
  send(HeadCommand{clampedMilli(finite(c.pan_target_rad)), clampedMilli(finite(c.tilt_target_rad))});
  ++counters_.commands;
}

double SerialRobotIO::boardSeconds(std::uint32_t t_ms) {
  if (!first_ms_) first_ms_ = last_ms_ = t_ms;
  if (t_ms < last_ms_ && last_ms_ - t_ms > (1u << 31)) ++wraps_;  // the 32-bit ms counter wrapped (49.7 days)
  last_ms_ = t_ms;
  const double ms = static_cast<double>(wraps_) * 4294967296.0 + t_ms - static_cast<double>(*first_ms_);
  return ms * 1e-3;
}

void SerialRobotIO::handle(const Parsed<BoardMessage>& p) {
  switch (p.error) {
    case LineError::kNone:
      break;
    case LineError::kChecksum:
      ++counters_.bad_checksum;
      return;
    case LineError::kFraming:
      ++counters_.bad_framing;
      return;
    case LineError::kUnknownType:
      ++counters_.unknown_type;
      return;
    case LineError::kBadField:
      ++counters_.bad_field;
      return;
  }
  ++counters_.lines;
  if (rx_seq_) counters_.lost += static_cast<std::uint16_t>(p.seq - static_cast<std::uint16_t>(*rx_seq_ + 1));
  rx_seq_ = p.seq;
  if (const auto* h = std::get_if<BoardHello>(&*p.message)) {
    hello_ = *h;
    have_hello_ = true;
  } else if (!have_hello_) {
    return;  // a board that talks before its HELLO: ignored
  } else if (const auto* s = std::get_if<StateLine>(&*p.message)) {
    const double t = boardSeconds(s->t_ms);
    if (!history_.empty() && t < history_.back().first) return;  // out of order: the newest counts
    history_.emplace_back(t, *s);
    if (history_.size() > 64) history_.pop_front();
  } else if (const auto* m = std::get_if<ImuLine>(&*p.message)) {
    if (!first_ms_) return;
    compass_ = compassFromImu(*m, boardSeconds(m->t_ms), options_.declination_rad, options_.earth_field_nt);
  } else if (std::holds_alternative<WatchdogLine>(*p.message)) {
    ++counters_.watchdog_stops;
  }
}

void SerialRobotIO::pump(int wait_ms) {
  if (counters_.port_lost) return;
  char buffer[4096];
  std::size_t n = 0;
  try {
    n = port_->read(buffer, sizeof buffer, std::chrono::milliseconds(wait_ms));
  } catch (const Error& e) {
    counters_.port_lost = true;
    fmt::print(stderr, "{}\n", e.what());
    return;
  }
  if (n == 0) return;
  splitter_.feed(std::string_view(buffer, n));
  while (const auto line = splitter_.next()) handle(parseBoardLine(*line));
  counters_.overlong = splitter_.overlong();
}

SensorFrame SerialRobotIO::advance(double dt_s, bool want_stereo) {
  const double target_s = time_s_ + dt_s;
  const auto deadline = Clock::now() + std::chrono::milliseconds(clampedMilli(dt_s + options_.late_s));
  pump(0);  // what came while the stack worked
  while (stateTime() + 1e-6 < target_s && msLeft(deadline) > 0 && !counters_.port_lost) pump(msLeft(deadline));
  SensorFrame frame;
  const auto take = [&frame](double t, const StateLine& s) {
    frame.time_s = t;
    frame.encoders = EncoderReading{t, s.left_ticks, s.right_ticks};
    frame.pan_rad = s.pan_mrad * 1e-3;
    frame.tilt_rad = s.tilt_mrad * 1e-3;
    frame.bumper = s.bumper;
  };
  take(history_.back().first, history_.back().second);
  if (stateTime() + 1e-6 < target_s) {  // late or silent: the host's clock goes on, the encoders' time stays behind
    ++counters_.late_cycles;
    frame.time_s = target_s;
  }
  if (want_stereo && camera_) {
    const auto at_ms =
        static_cast<std::uint32_t>(*first_ms_ + static_cast<std::uint32_t>(std::lround(target_s * 1000)));
    std::optional<StereoFrame> pair = camera_->grab(at_ms);
    if (pair && !camera_->boardClock()) {  // a camera on the host's clock: taken now, at the cycle's time
      pair->time_s = frame.time_s;
      frame.stereo = std::move(*pair);
    } else if (pair) {
      pair->time_s = static_cast<std::uint32_t>(std::lround(pair->time_s * 1000) - *first_ms_) * 1e-3;
      pump(0);  // the state line of the pair's moment came before the pair
      // The frame is the pair's moment where the board's state of that moment is known (a triggered
      // camera); otherwise the pair must be near the cycle's time, or it would be mapped from the wrong pose.
      const auto same = std::find_if(history_.begin(), history_.end(),
                                     [&](const auto& h) { return std::abs(h.first - pair->time_s) < 5e-4; });
      if (same != history_.end() && same->first + 1e-6 >= time_s_) {
        take(same->first, same->second);
        frame.stereo = std::move(*pair);
      } else if (std::abs(pair->time_s - frame.time_s) <= kMaxPairAge_s) {
        frame.stereo = std::move(*pair);
      } else {
        ++counters_.stale_pairs;
      }
    }
  }
  time_s_ = frame.time_s;
  if (compass_ && compass_->time_s <= frame.time_s + 1e-6) {
    frame.compass = compass_;
    compass_.reset();
  }
  return frame;
}

std::string SerialRobotIO::report() const {
  const LinkCounters& c = counters_;
  std::string s = fmt::format(
      "board {} ({}): {} lines, {} dropped ({} bad checksum, {} framing, {} unknown, {} bad field, {} overlong), {} "
      "lost, {} watchdog stops, {} late cycles{}",
      options_.port.path, hello_.firmware, c.lines, c.dropped(), c.bad_checksum, c.bad_framing, c.unknown_type,
      c.bad_field, c.overlong, c.lost, c.watchdog_stops, c.late_cycles, c.port_lost ? ", the port went away" : "");
  if (camera_) {
    const StereoSourceCounters& k = camera_->counters();
    s += fmt::format("; camera {}: {} pairs, {} failed, {} too far from their cycle", camera_->describe(), k.pairs,
                     k.failed + k.dropped, c.stale_pairs);
  }
  return s;
}

std::string SerialRobotIO::countersJson() const {
  const LinkCounters& c = counters_;
  const StereoSourceCounters k = camera_ ? camera_->counters() : StereoSourceCounters{};
  return fmt::format(
      "{{\n  \"port\": {},\n  \"firmware\": {},\n  \"lines\": {},\n  \"dropped\": {},\n"
      "  \"bad_checksum\": {},\n  \"bad_framing\": {},\n  \"unknown_type\": {},\n  \"bad_field\": {},\n"
      "  \"overlong\": {},\n  \"lost\": {},\n  \"watchdog_stops\": {},\n  \"late_cycles\": {},\n"
      "  \"commands\": {},\n  \"port_lost\": {},\n  \"camera_pairs\": {},\n  \"camera_failed\": {},\n"
      "  \"stale_pairs\": {}\n}}\n",
      io::jsonString(options_.port.path), io::jsonString(hello_.firmware), c.lines, c.dropped(), c.bad_checksum,
      c.bad_framing, c.unknown_type, c.bad_field, c.overlong, c.lost, c.watchdog_stops, c.late_cycles, c.commands,
      c.port_lost, k.pairs, k.failed + k.dropped, c.stale_pairs);
}

}  // namespace stereonav::robot
