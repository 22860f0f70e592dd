// The fault layer: each kind spoils what it says and nothing else, within its window and share, the
// same for the same seed; and the spec's readers refuse bad input in one line.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/robot/faults.hpp"
#include "test_support.hpp"

namespace stereonav::robot {
namespace {

/// A robot whose every reading is known: 0.1 s cycles, both counters +10 a cycle (wrapping at 2^16),
/// the compass turning 0.01 rad a cycle, a pair whose pixels count up from the cycle number.
class ScriptedRobot final : public RobotIO {
 public:
  void command(const MotorCommand& c) override { commands.push_back({time_s, c}); }
  SensorFrame advance(double dt_s, bool want_stereo) override {
    time_s += dt_s;
    ++cycle;
    SensorFrame f;
    f.time_s = time_s;
    f.encoders = EncoderReading{.time_s = time_s,
                                .left_ticks = static_cast<std::uint32_t>(10 * cycle) & 0xffffu,
                                .right_ticks = static_cast<std::uint32_t>(10 * cycle) & 0xffffu};
    // The field as a level compass heading yaw sees it (north along +y of the world).
    const double yaw = 0.01 * cycle, north = std::numbers::pi / 2 - yaw;
    f.compass = CompassReading{.time_s = time_s, .yaw_rad = yaw, .pitch_rad = 0, .roll_rad = 0,
                               .field_body = Eigen::Vector3d(std::cos(north), std::sin(north), -1.0)};
    if (want_stereo) {
      StereoFrame s;
      s.time_s = time_s;
      s.left = ImageU8(32, 8, static_cast<std::uint8_t>(cycle));
      s.right = ImageU8(32, 8, static_cast<std::uint8_t>(cycle + 1));
      f.stereo = std::move(s);
    }
    return f;
  }
  double time_s = 0;
  int cycle = 0;
  std::vector<std::pair<double, MotorCommand>> commands;
};

FaultSpec specOf(const std::string& flag) { return FaultSpec{.faults = {parseFaultFlag(flag)}, .seed = std::nullopt}; }

/// `n` cycles through the fault layer, a pair every cycle.
std::vector<SensorFrame> drive(FaultyRobotIO& io, int n) {
  std::vector<SensorFrame> frames;
  for (int i = 0; i < n; ++i) frames.push_back(io.advance(0.1, true));
  return frames;
}

TEST(Faults, CompassSpikeDropoutAndStuck) {
  ScriptedRobot robot;
  FaultyRobotIO spike(robot, specOf("compass_spike:magnitude=90,from_s=0.45,to_s=0.75"), 1);
  const auto f = drive(spike, 10);
  for (int i = 0; i < 10; ++i) {
    const double truth = 0.01 * (i + 1), t = 0.1 * (i + 1);
    const double expected = t >= 0.45 && t < 0.75 ? wrapAngle(truth + std::numbers::pi / 2) : truth;
    EXPECT_NEAR(f[i].compass->yaw_rad, expected, 1e-12) << "cycle " << i;
    // The field turned with the heading: the heading read from it is the spiked one.
    const Eigen::Vector3d& b = f[i].compass->field_body;
    EXPECT_NEAR(angleDifference(std::numbers::pi / 2 - std::atan2(b.y(), b.x()), expected), 0.0, 1e-9) << "cycle " << i;
  }
  EXPECT_EQ(spike.counts().changed[static_cast<int>(FaultKind::kCompassSpike)], 3);

  ScriptedRobot robot2;
  FaultyRobotIO gone(robot2, specOf("compass_dropout:from_s=0.35"), 1);
  const auto g = drive(gone, 6);
  EXPECT_TRUE(g[2].compass.has_value());
  EXPECT_FALSE(g[3].compass.has_value());
  EXPECT_FALSE(g[5].compass.has_value());

  ScriptedRobot robot3;
  FaultyRobotIO stuck(robot3, specOf("compass_stuck:from_s=0.25,to_s=0.55"), 1);
  const auto s = drive(stuck, 7);
  EXPECT_NEAR(s[2].compass->yaw_rad, 0.03, 1e-12);
  EXPECT_NEAR(s[4].compass->yaw_rad, 0.03, 1e-12);  // stuck at its value from the fault's start...
  EXPECT_NEAR(s[4].compass->time_s, 0.5, 1e-12);    // ...with fresh time stamps
  EXPECT_NEAR(s[5].compass->yaw_rad, 0.06, 1e-12);  // and free again after it
}

TEST(Faults, EncoderGlitchDropoutWrapAndSlip) {
  ScriptedRobot robot;
  FaultyRobotIO glitch(robot, specOf("encoder_glitch:magnitude=500,from_s=0.25,to_s=0.35"), 3);
  const auto g = drive(glitch, 4);
  const auto off = [](std::uint32_t ticks) { return std::abs(static_cast<std::int16_t>(static_cast<std::uint16_t>(ticks - 30))); };
  EXPECT_EQ(std::min(off(g[2].encoders.left_ticks), off(g[2].encoders.right_ticks)), 0);  // one counter only...
  EXPECT_EQ(std::max(off(g[2].encoders.left_ticks), off(g[2].encoders.right_ticks)), 500);
  EXPECT_EQ(g[3].encoders.left_ticks, 40u);  // ...right again the next reading
  EXPECT_EQ(g[3].encoders.right_ticks, 40u);

  ScriptedRobot robot2;
  FaultyRobotIO stale(robot2, specOf("encoder_dropout:from_s=0.25,to_s=0.45"), 3);
  const auto d = drive(stale, 5);
  EXPECT_EQ(d[2].encoders.left_ticks, 20u);  // the board repeats its last reading, stamp and all
  EXPECT_NEAR(d[3].encoders.time_s, 0.2, 1e-12);
  EXPECT_EQ(d[4].encoders.left_ticks, 50u);

  ScriptedRobot robot3;
  FaultyRobotIO wrap(robot3, specOf("encoder_wrap:magnitude=25"), 3);
  const auto w = drive(wrap, 4);
  EXPECT_EQ(w[0].encoders.left_ticks, 65536u - 25 + 10);
  EXPECT_EQ(w[1].encoders.right_ticks, 65536u - 25 + 20);
  EXPECT_EQ(w[2].encoders.left_ticks, 5u);  // wrapped

  ScriptedRobot robot4;
  FaultyRobotIO slip(robot4, specOf("wheel_slip:magnitude=0.5,from_s=0.25,to_s=0.45"), 3);
  const auto s = drive(slip, 6);
  EXPECT_EQ(s[1].encoders.left_ticks, 20u);
  EXPECT_EQ(s[2].encoders.left_ticks, 35u);  // 10 ticks of travel counted as 15
  EXPECT_EQ(s[3].encoders.left_ticks, 50u);
  EXPECT_EQ(s[4].encoders.left_ticks, 60u);  // the extra ticks stay counted
  EXPECT_EQ(s[4].encoders.right_ticks, 50u);
}

TEST(Faults, StalledWheelAndLateCommands) {
  ScriptedRobot robot;
  constexpr double kBase = 0.26;
  FaultyRobotIO stall(robot, specOf("wheel_stall"), 1, kBase);
  stall.command(MotorCommand{.v_mps = 0.3, .omega_radps = 0.5, .pan_target_rad = 0, .tilt_target_rad = 0});
  const MotorCommand& c = robot.commands.back().second;
  EXPECT_NEAR(c.v_mps - c.omega_radps * kBase / 2, 0.0, 1e-12);                 // the left wheel stands
  EXPECT_NEAR(c.v_mps + c.omega_radps * kBase / 2, 0.3 + 0.5 * kBase / 2, 1e-12);  // the right as commanded

  ScriptedRobot robot2;
  FaultyRobotIO late(robot2, specOf("command_latency:magnitude=0.3"), 1);
  for (int i = 0; i < 8; ++i) {
    late.command(MotorCommand{.v_mps = 0.1 * i, .omega_radps = 0, .pan_target_rad = 0, .tilt_target_rad = 0});
    late.advance(0.1, false);
  }
  // At 0.4 s the motors run the command given at 0.1 s (cycle 1).
  EXPECT_NEAR(robot2.commands[4].second.v_mps, 0.1, 1e-12);
  EXPECT_NEAR(robot2.commands[7].second.v_mps, 0.4, 1e-12);
}

TEST(Faults, CameraFaults) {
  const auto one = [](const std::string& flag) {
    ScriptedRobot robot;
    FaultyRobotIO io(robot, specOf(flag), 1);
    return drive(io, 3);
  };
  EXPECT_FALSE(one("camera_drop")[1].stereo.has_value());
  const auto black = one("camera_black");
  EXPECT_EQ(black[1].stereo->left(3, 2), 0);
  EXPECT_EQ(black[1].stereo->right(3, 2), 0);
  const auto bright = one("camera_overexposed:magnitude=100");
  EXPECT_EQ(bright[1].stereo->left(0, 0), 200);  // cycle 2 * 100, clipped at 255 on the right (3 * 100)
  EXPECT_EQ(bright[1].stereo->right(0, 0), 255);
  const auto lost = one("camera_lost");
  EXPECT_EQ(lost[1].stereo->left(0, 0), 2);
  EXPECT_EQ(lost[1].stereo->right(0, 0), 0);
  const auto desync = one("camera_desync");
  EXPECT_EQ(desync[0].stereo->right(0, 0), 2);  // the first pair has no earlier one to lag behind
  EXPECT_EQ(desync[2].stereo->right(0, 0), 3);  // the previous cycle's right image
  EXPECT_EQ(desync[2].stereo->left(0, 0), 3);

  // A bright column spreads over the blur's width along the rows and no further.
  struct Column final : public RobotIO {
    void command(const MotorCommand&) override {}
    SensorFrame advance(double, bool) override {
      SensorFrame s;
      s.stereo = StereoFrame{};
      s.stereo->left = ImageU8(20, 4, 0);
      s.stereo->right = ImageU8(20, 4, 0);
      for (int v = 0; v < 4; ++v) s.stereo->left(10, v) = 250;
      return s;
    }
  } column;
  FaultyRobotIO blurred(column, specOf("camera_blur:magnitude=5"), 1);
  const SensorFrame b = blurred.advance(0.1, true);
  EXPECT_EQ(b.stereo->left(10, 1), 50);
  EXPECT_EQ(b.stereo->left(8, 1), 50);
  EXPECT_EQ(b.stereo->left(7, 1), 0);
  EXPECT_EQ(b.stereo->left(12, 3), 50);
}

TEST(Faults, ClockAndBumper) {
  ScriptedRobot robot;
  FaultyRobotIO back(robot, specOf("clock_backwards:from_s=0.35,magnitude=1"), 1);
  const auto b = drive(back, 5);
  EXPECT_NEAR(b[2].time_s, 0.3, 1e-12);
  EXPECT_NEAR(b[3].time_s, -0.6, 1e-12);
  EXPECT_NEAR(b[3].encoders.time_s, -0.6, 1e-12);
  EXPECT_NEAR(b[3].compass->time_s, -0.6, 1e-12);
  EXPECT_NEAR(b[3].stereo->time_s, -0.6, 1e-12);

  ScriptedRobot robot2;
  FaultyRobotIO jitter(robot2, specOf("clock_jitter:magnitude=0.01"), 5);
  double sum2 = 0;
  const int n = 2000;
  for (const SensorFrame& f : drive(jitter, n)) {
    EXPECT_NE(f.encoders.time_s, f.time_s);
    sum2 += (f.encoders.time_s - f.time_s) * (f.encoders.time_s - f.time_s);
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.01, 0.001);

  ScriptedRobot robot3;
  FaultyRobotIO chatter(robot3, specOf("bumper_chatter:from_s=0.15,to_s=0.25"), 1);
  const auto c = drive(chatter, 3);
  EXPECT_FALSE(c[0].bumper);
  EXPECT_TRUE(c[1].bumper);
  EXPECT_FALSE(c[2].bumper);
}

TEST(Faults, ShareIsDrawnAndTheSameForTheSameSeed) {
  const auto hits = [](std::uint64_t seed) {
    ScriptedRobot robot;
    FaultyRobotIO io(robot, specOf("compass_dropout:share=0.25"), seed);
    std::vector<bool> dropped;
    for (int i = 0; i < 4000; ++i) dropped.push_back(!io.advance(0.1, false).compass);
    return dropped;
  };
  const std::vector<bool> a = hits(1), b = hits(1), c = hits(2);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  const double share = static_cast<double>(std::count(a.begin(), a.end(), true)) / static_cast<double>(a.size());
  EXPECT_NEAR(share, 0.25, 0.03);
  // The spec's own seed overrides the mission's.
  ScriptedRobot r1, r2;
  FaultSpec seeded = specOf("compass_dropout:share=0.5");
  seeded.seed = 9;
  FaultyRobotIO s1(r1, seeded, 1), s2(r2, seeded, 2);
  for (int i = 0; i < 200; ++i) EXPECT_EQ(s1.advance(0.1, false).compass.has_value(), s2.advance(0.1, false).compass.has_value());
}

TEST(Faults, SpecFileAndFlags) {
  const FaultSpec spec = parseFaultSpec(
      "seed: 7\nfaults:\n  - {kind: compass_spike, share: 0.05}\n  - kind: camera_black\n    from_s: 20\n    to_s: 30\n",
      "f.yaml");
  ASSERT_EQ(spec.faults.size(), 2u);
  EXPECT_EQ(spec.seed, 7u);
  EXPECT_EQ(spec.faults[1].kind, FaultKind::kCameraBlack);
  EXPECT_DOUBLE_EQ(spec.faults[0].magnitudeOrDefault(), 180.0);
  EXPECT_EQ(describeFaults(spec), "compass_spike:share=0.05;camera_black:from_s=20,to_s=30;seed=7");
  // The description reads back as the same faults.
  FaultSpec again;
  for (const char* part : {"compass_spike:share=0.05", "camera_black:from_s=20,to_s=30"}) again.faults.push_back(parseFaultFlag(part));
  again.seed = 7;
  EXPECT_EQ(describeFaults(again), describeFaults(spec));
  EXPECT_TRUE(parseFaultSpec("", "empty.yaml").empty());

  const auto bad_file = [](const std::string& yaml, const std::string& says) {
    try {
      parseFaultSpec(yaml, "f.yaml");
      ADD_FAILURE() << "taken: " << yaml;
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(says), std::string::npos) << m;
      EXPECT_NE(m.find("f.yaml"), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  };
  bad_file("faults:\n  - {kind: compass_spikes}\n", "not a fault kind; the kinds: compass_spike");
  bad_file("faults:\n  - {kind: compass_spike, share: 0}\n", "share 0 must be in (0, 1]");
  bad_file("faults:\n  - {kind: camera_black, from_s: 30, to_s: 20}\n", "need 0 <= from_s < to_s");
  bad_file("faults:\n  - {kind: camera_black, magnitude: 3}\n", "camera_black takes no magnitude");
  bad_file("faults:\n  - {kind: encoder_glitch, magnitude: 1e9}\n", "outside");
  bad_file("faults:\n  - {kind: camera_black, when: 3}\n", "when");
  bad_file("faults: 3\n", "must be a list");
  bad_file("fault:\n  - {kind: camera_black}\n", "fault");
  bad_file("faults:\n  - {share: 0.5}\n", "kind");

  for (const auto& [flag, says] : std::vector<std::pair<std::string, std::string>>{
           {"compass", "unknown fault kind 'compass'"},
           {"compass_spike:share", "write KIND[:key=value,...]"},
           {"compass_spike:share=x", "write KIND[:key=value,...]"},
           {"compass_spike:every=3", "unknown key 'every'"},
           {"compass_spike:share=2", "share 2 must be in (0, 1]"},
           {"camera_blur:magnitude=1", "outside [2, 101] px"}}) {
    test::expectErrorMentioning([&] { parseFaultFlag(flag); }, says);
  }
  test::expectErrorMentioning([] { loadFaultSpec("/nonexistent/faults.yaml"); }, "no such file");
}

}  // namespace
}  // namespace stereonav::robot
