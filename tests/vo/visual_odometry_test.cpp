#include <cmath>

#include <gtest/gtest.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/sim/stereo_renderer.hpp"
#include "stereonav/vo/visual_odometry.hpp"

namespace stereonav::vo {
namespace {

constexpr double kTiltRad = 0.26;  // 15 degrees down, as the robot's head

/// The simulator's camera on a robot at `robot`, its frame as RobotIO delivers it.
struct Camera {
  explicit Camera(const std::string& world) : w(sim::loadWorld(world)), renderer(w, sim::StereoCameraModel{}) {}
  StereoFrame frame(const Pose2& robot, double time_s, std::uint64_t seed, double pan_rad = 0.0) const {
    const Pose3 p{robot.x_m, robot.y_m, 0.05, robot.yaw_rad, 0, 0};
    const sim::RenderedStereo r = renderer.render(geometry::robotToWorld(p) * mount(pan_rad), seed);
    return StereoFrame{time_s, r.left, r.right, r.geometry};
  }
  static geometry::Transform mount(double pan_rad = 0.0) { return geometry::cameraToRobot({}, pan_rad, kTiltRad); }
  sim::World w;
  sim::StereoRenderer renderer;
};

TEST(VisualOdometry, MeasuresAKnownTurnAndStepBetweenTwoFrames) {
  const Camera cam("room");
  const Pose2 a = cam.w.start, b{a.x_m + 0.08 * std::cos(a.yaw_rad), a.y_m + 0.08 * std::sin(a.yaw_rad), a.yaw_rad + degToRad(4)};
  VisualOdometry vo;
  const VisualOdometryResult first = vo.process(cam.frame(a, 0.0, 1), Camera::mount());
  EXPECT_FALSE(first.measured);  // nothing to measure against yet
  EXPECT_TRUE(first.new_keyframe);
  const VisualOdometryResult r = vo.process(cam.frame(b, 0.2, 2), Camera::mount());
  ASSERT_TRUE(r.measured);
  EXPECT_GE(r.inliers, 80);
  EXPECT_NEAR(radToDeg(r.reading.yaw_change_rad), 4.0, 0.05);
  EXPECT_DOUBLE_EQ(r.reading.reference_time_s, 0.0);
  EXPECT_DOUBLE_EQ(r.reading.time_s, 0.2);
  const Pose2 truth = relativePose(a, b);
  EXPECT_NEAR(r.robot_now_in_keyframe.translation().x(), truth.x_m, 0.01);
  EXPECT_NEAR(r.robot_now_in_keyframe.translation().y(), truth.y_m, 0.01);
}

TEST(VisualOdometry, ATurnInPlaceOfNinetyDegreesSumsToWithinATenthOfADegree) {
  // 3 degrees a frame (0.9 rad/s at 5 frames a second would be 10; the head's view keeps most corners),
  // seeded by encoders that see 10 % too much turn: the camera, not the prior, decides.
  const Camera cam("room");
  VisualOdometry vo;
  Pose2 p = cam.w.start;
  vo.process(cam.frame(p, 0.0, 1), Camera::mount());
  double sum = 0;
  int measured = 0, keyframes = 0;
  for (int i = 1; i <= 30; ++i) {
    p.yaw_rad += degToRad(3);
    const VisualOdometryResult r = vo.process(cam.frame(p, 0.2 * i, 1 + i), Camera::mount(), Pose2{0, 0, degToRad(3.3)});
    if (!r.measured) continue;
    ++measured;
    keyframes += r.new_keyframe;
    sum += r.reading.yaw_change_rad;
  }
  EXPECT_EQ(measured, 30);
  EXPECT_GE(keyframes, 1);  // 90 degrees is more than the field of view: the keyframe must move on
  EXPECT_NEAR(radToDeg(sum), 90.0, 0.1);
}

TEST(VisualOdometry, UnseededItFollowsASteadyFastTurnByItsOwnMotionPrior) {
  // 12 degrees a frame, no encoders: the last measured motion seeds the next frame. Without the prior
  // every frame starts from no motion (100 px off at the image's centre) and the tracker loses them.
  const Camera cam("room");
  for (const bool prior : {true, false}) {
    VisualOdometryOptions o;
    o.constant_velocity_prior = prior;
    VisualOdometry vo(o);
    Pose2 p = cam.w.start;
    vo.process(cam.frame(p, 0.0, 1), Camera::mount());
    double sum = 0;
    int measured = 0;
    for (int i = 1; i <= 12; ++i) {
      p.yaw_rad += degToRad(12);
      const VisualOdometryResult r = vo.process(cam.frame(p, 0.2 * i, 1 + i), Camera::mount());
      if (!r.measured) continue;
      ++measured;
      sum += r.reading.yaw_change_rad;
    }
    if (prior) {
      EXPECT_EQ(measured, 12);
      EXPECT_NEAR(radToDeg(sum), 12.0 * measured, 0.2);  // of 144 degrees
    } else {
      EXPECT_LE(measured, 9);  // (6 measured)
    }
  }
}

TEST(VisualOdometry, WhenTheKeyframesCornersAreLostTheFrameIsMeasuredAgainstThePreviousOne) {
  // A keyframe kept until its corners are nearly gone (keyframe_min_tracks = min_inliers) in a fast
  // turn: the frame that loses them is measured against the frame before, not left unplaced.
  const Camera cam("room");
  for (const bool reanchor : {true, false}) {
    VisualOdometryOptions o;
    o.keyframe_min_tracks = o.min_inliers;
    o.reanchor_on_loss = reanchor;
    VisualOdometry vo(o);
    Pose2 p = cam.w.start;
    vo.process(cam.frame(p, 0.0, 1), Camera::mount());
    double sum = 0;
    int measured = 0, reanchored = 0;
    for (int i = 1; i <= 20; ++i) {
      p.yaw_rad += degToRad(10);
      const VisualOdometryResult r = vo.process(cam.frame(p, 0.2 * i, 1 + i), Camera::mount(), Pose2{0, 0, degToRad(10)});
      if (!r.measured) continue;
      ++measured;
      reanchored += r.reanchored;
      sum += r.reading.yaw_change_rad;
    }
    if (reanchor) {
      EXPECT_EQ(measured, 20);
      EXPECT_GE(reanchored, 3);  // (4: every fifth frame or so the keyframe's corners have left the view)
      EXPECT_NEAR(radToDeg(sum), 200.0, 1.0);
    } else {
      EXPECT_LE(measured, 18);  // (17: the frames that lose the keyframe are not placed)
      EXPECT_EQ(reanchored, 0);
    }
  }
}

TEST(VisualOdometry, AWrongPriorIsRecoveredFromTheTracksThatFollowed) {
  // The first frame pair of a drive that starts in a turn: no prior (no encoders, nothing measured
  // yet). The tracker, started from no motion, follows only some of the corners; a RANSAC solve over
  // those and a second tracking pass from its pose place the frame with most of them.
  const Camera cam("room");
  for (const double turn_deg : {16.0, 24.0, 32.0}) {
    for (const bool recovery : {true, false}) {
      SCOPED_TRACE(::testing::Message() << turn_deg << " degrees, recovery " << recovery);
      VisualOdometryOptions o;
      o.ransac_recovery = recovery;
      VisualOdometry vo(o);
      const Pose2 a = cam.w.start;
      const Pose2 b{a.x_m + 0.1 * std::cos(a.yaw_rad), a.y_m + 0.1 * std::sin(a.yaw_rad), a.yaw_rad + degToRad(turn_deg)};
      vo.process(cam.frame(a, 0.0, 1), Camera::mount());
      const VisualOdometryResult r = vo.process(cam.frame(b, 0.2, 2), Camera::mount());
      if (recovery) {
        ASSERT_TRUE(r.measured);
        EXPECT_TRUE(r.recovered);
        EXPECT_GE(r.inliers, 80);  // (154, 131, 90)
        EXPECT_NEAR(radToDeg(r.reading.yaw_change_rad), turn_deg, 0.05);
      } else if (turn_deg < 20) {
        EXPECT_LT(r.inliers, 50);  // (35: measured, but on a third of the corners)
      } else {
        EXPECT_FALSE(r.measured);  // (23 and 12 corners followed)
      }
    }
  }
}

/// `image` moved `shift_px` columns to the right (the left columns repeat the first).
ImageU8 shiftedRight(const ImageU8& image, int shift_px) {
  ImageU8 out(image.width(), image.height());
  for (int v = 0; v < image.height(); ++v)
    for (int u = 0; u < image.width(); ++u) out.row(v)[u] = image.row(v)[std::max(0, u - shift_px)];
  return out;
}

/// What a straight drive of 1.5 m in 5 cm frames, seeded by the true step, gave.
struct StraightDrive {
  double forward_m = 0;   ///< the frames' motions summed
  double offset_px = 0;   ///< the disparity offset at the end
  int keyframes = 0, revised = 0;
};

StraightDrive driveStraight(const Camera& cam, int shift_px, const VisualOdometryOptions& o) {
  VisualOdometry vo(o);
  Pose2 p = cam.w.start;
  StraightDrive d;
  for (int i = 0; i <= 30; ++i) {
    StereoFrame f = cam.frame(p, 0.2 * i, 1 + i);
    f.right = shiftedRight(f.right, shift_px);
    const VisualOdometryResult r = vo.process(f, Camera::mount(), Pose2{0.05, 0, 0});
    if (r.measured) d.forward_m += r.motion.translation().x();
    d.offset_px = r.disparity_offset_px;
    d.keyframes += r.new_keyframe;
    d.revised += r.revised;
    p.x_m += 0.05 * std::cos(p.yaw_rad);
    p.y_m += 0.05 * std::sin(p.yaw_rad);
  }
  return d;
}

TEST(VisualOdometry, ARectificationOffByAPixelIsFoundFromTheMotion) {
  // The right image a pixel to the right: every disparity a pixel short, the far points too far and
  // the steps too long. The motion shows it (near and far points disagree on the step), and the
  // estimate takes the disparities a pixel larger.
  const Camera cam("room");
  const StraightDrive found = driveStraight(cam, 1, {});
  const StraightDrive unestimated = driveStraight(cam, 1, VisualOdometryOptions{.estimate_disparity_offset = false});
  EXPECT_NEAR(found.offset_px, 1.0, 0.2);                                                 // (0.91)
  EXPECT_LT(std::abs(found.forward_m - 1.5), 0.6 * std::abs(unestimated.forward_m - 1.5));  // (+0.28 % against +2.6 %)
  const StraightDrive true_rectification = driveStraight(cam, 0, {});  // nothing to find
  EXPECT_NEAR(true_rectification.offset_px, 0.0, 0.1);                 // (0.008)
  EXPECT_NEAR(true_rectification.forward_m, 1.5, 0.01);                // (1.498)
}

TEST(VisualOdometry, TheKeyframesMeasuredBeforeTheOffsetWasKnownAreMeasuredAgain) {
  // The first keyframes' poses were measured with the disparities a pixel short; once the offset is
  // known they are solved again, and the motions chained end nearer the true 1.5 m than without.
  const Camera cam("room");
  const StraightDrive revised = driveStraight(cam, 1, {});
  const StraightDrive kept = driveStraight(cam, 1, VisualOdometryOptions{.revise_spans = 0});
  ASSERT_GE(revised.keyframes, 3);
  EXPECT_GT(revised.revised, 0);
  EXPECT_EQ(kept.revised, 0);
  EXPECT_LT(std::abs(revised.forward_m - 1.5), 0.75 * std::abs(kept.forward_m - 1.5));  // (1.5042 m against 1.5067 m)
}

TEST(VisualOdometry, TheHeadsPanIsNotTakenForARobotTurn) {
  const Camera cam("room");
  VisualOdometry vo;
  const Pose2 p = cam.w.start;
  vo.process(cam.frame(p, 0.0, 1, 0.0), Camera::mount(0.0));
  const VisualOdometryResult r = vo.process(cam.frame(p, 0.2, 2, degToRad(6)), Camera::mount(degToRad(6)));
  ASSERT_TRUE(r.measured);
  EXPECT_NEAR(radToDeg(r.reading.yaw_change_rad), 0.0, 0.05);
}

TEST(VisualOdometry, BlankBrokenOrRepeatedFramesAreNotMeasurements) {
  const Camera cam("room");
  VisualOdometry vo;
  StereoFrame good = cam.frame(cam.w.start, 0.0, 1);
  StereoFrame blank = good;
  blank.time_s = 0.2;
  std::fill(blank.left.pixels().begin(), blank.left.pixels().end(), 128);
  std::fill(blank.right.pixels().begin(), blank.right.pixels().end(), 128);
  EXPECT_FALSE(vo.process(good, Camera::mount()).measured);
  EXPECT_FALSE(vo.process(blank, Camera::mount()).measured);  // lens cap: nothing to track, no crash
  StereoFrame odd = good;
  odd.time_s = 0.4;
  odd.right = ImageU8(10, 10);  // a broken pair
  EXPECT_FALSE(vo.process(odd, Camera::mount()).measured);
  StereoFrame nan_time = good;
  nan_time.time_s = std::nan("");
  EXPECT_FALSE(vo.process(nan_time, Camera::mount()).measured);
  // After the faults it starts again: a keyframe, then a measurement.
  good.time_s = 0.6;
  EXPECT_FALSE(vo.process(good, Camera::mount()).measured);
  StereoFrame same = good;  // the same time again: not a new frame
  EXPECT_FALSE(vo.process(same, Camera::mount()).measured);
  same.time_s = 0.8;
  const VisualOdometryResult r = vo.process(same, Camera::mount());
  ASSERT_TRUE(r.measured);
  EXPECT_NEAR(r.reading.yaw_change_rad, 0.0, 1e-3);
}

TEST(VisualOdometry, OptionsAreChecked) {
  EXPECT_THROW(VisualOdometry(VisualOdometryOptions{.stereo_window_px = 10}), Error);
  EXPECT_THROW(VisualOdometry(VisualOdometryOptions{.min_inliers = 3}), Error);
  EXPECT_THROW(VisualOdometry(VisualOdometryOptions{.keyframe_min_tracks = 10}), Error);
  EXPECT_THROW(VisualOdometry(VisualOdometryOptions{.revise_spans = -1}), Error);
}

}  // namespace
}  // namespace stereonav::vo
