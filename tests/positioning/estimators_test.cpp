#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/core/rng.hpp"
#include "stereonav/positioning/compass_calibration.hpp"
#include "stereonav/positioning/estimator.hpp"
#include "stereonav/sim/robot.hpp"

namespace stereonav::positioning {
namespace {

/// A clean reading: heading yaw, level, the earth field in the body frame (60 degrees dip), with a
/// magnetometer's least noise (a nano-unit that moves with the time): a real sensor never repeats a
/// reading to the last bit; a frozen one does (AFrozenCompassIsRefusedOnceTheRobotTurns).
CompassReading reading(double t, double yaw) {
  CompassReading c;
  c.time_s = t;
  c.yaw_rad = wrapAngle(yaw);
  const double north = 0.5 * std::numbers::pi - yaw;  // the field's direction seen from the body
  c.field_body = Eigen::Vector3d(std::cos(north), std::sin(north), -std::tan(degToRad(60)) + 1e-9 * std::sin(977.0 * t));
  return c;
}

OdometryGeometry odometry() {
  OdometryGeometry g;
  g.wheel_base_m = 0.25;
  g.ticks_per_rev = 1000;
  g.counter_bits = 32;
  return g;
}

constexpr double kMetresPerTick = 2 * std::numbers::pi * 0.05 / 1000;

/// Drives straight `metres` in 1 cm steps, feeding the compass `compass(t)` every 5 cm.
template <typename Compass>
void driveStraight(Estimator& e, double metres, double& t, std::uint32_t& ticks, Compass compass) {
  const int steps = static_cast<int>(metres / 0.01);
  for (int i = 0; i < steps; ++i) {
    t += 0.05;
    ticks += static_cast<std::uint32_t>(std::lround(0.01 / kMetresPerTick));
    e.updateEncoders(EncoderReading{t, ticks, ticks});
    if (i % 5 == 0) e.updateCompass(compass(t));
  }
}

TEST(ComplexPositioning, WrapsAtPlusMinus180Degrees) {
  // Heading 179 degrees by the encoders, the compass says -179: a 2 degree correction, not 358.
  auto e = makeEstimator(EstimatorKind::kComplex, odometry(), Pose2{0, 0, degToRad(179)});
  double t = 0;
  std::uint32_t ticks = 0;
  e->updateEncoders(EncoderReading{0, 0, 0});
  driveStraight(*e, 6.0, t, ticks, [](double tt) { return reading(tt, degToRad(-179)); });
  EXPECT_NEAR(std::abs(angleDifference(e->pose().yaw_rad, degToRad(-179))), 0.0, degToRad(0.3));
  EXPECT_LT(e->pose().x_m, -5.9);  // still driving west
}

TEST(ComplexPositioning, A180DegreeSpikeOver1MetreMovesTheHeadingLessThanTheGate) {
  for (const EstimatorKind kind : {EstimatorKind::kComplex, EstimatorKind::kEkf}) {
    auto e = makeEstimator(kind, odometry(), Pose2{0, 0, 0});
    double t = 0;
    std::uint32_t ticks = 0;
    e->updateEncoders(EncoderReading{0, 0, 0});
    driveStraight(*e, 3.0, t, ticks, [](double tt) { return reading(tt, 0.0); });
    // 1 m past an iron cabinet: the compass reads the opposite way (with a field that looks clean,
    // so only the angle gate can help).
    driveStraight(*e, 1.0, t, ticks, [](double tt) { return reading(tt, std::numbers::pi); });
    EXPECT_LT(std::abs(e->pose().yaw_rad), ComplexOptions{}.gate_rad) << toString(kind);
    EXPECT_GE(e->stats().compass_rejected, 20) << toString(kind);
  }
}

/// A complex estimator whose encoders' heading jumped 30 degrees (a wheel slipped on a bump) after
/// 2 m of agreement with the compass: the correction the compass now asks for lies beyond the gate.
/// The wheels slip: over half a second (ten readings, as a wheel can) the encoders see a 30 degree
/// turn left that the robot does not make. From `ticks` on both counters to (left, right).
void slipLeft(Estimator& e, double& t, std::uint32_t ticks, std::uint32_t& left, std::uint32_t& right) {
  const auto half = static_cast<std::uint32_t>(std::lround(0.5 * degToRad(30) * odometry().wheel_base_m / kMetresPerTick));
  for (std::uint32_t k = 1; k <= 10; ++k) {
    left = ticks - half * k / 10;
    right = ticks + half * k / 10;
    t += 0.05;
    e.updateEncoders(EncoderReading{t, left, right});
  }
}

std::unique_ptr<Estimator> afterASlip(const ComplexOptions& o, double& t, std::uint32_t& left, std::uint32_t& right) {
  auto e = makeEstimator(EstimatorKind::kComplex, odometry(), Pose2{}, o);
  e->updateEncoders(EncoderReading{0, 0, 0});
  std::uint32_t ticks = 0;
  driveStraight(*e, 2.0, t, ticks, [](double tt) { return reading(tt, 0.0); });
  // dtheta = (dR - dL) / B: the encoders turn 30 degrees left over half a second, the robot does not.
  slipLeft(*e, t, ticks, left, right);
  return e;
}

/// Drives straight on from (left, right) ticks, the compass reading `compass(t)` every 5 cm.
template <typename Compass>
void driveOn(Estimator& e, double metres, double& t, std::uint32_t& left, std::uint32_t& right, Compass compass) {
  const auto step = static_cast<std::uint32_t>(std::lround(0.01 / kMetresPerTick));
  for (int i = 0; i < static_cast<int>(metres / 0.01); ++i) {
    t += 0.05;
    left += step;
    right += step;
    e.updateEncoders(EncoderReading{t, left, right});
    if (i % 5 == 0) e.updateCompass(compass(t));
  }
}

TEST(Estimators, AFrozenCompassIsRefusedOnceTheRobotTurns) {
  // The compass freezes at 0 degrees; the robot then drives arcs that turn it 90 degrees left. The
  // estimators that fuse the compass with the encoders refuse the frozen readings and follow the
  // encoders' turn, where complex positioning would otherwise reacquire the steady 0 (compass_stuck,
  // docs/faults.md). (The compass estimator, whose heading is the compass's, can only hold its last.)
  for (const EstimatorKind kind : {EstimatorKind::kComplex, EstimatorKind::kEkf}) {
    auto e = makeEstimator(kind, odometry(), Pose2{});
    double t = 0;
    std::uint32_t left = 0, right = 0;
    e->updateEncoders(EncoderReading{0, 0, 0});
    const CompassReading frozen = reading(0, 0.0);
    // 90 degrees over 8 m of arcs: the right wheel 1 % further each step.
    const auto step = static_cast<std::uint32_t>(std::lround(0.01 / kMetresPerTick));
    const double turn_per_step = 0.5 * std::numbers::pi / 800;
    const auto extra = static_cast<std::uint32_t>(std::lround(turn_per_step * odometry().wheel_base_m / kMetresPerTick));
    for (int i = 0; i < 800; ++i) {
      t += 0.05;
      left += step;
      right += step + extra;
      e->updateEncoders(EncoderReading{t, left, right});
      if (i % 5 == 0) {
        CompassReading r = frozen;
        r.time_s = t;
        e->updateCompass(r);
      }
    }
    const double encoder_turn = extra * 800 * kMetresPerTick / odometry().wheel_base_m;
    EXPECT_NEAR(angleDifference(e->pose().yaw_rad, encoder_turn), 0.0, degToRad(3)) << toString(kind);
    EXPECT_GT(e->stats().by_status[static_cast<std::size_t>(ReadingStatus::kRejectedStuck)], 150) << toString(kind);
  }
}

TEST(Estimators, AnEncoderCounterGlitchIsRefusedAndAJumpForGoodIsTakenAsTheNewOrigin) {
  // 0.2 m/s straight, a reading every 0.1 s. One reading of the left counter is 500 ticks off (a bit
  // error), the next is right again: taken, it would turn the robot 17 degrees there and back and
  // move it 4 cm. Later the right counter jumps by 5000 ticks for good (a reset): after three
  // refused readings the counters restart from there, losing three readings' travel (6 cm).
  for (const EstimatorKind kind : kEstimatorKinds) {
    auto e = makeEstimator(kind, odometry(), Pose2{});
    const auto step = static_cast<std::uint32_t>(std::lround(0.02 / kMetresPerTick));
    std::uint32_t left = 0, right = 0, offset = 0;
    e->updateEncoders(EncoderReading{0, 0, 0});
    for (int k = 1; k <= 100; ++k) {
      left += step, right += step;
      if (k == 60) offset = 5000;
      const std::uint32_t glitch = k == 20 ? 500 : 0;
      e->updateEncoders(EncoderReading{0.1 * k, left + glitch, right + offset});
    }
    EXPECT_NEAR(e->pose().yaw_rad, 0.0, 1e-9) << toString(kind);
    EXPECT_NEAR(e->pose().x_m, 97 * step * kMetresPerTick, 1e-9) << toString(kind);
    EXPECT_NEAR(e->pose().y_m, 0.0, 1e-9) << toString(kind);
    EXPECT_EQ(e->stats().by_status[static_cast<std::size_t>(ReadingStatus::kRejectedImplausible)], 4) << toString(kind);
  }
  // Turning on the spot from a stand and stopping again stay plausible: each wheel from 0 to 0.4 m/s
  // and back within 0.1 s (4 m/s², nearly three times what the robot's motors give).
  auto e = makeEstimator(EstimatorKind::kComplex, odometry(), Pose2{});
  const auto fast = static_cast<std::uint32_t>(std::lround(0.04 / kMetresPerTick));
  e->updateEncoders(EncoderReading{0, 0, 0});
  e->updateEncoders(EncoderReading{0.1, fast, 0u - fast});
  e->updateEncoders(EncoderReading{0.2, fast, 0u - fast});
  EXPECT_EQ(e->stats().encoder_rejected, 0);
}

TEST(ComplexPositioning, ReacquiresASteadyCompassBeyondTheGate) {
  ComplexOptions never;
  never.reacquire_spread_rad = 0;  // only the gate's opening after averaging_distance_m
  for (const bool reacquire : {true, false}) {
    double t = 0;
    std::uint32_t left = 0, right = 0;
    auto e = afterASlip(reacquire ? ComplexOptions{} : never, t, left, right);
    ASSERT_GT(std::abs(e->pose().yaw_rad), ComplexOptions{}.gate_rad) << "the slip must take the heading past the gate";
    driveOn(*e, 2.0, t, left, right, [](double tt) { return reading(tt, 0.0); });  // the compass, steady and right
    if (reacquire) {
      EXPECT_LT(std::abs(e->pose().yaw_rad), degToRad(2));
      EXPECT_EQ(e->stats().compass_reacquired, 1);
    } else {
      EXPECT_GT(std::abs(e->pose().yaw_rad), degToRad(25));  // still gated, 2 m on
      EXPECT_EQ(e->stats().compass_reacquired, 0);
    }
  }
}

TEST(ComplexPositioning, AScatteredCompassBeyondTheGateIsNotReacquired) {
  double t = 0;
  std::uint32_t left = 0, right = 0;
  auto e = afterASlip(ComplexOptions{}, t, left, right);
  const double before = e->pose().yaw_rad;
  // Near iron instead: readings beyond the gate and scattered (its field changes along the way).
  int k = 0;
  driveOn(*e, 2.0, t, left, right, [&k](double tt) { return reading(tt, degToRad(-20 + 25 * ((k++ % 3) - 1))); });
  EXPECT_EQ(e->stats().compass_reacquired, 0);
  EXPECT_NEAR(e->pose().yaw_rad, before, degToRad(1));
}

TEST(ComplexPositioningVisual, TheCamerasHeadingChangeUndoesAWheelSlip) {
  // A wheel slips (the encoders see a 30 degree turn, the robot does not); the camera saw no turn over
  // those frames. complex_vo and ekf_vo take the camera's change; complex and the EKF do not use it.
  for (const EstimatorKind kind :
       {EstimatorKind::kComplex, EstimatorKind::kEkf, EstimatorKind::kComplexVisual, EstimatorKind::kEkfVisual}) {
    auto e = makeEstimator(kind, odometry(), Pose2{});
    e->updateEncoders(EncoderReading{0, 0, 0});
    double t = 0;
    std::uint32_t ticks = 0;
    driveStraight(*e, 2.0, t, ticks, [](double tt) { return reading(tt, 0.0); });
    const double frame_before = t;
    // ekf_vo's first reading only anchors its clone of the yaw (the frame before had none).
    if (kind == EstimatorKind::kEkfVisual) {
      EXPECT_EQ(e->updateVisual(VisualHeadingReading{t, t - 0.2, 0.0, 100}), ReadingStatus::kRejectedNoHistory);
    }
    std::uint32_t left = 0, right = 0;
    slipLeft(*e, t, ticks, left, right);
    const ReadingStatus s = e->updateVisual(VisualHeadingReading{t, frame_before, 0.0, 100});
    if (!usesCamera(kind)) {
      EXPECT_EQ(s, ReadingStatus::kNotUsed) << toString(kind);
      EXPECT_NEAR(radToDeg(e->pose().yaw_rad), 30.0, 0.5) << toString(kind);
      continue;
    }
    EXPECT_EQ(s, ReadingStatus::kUsed);
    // complex_vo replaces the encoders' change; the filter weighs it against the encoders' noise
    // over 6.5 cm of wheel travel (0.7 degrees) and the camera's (0.17): 95 % of it.
    const double after_camera = kind == EstimatorKind::kComplexVisual ? 0.01 : 2.0;
    EXPECT_NEAR(radToDeg(e->pose().yaw_rad), 0.0, after_camera) << toString(kind);
    driveOn(*e, 1.0, t, left, right, [](double tt) { return reading(tt, 0.0); });  // and the compass agrees
    EXPECT_NEAR(radToDeg(e->pose().yaw_rad), 0.0, after_camera) << toString(kind);
    EXPECT_EQ(e->stats().visual_used, 1);
  }
}

/// Drives straight 3 m at 0.3 m/s, encoders at 10 Hz and the camera every 0.2 s (no turn, the
/// true travel); from 1 m to 2.5 m the left wheel counts `left_gain` times its travel (a slipping
/// or spinning wheel). The true path ends at (3, 0).
std::unique_ptr<Estimator> driveWithASlippingWheel(const ComplexOptions& o, double left_gain) {
  auto e = makeEstimator(EstimatorKind::kComplexVisual, odometry(), Pose2{}, o);
  const double step_m = 0.03;
  double left_m = 0, right_m = 0;
  const auto ticks = [](double m) { return static_cast<std::uint32_t>(std::lround((1 << 20) + m / kMetresPerTick)); };
  e->updateEncoders(EncoderReading{0, ticks(0), ticks(0)});
  double frame_before = 0;
  for (int k = 1; k <= 100; ++k) {
    const double t = 0.1 * k, true_m = step_m * k;
    left_m += step_m * (true_m > 1.0 && true_m <= 2.5 ? left_gain : 1.0);
    right_m += step_m;
    e->updateEncoders(EncoderReading{t, ticks(left_m), ticks(right_m)});
    if (k % 2 == 0) {
      VisualHeadingReading r{t, frame_before, 0.0, 100};
      r.forward_m = 2 * step_m;
      r.left_m = 0.0;
      EXPECT_EQ(e->updateVisual(r), ReadingStatus::kUsed);
      frame_before = t;
    }
    e->updateCompass(reading(t, 0.0));
  }
  return e;
}

TEST(ComplexPositioningVisual, TheCamerasTravelUndoesASlippingWheelsExtraDistance) {
  // The left wheel counts 1.5 times its travel over 1.5 m: the encoders see 0.375 m more and a turn
  // to the right, which the camera's heading changes undo but not the extra distance. Its travel,
  // checked against the camera's, does; with the check off the position ends far off.
  const auto slipped = driveWithASlippingWheel({}, 1.5);
  EXPECT_NEAR(slipped->pose().x_m, 3.0, 0.03);
  EXPECT_NEAR(slipped->pose().y_m, 0.0, 0.03);
  EXPECT_GT(slipped->stats().slip_corrections, 0);
  EXPECT_NEAR(slipped->stats().slip_corrected_m, 0.375, 0.03);
  ComplexOptions off;
  off.slip_share = 0;
  const auto unchecked = driveWithASlippingWheel(off, 1.5);
  EXPECT_GT(unchecked->pose().x_m, 3.15);
  EXPECT_EQ(unchecked->stats().slip_corrections, 0);
  // Wheels that agree with the camera to within 2 % are left alone: the camera's travel is noisier.
  const auto agreeing = driveWithASlippingWheel({}, 1.02);
  EXPECT_EQ(agreeing->stats().slip_corrections, 0);
  EXPECT_NEAR(agreeing->pose().x_m, 3.0 + 0.5 * 0.02 * 1.5, 0.01);
  // A camera reading without a translation (NaN) checks nothing.
  auto e = makeEstimator(EstimatorKind::kComplexVisual, odometry(), Pose2{});
  e->updateEncoders(EncoderReading{0, 0, 0});
  e->updateEncoders(EncoderReading{0.1, 1000, 1000});
  EXPECT_EQ(e->updateVisual(VisualHeadingReading{0.1, 0.0, 0.0, 100}), ReadingStatus::kUsed);
  EXPECT_EQ(e->stats().slip_corrections, 0);
}

TEST(ComplexPositioningVisual, BadSlipOptionsAreOneLineErrors) {
  ComplexOptions o;
  o.slip_share = 1.5;
  EXPECT_THROW(o.validate(), Error);
  o.slip_share = 0.05;
  o.slip_window_m = 0;
  EXPECT_THROW(o.validate(), Error);
}

TEST(ComplexPositioningVisual, JitteredCameraStampsDoNotBiasAChainOfHeadingChanges) {
  // A turn in place at 0.6 rad/s; the camera measures each 0.2 s interval's turn exactly, but its
  // frames are stamped up to a few tens of milliseconds off, often after the newest encoder reading.
  // The intervals' encoder turns must add up to the whole turn: complex_vo counted the lead of
  // every frame stamped late twice, 9.6 degrees over this turn, before it chained the intervals.
  for (const EstimatorKind kind : {EstimatorKind::kComplexVisual, EstimatorKind::kEkfVisual}) {
    auto e = makeEstimator(kind, odometry(), Pose2{});
    Rng rng(4);
    const auto half = static_cast<std::uint32_t>(std::lround(0.5 * 0.06 * odometry().wheel_base_m / kMetresPerTick));
    const double step_rad = 2.0 * half * kMetresPerTick / odometry().wheel_base_m;
    std::uint32_t left = 1u << 20, right = 1u << 20;
    e->updateEncoders(EncoderReading{0, left, right});
    double previous_stamp = 0;
    int used = 0;
    for (int k = 1; k <= 120; ++k) {
      left -= half, right += half;
      const double t = 0.1 * k;
      e->updateEncoders(EncoderReading{t, left, right});
      if (k % 2 != 0) continue;
      const double stamp = t + rng.normal(0, 0.01);
      if (k > 2) used += e->updateVisual(VisualHeadingReading{stamp, previous_stamp, 2 * step_rad, 100}) == ReadingStatus::kUsed;
      previous_stamp = stamp;
    }
    EXPECT_GE(used, 55) << toString(kind);
    EXPECT_NEAR(angleDifference(e->pose().yaw_rad, wrapAngle(120 * step_rad)), 0.0, degToRad(0.5)) << toString(kind);
  }
}

TEST(ComplexPositioningVisual, ARepeatedEncoderReadingBeforeAnUnmeasuredFrameLeavesNoError) {
  // The board repeats its last reading (stamp and all) in the cycle of a camera frame, so the frame
  // ends after the encoders' newest reading; the camera then fails to measure the next frame, so no
  // interval starts where that one ended. Once the encoders report again their turn up to the frame
  // is known and replaces the guess: before, each such pair left the lead (one cycle's turn) in the
  // heading, 0.06 rad here, for good.
  for (const EstimatorKind kind : {EstimatorKind::kComplexVisual, EstimatorKind::kEkfVisual}) {
    auto e = makeEstimator(kind, odometry(), Pose2{});
    const auto half = static_cast<std::uint32_t>(std::lround(0.5 * 0.06 * odometry().wheel_base_m / kMetresPerTick));
    const double step_rad = 2.0 * half * kMetresPerTick / odometry().wheel_base_m;
    std::uint32_t left = 1u << 20, right = 1u << 20;
    EncoderReading last{0, left, right};
    e->updateEncoders(last);
    double frame_before = 0;
    for (int k = 1; k <= 120; ++k) {
      left -= half, right += half;
      const double t = 0.1 * k;
      const bool repeated = k % 10 == 4;  // the board falls silent for a cycle
      if (!repeated) last = EncoderReading{t, left, right};
      e->updateEncoders(last);
      if (k % 2 != 0) continue;
      // The camera could not measure frame 6 and starts afresh from it: the next interval starts at 6.
      if (k % 10 != 6 && k > 2) e->updateVisual(VisualHeadingReading{t, frame_before, (t - frame_before) / 0.1 * step_rad, 100});
      frame_before = t;
    }
    EXPECT_NEAR(angleDifference(e->pose().yaw_rad, wrapAngle(120 * step_rad)), 0.0, degToRad(0.5)) << toString(kind);
  }
}

TEST(ComplexPositioningVisual, ItsCompassMeanForgetsOverALongerStretch) {
  // The camera's relative heading drifts little, so complex_vo lets iron pull it less: 3 m of a
  // compass 15 degrees off (inside the gate, a clean-looking field) moves it a fraction of what it
  // moves plain complex positioning.
  auto plain = makeEstimator(EstimatorKind::kComplex, odometry(), Pose2{});
  auto visual = makeEstimator(EstimatorKind::kComplexVisual, odometry(), Pose2{});
  for (Estimator* e : {plain.get(), visual.get()}) {
    double t = 0;
    std::uint32_t ticks = 0;
    e->updateEncoders(EncoderReading{0, 0, 0});
    driveStraight(*e, 3.0, t, ticks, [](double tt) { return reading(tt, degToRad(15)); });
  }
  EXPECT_GT(radToDeg(plain->pose().yaw_rad), 5.0);
  EXPECT_LT(std::abs(radToDeg(visual->pose().yaw_rad)), 0.1 * radToDeg(plain->pose().yaw_rad));
}

/// A camera estimator driven from 1 s to 2 s, shown a NaN and an out-of-range camera reading.
std::unique_ptr<Estimator> afterTwoBadCameraReadings(EstimatorKind kind) {
  auto e = makeEstimator(kind, odometry(), Pose2{});
  e->updateEncoders(EncoderReading{1.0, 0, 0});
  e->updateEncoders(EncoderReading{2.0, 500, 500});
  EXPECT_EQ(e->updateVisual({2.0, 1.0, std::nan(""), 50}), ReadingStatus::kRejectedNotFinite);
  EXPECT_EQ(e->updateVisual({2.0, 1.0, 4.0, 50}), ReadingStatus::kRejectedOutOfRange);
  return e;
}

TEST(ComplexPositioningVisual, BadCameraReadingsAreRejectedWithAReason) {
  auto e = afterTwoBadCameraReadings(EstimatorKind::kComplexVisual);
  EXPECT_EQ(e->updateVisual({2.0, 0.5, 0.0, 50}), ReadingStatus::kRejectedNoHistory);  // before the first encoder reading
  EXPECT_EQ(e->updateVisual({1.0, 2.0, 0.0, 50}), ReadingStatus::kRejectedTimeReversed);
  EXPECT_EQ(e->updateVisual({2.0, 1.0, degToRad(90), 50}), ReadingStatus::kRejectedGate);  // a flipped solve
  EXPECT_EQ(e->updateVisual({2.0, 1.0, degToRad(2), 50}), ReadingStatus::kUsed);
  EXPECT_EQ(e->updateVisual({1.5, 1.0, 0.0, 50}), ReadingStatus::kRejectedTimeReversed);  // older than the last one used
  e->updateEncoders(EncoderReading{3.0, 1000, 1000});
  EXPECT_EQ(e->updateVisual({3.0, 1.5, 0.0, 50}), ReadingStatus::kRejectedTimeReversed);  // overlaps it
  EXPECT_EQ(e->stats().visual_used, 1);
  EXPECT_EQ(e->stats().visual_rejected, 7);
  const Pose3 p = e->pose();
  EXPECT_TRUE(std::isfinite(p.x_m) && std::isfinite(p.yaw_rad));
  EXPECT_NEAR(radToDeg(p.yaw_rad), 2.0, 1e-9);
}

TEST(ComplexPositioning, StandingStillWithABadCompassChangesNothing) {
  for (const EstimatorKind kind :
       {EstimatorKind::kComplex, EstimatorKind::kEkf, EstimatorKind::kComplexVisual, EstimatorKind::kEkfVisual}) {
    auto e = makeEstimator(kind, odometry(), Pose2{1, 1, 0.5});
    e->updateEncoders(EncoderReading{0, 0, 0});
    for (int i = 1; i <= 2000; ++i) {  // 100 s of a compass 90 degrees off, without moving
      e->updateEncoders(EncoderReading{0.05 * i, 0, 0});
      auto r = reading(0.05 * i, 0.5 + std::numbers::pi / 2);
      e->updateCompass(r);
    }
    EXPECT_NEAR(e->pose().yaw_rad, 0.5, 1e-12) << toString(kind);
    EXPECT_NEAR(e->pose().x_m, 1.0, 1e-12) << toString(kind);
  }
}

TEST(Ekf, WeighsTheCompassByDistanceNotByReadings) {
  // 3 m of a compass 10 degrees off (iron along a wall): read every 1 cm or every 10 cm, it is the
  // same stretch of the same error, and moves the filter's heading by about the same.
  std::vector<double> yaw_deg;
  for (const int every_cm : {1, 10}) {
    auto e = makeEstimator(EstimatorKind::kEkf, odometry(), Pose2{});
    e->updateEncoders(EncoderReading{0, 0, 0});
    double t = 0;
    std::uint32_t ticks = 0;
    for (int i = 1; i <= 300; ++i) {
      t += 0.05;
      ticks += static_cast<std::uint32_t>(std::lround(0.01 / kMetresPerTick));
      e->updateEncoders(EncoderReading{t, ticks, ticks});
      if (i % every_cm == 0) e->updateCompass(reading(t, degToRad(10)));
    }
    yaw_deg.push_back(radToDeg(e->pose().yaw_rad));
  }
  EXPECT_GT(yaw_deg[0], 1.0);  // it listens
  EXPECT_LT(yaw_deg[0], 9.0);  // but not to one place as if to ten
  EXPECT_NEAR(yaw_deg[0], yaw_deg[1], 0.2 * yaw_deg[1]);
}

TEST(EkfVisual, BadCameraReadingsAreRejectedWithAReason) {
  auto e = afterTwoBadCameraReadings(EstimatorKind::kEkfVisual);
  EXPECT_EQ(e->updateVisual({1.0, 2.0, 0.0, 50}), ReadingStatus::kRejectedTimeReversed);
  EXPECT_EQ(e->updateVisual({2.0, 1.0, 0.0, 50}), ReadingStatus::kRejectedNoHistory);  // anchors the clone at 2 s
  e->updateEncoders(EncoderReading{3.0, 1000, 1000});
  EXPECT_EQ(e->updateVisual({3.0, 2.0, degToRad(90), 50}), ReadingStatus::kRejectedGate);  // a flipped solve (re-anchors at 3 s)
  e->updateEncoders(EncoderReading{4.0, 1500, 1500});
  EXPECT_EQ(e->updateVisual({4.0, 3.0, degToRad(2), 50}), ReadingStatus::kUsed);
  EXPECT_EQ(e->updateVisual({3.5, 3.0, 0.0, 50}), ReadingStatus::kRejectedTimeReversed);  // overlaps the last one
  EXPECT_EQ(e->stats().visual_used, 1);
  EXPECT_EQ(e->stats().visual_rejected, 6);
  const Pose3 p = e->pose();
  EXPECT_TRUE(std::isfinite(p.x_m) && std::isfinite(p.yaw_rad));
  EXPECT_NEAR(radToDeg(p.yaw_rad), 2.0, 0.2);
  EXPECT_TRUE(e->covariance()->allFinite());
}

TEST(ComplexPositioning, OneReadingAfterACompassOutageDoesNotDecideTheHeading) {
  // 3 m of agreement, then 10 m with the compass silent (or reporting NaN), then it resumes with
  // one reading 15 degrees off (inside the gate): that reading is one reading, not 10 m of them.
  for (const bool silent : {true, false}) {
    auto e = makeEstimator(EstimatorKind::kComplex, odometry(), Pose2{});
    double t = 0;
    std::uint32_t ticks = 0;
    e->updateEncoders(EncoderReading{0, 0, 0});
    driveStraight(*e, 3.0, t, ticks, [](double tt) { return reading(tt, 0.0); });
    if (silent) {
      for (int i = 0; i < 1000; ++i) {  // the encoders alone
        t += 0.05;
        ticks += static_cast<std::uint32_t>(std::lround(0.01 / kMetresPerTick));
        e->updateEncoders(EncoderReading{t, ticks, ticks});
      }
    } else {
      const auto rejected_before = e->stats().compass_rejected;
      driveStraight(*e, 10.0, t, ticks, [](double tt) {
        CompassReading r = reading(tt, 0.0);
        r.yaw_rad = std::nan("");
        return r;
      });
      EXPECT_EQ(e->stats().compass_rejected - rejected_before, 200);
    }
    EXPECT_EQ(e->updateCompass(reading(t, degToRad(15))), ReadingStatus::kUsed);
    EXPECT_LT(std::abs(e->pose().yaw_rad), degToRad(2)) << (silent ? "silent" : "NaN");
  }
}

TEST(ComplexPositioning, CorrectsEncoderDriftOverDistance) {
  // The encoders believe a slightly wrong wheel: heading drifts; the compass holds it.
  OdometryGeometry wrong = odometry();
  wrong.right_wheel_radius_m = 0.0503;  // curves left by the encoders' reckoning
  ComplexOptions trend;
  trend.follow_trend = true;
  auto mean = makeEstimator(EstimatorKind::kComplex, wrong, Pose2{});
  auto fitted = makeEstimator(EstimatorKind::kComplex, wrong, Pose2{}, trend);
  auto dr = makeEstimator(EstimatorKind::kDeadReckoning, wrong, Pose2{});
  for (Estimator* e : {mean.get(), fitted.get(), dr.get()}) {
    double t = 0;
    std::uint32_t ticks = 0;
    e->updateEncoders(EncoderReading{0, 0, 0});
    driveStraight(*e, 20.0, t, ticks, [](double tt) { return reading(tt, 0.0); });
  }
  EXPECT_GT(std::abs(dr->pose().yaw_rad), degToRad(20));
  // The paper's mean lags the drift by about drift rate x averaging distance / 2; the trend does not.
  EXPECT_LT(std::abs(mean->pose().yaw_rad), 0.35 * std::abs(dr->pose().yaw_rad));
  EXPECT_LT(std::abs(fitted->pose().yaw_rad), degToRad(1.5));
  EXPECT_LT(std::abs(mean->pose().y_m), 0.5 * std::abs(dr->pose().y_m));
}

TEST(Estimators, BadReadingsAreReportedNeverPropagated) {
  for (const EstimatorKind kind : kEstimatorKinds) {
    auto e = makeEstimator(kind, odometry(), Pose2{0, 0, 0});
    e->updateEncoders(EncoderReading{0, 0, 0});
    e->updateEncoders(EncoderReading{1, 500, 500});
    auto nan = reading(1.0, 0.0);
    nan.yaw_rad = std::nan("");
    EXPECT_EQ(e->updateCompass(nan), ReadingStatus::kRejectedNotFinite) << toString(kind);
    auto wild = reading(1.1, 0.0);
    wild.yaw_rad = 7.0;
    EXPECT_EQ(e->updateCompass(wild), ReadingStatus::kRejectedOutOfRange);
    EXPECT_EQ(e->updateCompass(reading(1.2, 0.0)), ReadingStatus::kUsed);
    EXPECT_EQ(e->updateCompass(reading(0.5, 0.0)), ReadingStatus::kRejectedTimeReversed);
    EXPECT_EQ(e->updateEncoders(EncoderReading{0.2, 900, 900}), ReadingStatus::kRejectedTimeReversed);
    const Pose3 p = e->pose();
    EXPECT_TRUE(std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.yaw_rad)) << toString(kind);
    EXPECT_NEAR(p.x_m, 500 * kMetresPerTick, 1e-9) << toString(kind);
  }
}

TEST(Estimators, APositionFixMovesTheEstimateTowardsItByItsCovariance) {
  for (const EstimatorKind kind : kEstimatorKinds) {
    auto e = makeEstimator(kind, odometry(), Pose2{0, 0, 0});
    double t = 0;
    std::uint32_t ticks = 0;
    e->updateEncoders(EncoderReading{t, 0, 0});
    driveStraight(*e, 2.0, t, ticks, [](double time) { return reading(time, 0.0); });
    const Pose3 before = e->pose();
    const std::optional<Eigen::Matrix3d> cov_before = e->covariance();
    // The map says the robot is 0.1 m further on and 0.1 m to the left, well known across the way
    // (y), hardly along it (x).
    PositionReading fix{t, Eigen::Vector2d(before.x_m + 0.1, before.y_m + 0.1), Eigen::Vector2d(1.0, 0.0004).asDiagonal()};
    const ReadingStatus s = e->updatePosition(fix);
    const Pose3 after = e->pose();
    if (kind == EstimatorKind::kDeadReckoning) {  // the encoders alone, by definition
      EXPECT_EQ(s, ReadingStatus::kNotUsed);
      EXPECT_EQ(after.x_m, before.x_m);
      continue;
    }
    EXPECT_EQ(s, ReadingStatus::kUsed) << toString(kind);
    EXPECT_EQ(e->stats().map_used, 1);
    EXPECT_GT(after.y_m - before.y_m, 0.05) << toString(kind);  // across: most of the way
    EXPECT_LE(after.y_m - before.y_m, 0.1 + 1e-9) << toString(kind);
    EXPECT_LT(std::abs(after.x_m - before.x_m), 0.01) << toString(kind);  // along: hardly at all
    if (const auto cov = e->covariance()) {
      // The filter knows that a sideways error grows from a heading error: part of the fix turns it.
      EXPECT_TRUE(std::isfinite(after.yaw_rad));
      EXPECT_LT(std::abs(after.yaw_rad), degToRad(10)) << toString(kind);
    } else {
      EXPECT_EQ(after.yaw_rad, before.yaw_rad) << toString(kind);  // only the position is fixed
    }
    // Bad fixes are refused with a reason, and change nothing.
    PositionReading nan = fix;
    nan.position_m.x() = std::nan("");
    EXPECT_EQ(e->updatePosition(nan), ReadingStatus::kRejectedNotFinite);
    PositionReading flat = fix;
    flat.covariance_m2 = Eigen::Matrix2d::Zero();
    EXPECT_EQ(e->updatePosition(flat), ReadingStatus::kRejectedOutOfRange);
    EXPECT_EQ(e->pose().y_m, after.y_m);
    EXPECT_EQ(e->stats().map_rejected, 2);
    if (cov_before) {
      EXPECT_LT((*e->covariance())(1, 1), (*cov_before)(1, 1));
    }
  }
}

TEST(CompassCalibration, RecoversHardAndSoftIronFromATurnInPlace) {
  const sim::World w = sim::parseWorld("bounds: [0, 0, 10, 10]\nstart: {x: 5, y: 5}\ngoal: {x: 9, y: 9}\n", "t");
  sim::RobotErrors errors;
  errors.compass_hard_iron_x = 0.3;
  errors.compass_hard_iron_y = -0.2;
  errors.compass_noise_rad = 0.0;
  sim::RobotGeometry g;
  sim::SimRobot robot(w, g, errors, 1);
  std::vector<CompassReading> turn;
  for (int i = 0; i < 900; ++i) {
    robot.step(0.01, -0.1, 0.1);
    if (i % 5 == 0) turn.push_back(robot.readCompass());
  }
  const auto cal = fitCompassCalibration(turn);
  ASSERT_TRUE(cal);
  EXPECT_NEAR(cal->hard_iron.x(), 0.3, 0.01);
  EXPECT_NEAR(cal->hard_iron.y(), -0.2, 0.01);
  // Calibrated headings agree with the truth all the way round; raw ones are off by up to ~20 degrees.
  double worst_raw = 0, worst_cal = 0;
  for (int i = 0; i < 400; ++i) {
    robot.step(0.01, -0.1, 0.1);
    const CompassReading raw = robot.readCompass();
    worst_raw = std::max(worst_raw, std::abs(angleDifference(raw.yaw_rad, robot.truePose().yaw_rad)));
    worst_cal = std::max(worst_cal, std::abs(angleDifference(cal->apply(raw).yaw_rad, robot.truePose().yaw_rad)));
  }
  EXPECT_GT(radToDeg(worst_raw), 10.0);
  EXPECT_LT(radToDeg(worst_cal), 0.5);
  // Half a turn is not enough to calibrate.
  EXPECT_FALSE(fitCompassCalibration(std::vector<CompassReading>(turn.begin(), turn.begin() + static_cast<long>(turn.size() / 3))));
}

}  // namespace
}  // namespace stereonav::positioning
