#include "stereonav/positioning/compass_calibration.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "stereonav/core/angles.hpp"

namespace stereonav::positioning {
namespace {

Eigen::Vector3d levelled(const CompassReading& r) {
  const Eigen::Matrix3d level = (Eigen::AngleAxisd(r.pitch_rad, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(r.roll_rad, Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
  return level * r.field_body;
}

}  // namespace

CompassReading CompassCalibration::apply(const CompassReading& raw) const {
  CompassReading c = raw;
  // Hard and soft iron are fixed to the robot: undo them on the levelled field's horizontal part.
  Eigen::Vector3d h = levelled(raw);
  const Eigen::Vector2d corrected = soft_iron * (h.head<2>() - hard_iron);
  h.head<2>() = corrected;
  // Back into the body frame (the inverse levelling), so that the field gates see the corrected field.
  const Eigen::Matrix3d level = (Eigen::AngleAxisd(raw.pitch_rad, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(raw.roll_rad, Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
  c.field_body = level.transpose() * h;
  const double north = 0.5 * std::numbers::pi - declination_rad;
  c.yaw_rad = wrapAngle(north - std::atan2(corrected.y(), corrected.x()) - mounting_offset_rad);
  return c;
}

std::optional<CompassCalibration> fitCompassCalibration(const std::vector<CompassReading>& turn, double declination_rad) {
  if (turn.size() < 12) return std::nullopt;
  // Algebraic conic fit: a x^2 + b xy + c y^2 + d x + e y = 1, least squares.
  Eigen::MatrixXd A(static_cast<Eigen::Index>(turn.size()), 5);
  std::vector<double> angles;
  for (std::size_t i = 0; i < turn.size(); ++i) {
    const Eigen::Vector3d h = levelled(turn[i]);
    if (!h.allFinite()) return std::nullopt;
    const double x = h.x(), y = h.y();
    A.row(static_cast<Eigen::Index>(i)) << x * x, x * y, y * y, x, y;
    angles.push_back(std::atan2(y, x));
  }
  // The samples must go round: every 45-degree sector of the raw field's direction must be visited.
  int sectors = 0;
  for (int s = 0; s < 8; ++s) {
    bool hit = false;
    for (double a : angles) hit |= static_cast<int>(std::floor((a + std::numbers::pi) / (std::numbers::pi / 4))) % 8 == s;
    sectors += hit;
  }
  if (sectors < 7) return std::nullopt;
  const Eigen::VectorXd p = A.colPivHouseholderQr().solve(Eigen::VectorXd::Ones(A.rows()));
  Eigen::Matrix2d M;
  M << p[0], 0.5 * p[1], 0.5 * p[1], p[2];
  const Eigen::Vector2d lin(p[3], p[4]);
  if (M.determinant() <= 0) return std::nullopt;  // not an ellipse
  // Centre: the conic is (v - o)^T M (v - o) = 1 + o^T M o, with o = -M^-1 lin / 2.
  const Eigen::Vector2d o = -0.5 * M.inverse() * lin;
  const double k = 1.0 + o.dot(M * o);
  if (!(k > 0)) return std::nullopt;
  // (v - o)^T (M / k) (v - o) = 1: W = sqrt(M / k) maps the ellipse to the unit circle.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(M / k);
  if (eig.eigenvalues().minCoeff() <= 0) return std::nullopt;
  const Eigen::Matrix2d W = eig.eigenvectors() * eig.eigenvalues().cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
  // Keep the field's size: scale W so that it preserves area (the mean radius stays the local field).
  const double scale = 1.0 / std::sqrt(W.determinant());
  CompassCalibration c;
  c.hard_iron = o;
  c.soft_iron = scale * W;
  c.field_scale = scale;
  c.declination_rad = declination_rad;
  return c;
}

}  // namespace stereonav::positioning
