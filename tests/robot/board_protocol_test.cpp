#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <regex>

#include <Eigen/Geometry>

#include "stereonav/robot/board_protocol.hpp"

namespace stereonav::robot {
namespace {

TEST(BoardProtocol, ParsesEveryExampleLineOfTheProtocolDoc) {
  std::ifstream doc(std::string(STEREONAV_SOURCE_DIR) + "/docs/protocol.md");
  ASSERT_TRUE(doc.good());
  const std::regex example(R"(^(host|board)> (\$.*)$)");
  int board = 0, host = 0;
  for (std::string line; std::getline(doc, line);) {
    std::smatch m;
    if (!std::regex_match(line, m, example)) continue;
    if (m[1] == "board") {
      const auto p = parseBoardLine(m[2].str());
      EXPECT_TRUE(p.message.has_value()) << line << ": " << p.detail;
      ++board;
    } else {
      const auto p = parseHostLine(m[2].str());
      EXPECT_TRUE(p.message.has_value()) << line << ": " << p.detail;
      ++host;
    }
  }
  EXPECT_GE(board, 5);
  EXPECT_GE(host, 5);
}

TEST(BoardProtocol, FormatsAndParsesEveryMessageBothWays) {
  const StateLine s{4294967295u, 65535, 7, -1571, 524, true, 7420};
  const std::string line = formatLine(42, BoardMessage{s});
  ASSERT_EQ(line.back(), '\n');
  const auto p = parseBoardLine(std::string_view(line).substr(0, line.size() - 1));
  ASSERT_TRUE(p.message) << p.detail;
  EXPECT_EQ(p.seq, 42);
  const auto& back = std::get<StateLine>(*p.message);
  EXPECT_EQ(back.t_ms, s.t_ms);
  EXPECT_EQ(back.left_ticks, 65535u);
  EXPECT_EQ(back.pan_mrad, -1571);
  EXPECT_TRUE(back.bumper);
  std::string hello = formatLine(0, BoardMessage{BoardHello{1, "fw-2", 16, 2048, 300}});
  hello.pop_back();
  const auto ph = parseBoardLine(hello);
  ASSERT_TRUE(ph.message) << ph.detail;
  EXPECT_EQ(std::get<BoardHello>(*ph.message).firmware, "fw-2");
  for (const HostMessage& m : {HostMessage{HostHello{}}, HostMessage{DriveCommand{300, -150}}, HostMessage{HeadCommand{10, 524}},
                               HostMessage{EmergencyStop{}}, HostMessage{Resume{}}}) {
    std::string text = formatLine(65535, m);
    text.pop_back();
    const auto q = parseHostLine(text);
    ASSERT_TRUE(q.message) << text << ": " << q.detail;
    EXPECT_EQ(q.message->index(), m.index());
    EXPECT_EQ(q.seq, 65535);
  }
}

TEST(BoardProtocol, BadLinesAreErrorValuesNeverExceptions) {
  const auto err = [](std::string_view line) { return parseBoardLine(line).error; };
  EXPECT_EQ(err("$1,S,120350,3,65531,2,521,0,7418*5D"), LineError::kChecksum);  // one bit off
  EXPECT_EQ(err("$1,S,120350,3,65531,2,52"), LineError::kFraming);              // cut short
  EXPECT_EQ(err("1,S,120350*00"), LineError::kFraming);
  EXPECT_EQ(err(""), LineError::kFraming);
  EXPECT_EQ(err("$*00"), LineError::kFraming);
  EXPECT_EQ(err("$1,Q*" + std::string("00")), LineError::kChecksum);
  // Wrong field counts, ranges and characters, with good checksums.
  for (const char* body : {"1,S,1,2,3", "1,S,1,2,3,4,5,2,7", "1,S,-1,2,3,4,5,0,7", "1,M,1,2,3,x,5,6,7", "1,WD", "99999,WD,1",
                           "1,S,1,2,3,4,5,0,7,8"}) {
    std::uint8_t ck = 0;
    for (const char* c = body; *c; ++c) ck ^= static_cast<std::uint8_t>(*c);
    char tail[8];
    std::snprintf(tail, sizeof tail, "*%02X", ck);
    const auto p = parseBoardLine(std::string("$") + body + tail);
    EXPECT_FALSE(p.message) << body;
    EXPECT_NE(p.error, LineError::kNone) << body;
  }
  std::uint8_t ck = 0;
  for (const char c : std::string("1,Q,5")) ck ^= static_cast<std::uint8_t>(c);
  char unknown[32];
  std::snprintf(unknown, sizeof unknown, "$1,Q,5*%02X", ck);
  EXPECT_EQ(err(unknown), LineError::kUnknownType);
}

TEST(BoardProtocol, SplitterResynchronisesAfterNoiseAndDropsOverlongLines) {
  LineSplitter s;
  s.feed("garbage\x01\x02$0,WD,5*");
  EXPECT_FALSE(s.next());
  s.feed("14\r\nxx$1,WD,6*");
  s.feed("14\n");
  s.feed("$" + std::string(300, 'A') + "\n$2,WD,7*15\n");
  const auto a = s.next();
  ASSERT_TRUE(a);
  EXPECT_EQ(*a, "$0,WD,5*14");
  ASSERT_TRUE(s.next());
  const auto c = s.next();
  ASSERT_TRUE(c);
  EXPECT_EQ(*c, "$2,WD,7*15");
  EXPECT_FALSE(s.next());
  EXPECT_EQ(s.overlong(), 1);
}

TEST(BoardProtocol, CompassFromTheImuUndoesTheTiltItWasMadeWith) {
  // A body pitched 8 degrees nose down and rolled 5 degrees, heading 30 degrees, in a field that
  // points north and down; no declination.
  const double deg = std::numbers::pi / 180, pitch = 8 * deg, roll = 5 * deg, yaw = 30 * deg;
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const Eigen::Vector3d field_world(0.0, 0.45, -0.89);  // north is +y (yaw 90 degrees)
  const Eigen::Vector3d body = r.transpose() * field_world;
  ImuLine imu;
  for (int i = 0; i < 3; ++i) imu.field_nt[static_cast<std::size_t>(i)] = static_cast<int>(std::lround(body[i] * 50000));
  imu.accel_mg = gravityMg(pitch, roll);
  const CompassReading c = compassFromImu(imu, 1.5, 0.0, 50000);
  EXPECT_NEAR(c.pitch_rad, pitch, 2e-3);
  EXPECT_NEAR(c.roll_rad, roll, 2e-3);
  EXPECT_NEAR(c.yaw_rad, yaw, 3e-3);
  EXPECT_NEAR(c.field_body.norm(), field_world.norm(), 1e-4);
  EXPECT_EQ(c.time_s, 1.5);
}

}  // namespace
}  // namespace stereonav::robot
