#include <cmath>

#include <gtest/gtest.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/rng.hpp"
#include "stereonav/geometry/camera_mount.hpp"

namespace stereonav::geometry {
namespace {

TEST(CameraMount, Equation12AtZeroPanAndTilt) {
  // eq. 12 (right camera origin): Y = x + B/2, X = z + A, Z = -y + H. stereonav's reference is the left
  // camera, so its x axis starts B/2 to the left: Y = -x_left + B/2.
  const CameraMount m{0.10, 0.45, 0.12};
  const Transform t = cameraToRobot(m, 0.0, 0.0);
  const Eigen::Vector3d p = t * Eigen::Vector3d(0.3, -0.2, 2.0);  // x right, y down, z forward
  EXPECT_NEAR(p.x(), 2.0 + 0.10, 1e-12);
  EXPECT_NEAR(p.y(), -0.3 + 0.06, 1e-12);
  EXPECT_NEAR(p.z(), 0.2 + 0.45, 1e-12);
}

TEST(CameraMount, PanTurnsLeftAndTiltLooksDown) {
  const CameraMount m{0.0, 0.5, 0.12};
  const Eigen::Vector3d forward = cameraToRobot(m, degToRad(90), 0.0).linear() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(forward.y(), 1.0, 1e-12);  // panned 90 degrees left: the optical axis points along robot Y
  const Eigen::Vector3d down = cameraToRobot(m, 0.0, degToRad(30)).linear() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(down.z(), -std::sin(degToRad(30)), 1e-12);
  EXPECT_GT(down.x(), 0.0);
}

TEST(CameraMount, TransformsRoundTripOverManyPoses) {
  Rng rng(5);
  for (int i = 0; i < 2000; ++i) {
    const Pose3 robot{rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(0, 1), rng.uniform(-3, 3),
                      rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)};
    const Transform t = robotToWorld(robot) * cameraToRobot(CameraMount{}, rng.uniform(-2, 2), rng.uniform(-1, 1));
    const Eigen::Vector3d p(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(0.5, 5));
    EXPECT_LT((t.inverse() * (t * p) - p).norm(), 1e-9) << "seed 5, trial " << i;
    EXPECT_NEAR(t.linear().determinant(), 1.0, 1e-9);
  }
}

}  // namespace
}  // namespace stereonav::geometry
