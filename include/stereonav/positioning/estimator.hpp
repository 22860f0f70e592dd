#pragma once
// §II: the robot's pose from encoders and compass. Every estimator takes the same inputs and reports a
// pose (and a covariance where it has one); the config chooses one (DESIGN.md).
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "stereonav/core/pose.hpp"
#include "stereonav/core/sensors.hpp"
#include "stereonav/positioning/dead_reckoning.hpp"

namespace stereonav::positioning {

/// What became of a sensor reading (for reports; never an exception: sensors misbehave).
enum class ReadingStatus {
  kUsed,
  kRejectedNotFinite,     ///< NaN or inf in the reading
  kRejectedOutOfRange,    ///< a heading beyond +-pi, a tilt beyond +-80 degrees
  kRejectedTimeReversed,  ///< older than the last one
  kRejectedGate,          ///< the correction departs from the running mean by more than the gate
  kRejectedField,         ///< field magnitude or inclination off: the sign of nearby iron
};
std::string_view toString(ReadingStatus s);

struct EstimatorStats {
  long long compass_used = 0, compass_rejected = 0, encoder_rejected = 0;
  long long compass_reacquired = 0;  ///< complex positioning: restarts of the mean on a steady compass
  std::array<long long, 6> by_status{};
};

/// The earth's field as the calibrated compass sees it away from iron (for the field gate).
struct ExpectedField {
  double horizontal = 1.0;           ///< horizontal magnitude [earth field units]
  double inclination_rad = 1.0472;   ///< dip below the horizon (60 degrees)
  double magnitude_tolerance = 0.1;  ///< relative
  double inclination_tolerance_rad = 0.1745;  ///< 10 degrees
};

class Estimator {
 public:
  virtual ~Estimator() = default;
  virtual std::string_view name() const = 0;
  virtual ReadingStatus updateEncoders(const EncoderReading& reading) = 0;
  virtual ReadingStatus updateCompass(const CompassReading& reading) = 0;
  virtual Pose3 pose() const = 0;
  /// 3x3 covariance of (x, y, yaw) where the estimator has one.
  virtual std::optional<Eigen::Matrix3d> covariance() const { return std::nullopt; }
  const EstimatorStats& stats() const { return stats_; }

 protected:
  ReadingStatus count(ReadingStatus s, bool compass);
  /// Checks a compass reading's values and time; kUsed when it may be used.
  ReadingStatus screenCompass(const CompassReading& r);
  ReadingStatus screenEncoders(const EncoderReading& r);
  /// The field gate: magnitude and inclination of the tilt-compensated field.
  static bool fieldLooksClean(const CompassReading& r, const ExpectedField& expected);

  EstimatorStats stats_;
  double last_compass_time_ = -1e300, last_encoder_time_ = -1e300;
};

struct ComplexOptions {
  double averaging_distance_m = 5.0;  ///< the mean of eq. 8 forgets over this distance travelled
  double gate_rad = 0.35;             ///< reject a correction this far from the running mean (20 degrees)
  double prior_distance_m = 0.5;      ///< weight of the start heading, as if measured over this distance
  /// Beyond the paper: fit the corrections' trend over distance (weighted least squares) and take its
  /// value here, so that a drifting encoder heading is followed without the mean's lag of about
  /// drift x averaging distance / 2. Off: the paper's plain mean (eq. 8).
  bool follow_trend = false;
  /// The trend's slope is bounded by what encoders can drift: Ed = 1.004 on a 26 cm wheel base turns
  /// the heading by 0.9 degrees per metre; twice that. (Iron along the way makes faster ramps, which
  /// a looser bound would follow.)
  double max_drift_rad_per_m = 0.03;
  /// Re-acquiring the compass after a run of gated readings: when the gated corrections of the last
  /// `reacquire_distance_m` agree with one another within `reacquire_spread_rad` (standard deviation),
  /// the compass is steady against the encoders, so it is the running correction that went wrong (it
  /// absorbed a distortion): the mean restarts from them. Iron's field changes as the robot moves, so
  /// its corrections scatter and do not pass. The gate also opens after averaging_distance_m.
  double reacquire_distance_m = 1.5;
  double reacquire_spread_rad = 0.05;
  bool field_gate = true;
  ExpectedField field;
  void validate() const;
};

struct EkfOptions {
  double heading_noise_per_m = 0.05;    ///< encoder heading random walk [rad / sqrt(m) of wheel travel]
  double position_noise_per_m = 0.01;   ///< [m / sqrt(m)]
  double bias_noise_per_m = 0.002;      ///< compass bias random walk [rad / sqrt(m)]
  double compass_sigma_rad = 0.15;       ///< noise plus what calibration leaves (hard iron varies with heading)
  double initial_bias_sigma_rad = 0.05;  ///< a calibrated compass: a few degrees
  double gate_chi2 = 9.0;               ///< Mahalanobis gate, chi-square 1 dof at 99.7 %
  int reacquire_after = 40;             ///< this many gated readings in a row widen the heading's variance
  bool field_gate = true;
  ExpectedField field;
  void validate() const;
};

enum class EstimatorKind { kDeadReckoning, kCompass, kComplex, kEkf };
inline constexpr std::array<EstimatorKind, 4> kEstimatorKinds = {EstimatorKind::kDeadReckoning, EstimatorKind::kCompass,
                                                                 EstimatorKind::kComplex, EstimatorKind::kEkf};
std::string_view toString(EstimatorKind k);
std::optional<EstimatorKind> estimatorKindFromString(std::string_view s);

/// The estimators: encoders alone (eq. 2-5), compass heading with encoder distance (§II.B),
/// complex positioning (§II.C, eq. 6-8, with gating), and an EKF over pose + compass bias.
std::unique_ptr<Estimator> makeEstimator(EstimatorKind kind, const OdometryGeometry& odometry, const Pose2& start,
                                         const ComplexOptions& complex = {}, const EkfOptions& ekf = {});

}  // namespace stereonav::positioning
