// The serial driver against a scripted board on a pseudo-terminal: the handshake's refusals, and a
// link that garbles, loses, falls silent and goes away without a crash or a non-finite reading.
#include <fcntl.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <string>
#include <thread>

#include "stereonav/core/error.hpp"
#include "stereonav/robot/serial_robot_io.hpp"
#include "test_support.hpp"

namespace stereonav::robot {
namespace {

using namespace std::chrono_literals;

/// The board's end of a pseudo-terminal; `script` runs on its own thread with the master fd.
class FakeBoard {
 public:
  explicit FakeBoard(std::function<void(FakeBoard&)> script) {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
    EXPECT_GE(master_, 0);
    EXPECT_EQ(::grantpt(master_), 0);
    EXPECT_EQ(::unlockpt(master_), 0);
    char name[128];
    EXPECT_EQ(::ptsname_r(master_, name, sizeof name), 0);
    path_ = name;
    thread_ = std::thread([this, script] { script(*this); });
  }
  ~FakeBoard() {
    stop_ = true;
    thread_.join();
    if (master_ >= 0) ::close(master_);
  }
  const std::string& path() const { return path_; }
  bool stopping() const { return stop_.load(); }
  /// The next host line (empty after `timeout`).
  std::string hostLine(std::chrono::milliseconds timeout = 2000ms) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline && !stop_) {
      if (auto l = splitter_.next()) return *l;
      char b[256];
      const ssize_t n = ::read(master_, b, sizeof b);
      if (n > 0)
        splitter_.feed(std::string_view(b, static_cast<std::size_t>(n)));
      else
        std::this_thread::sleep_for(1ms);
    }
    return {};
  }
  void send(const std::string& bytes) {
    ASSERT_EQ(::write(master_, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  }
  void send(std::uint16_t seq, const BoardMessage& m) { send(formatLine(seq, m)); }
  void hangUp() {
    ::close(master_);
    master_ = -1;
  }
  int master() const { return master_; }

 private:
  int master_ = -1;
  std::string path_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  LineSplitter splitter_;
};

SerialRobotOptions optionsFor(const std::string& path) {
  SerialRobotOptions o;
  o.port.path = path;
  o.handshake_timeout_s = 0.5;
  o.late_s = 0.05;
  return o;
}

/// Answers HELLO as `hello`, then runs `then`.
std::function<void(FakeBoard&)> answering(BoardHello hello, std::function<void(FakeBoard&, std::uint16_t&)> then = {}) {
  return [hello, then](FakeBoard& b) {
    while (!b.stopping()) {
      const std::string l = b.hostLine(100ms);
      if (l.empty()) continue;
      const auto p = parseHostLine(l);
      if (p.message && std::holds_alternative<HostHello>(*p.message)) break;
    }
    std::uint16_t seq = 0;
    b.send(seq++, hello);
    if (then) then(b, seq);
  };
}

TEST(SerialRobotIO, RefusesAMissingPortABusyPortAndAFileThatIsNoTerminal) {
  test::expectErrorMentioning([] { SerialRobotIO(optionsFor("/dev/stereonav-no-such-port"), nullptr); },
                              "no such device");
  test::expectErrorMentioning([] { SerialRobotIO(optionsFor("/dev/null"), nullptr); }, "not a serial device");
  FakeBoard board([](FakeBoard&) {});
  const SerialPort first(board.path(), 115200);
  test::expectErrorMentioning([&] { SerialRobotIO(optionsFor(board.path()), nullptr); }, "in use by another program");
  test::expectErrorMentioning([] { parseSerialSpec("serial:/dev/ttyUSB0@12345"); }, "baud rate");
  test::expectErrorMentioning([] { parseSerialSpec("/dev/ttyUSB0"); }, "serial:PATH");
  EXPECT_EQ(parseSerialSpec("serial:/dev/ttyACM0@921600").baud, 921600);
}

TEST(SerialRobotIO, RefusesASilentBoardAnotherVersionAndOtherEncoders) {
  {
    FakeBoard silent([](FakeBoard& b) {
      while (!b.stopping()) std::this_thread::sleep_for(5ms);
    });
    test::expectErrorMentioning([&] { SerialRobotIO(optionsFor(silent.path()), nullptr); }, "no HELLO answer");
  }
  {
    FakeBoard v2(answering(BoardHello{.version = 2, .firmware = "future"}));
    test::expectErrorMentioning([&] { SerialRobotIO(optionsFor(v2.path()), nullptr); }, "protocol version 2");
  }
  {
    BoardHello hello;
    hello.ticks_per_rev = 4096;
    FakeBoard other(answering(hello));
    test::expectErrorMentioning([&] { SerialRobotIO(optionsFor(other.path()), nullptr); }, "4096 ticks per revolution");
  }
}

TEST(SerialRobotIO, CountsGarbageLostLinesAndSilenceAndSurvivesAnUnpluggedPort) {
  std::atomic<bool> unplug{false};
  BoardHello hello;
  hello.firmware = "test-board";
  FakeBoard board(answering(hello, [&](FakeBoard& b, std::uint16_t& seq) {
    std::uint32_t t = 5000, ticks = 65530;
    int sent = 0;
    while (!b.stopping()) {
      if (unplug) {
        b.hangUp();
        return;
      }
      if (sent == 120) {  // 0.4 s of silence: two and more cycles without a state line
        std::this_thread::sleep_for(400ms);
      }
      t += 10;
      ticks += 3;  // the 16-bit counter wraps in the first cycle
      ++sent;
      if (sent % 25 == 0) {
        b.send("$99,S,1,2,3*00\n");            // a bad checksum
        b.send("noise \x01\x02 $bad line\n");  // framing
        seq += 2;                              // two lines that never came
      }
      b.send(seq++, StateLine{t, ticks & 0xffffu, ticks & 0xffffu, 0, 524, false, 7400});
      if (sent % 5 == 0) b.send(seq++, ImuLine{t, {21650, -3120, -43180}, {0, 0, 1000}});
      std::this_thread::sleep_for(10ms);
    }
  }));
  SerialRobotIO io(optionsFor(board.path()), nullptr);
  EXPECT_EQ(io.board().firmware, "test-board");
  double last_t = -1, last_encoder_t = -1;
  int compass = 0;
  for (int cycle = 0; cycle < 20; ++cycle) {
    io.command(MotorCommand{0.1, std::nan(""), 0, 0.5});  // a NaN never goes out
    const SensorFrame f = io.advance(0.1, false);
    EXPECT_TRUE(std::isfinite(f.time_s));
    EXPECT_GT(f.time_s, last_t);
    EXPECT_GE(f.encoders.time_s, last_encoder_t);
    EXPECT_LE(f.encoders.left_ticks, 0xffffu);
    if (f.compass) {
      ++compass;
      EXPECT_TRUE(std::isfinite(f.compass->yaw_rad));
    }
    last_t = f.time_s;
    last_encoder_t = f.encoders.time_s;
  }
  const LinkCounters& c = io.counters();
  EXPECT_GE(c.bad_checksum, 4);
  EXPECT_GE(c.bad_framing, 4);
  EXPECT_GE(c.lost, 8);
  EXPECT_GE(c.late_cycles, 2) << "the 0.4 s silence";
  EXPECT_GT(compass, 5);
  EXPECT_FALSE(c.port_lost);
  // Unplugged: the frames go on, their encoders' time stays where the board fell silent.
  unplug = true;
  std::this_thread::sleep_for(50ms);
  SensorFrame f;
  for (int cycle = 0; cycle < 8; ++cycle) {
    io.command(MotorCommand{});
    f = io.advance(0.1, false);
  }
  EXPECT_TRUE(io.counters().port_lost);
  EXPECT_GE(f.time_s - f.encoders.time_s, 0.5) << "the survive layer's sensor time-out sees it";
  EXPECT_NE(io.report().find("the port went away"), std::string::npos);
}

}  // namespace
}  // namespace stereonav::robot
