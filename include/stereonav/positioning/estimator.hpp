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
  kRejectedNoHistory,     ///< a visual heading change from before the encoder history kept
  kNotUsed,               ///< this estimator does not use such readings
  kRejectedStuck,         ///< a compass reading equal, to the last bit, to the one before: a frozen sensor
  kRejectedImplausible,   ///< an encoder reading no wheel could give: a speed jump beyond any motor's
};
std::string_view toString(ReadingStatus s);

struct EstimatorStats {
  long long compass_used = 0, compass_rejected = 0, encoder_rejected = 0;
  long long compass_reacquired = 0;  ///< complex positioning: restarts of the mean on a steady compass
  std::array<long long, 10> by_status{};
  long long visual_used = 0, visual_rejected = 0;
  long long map_used = 0, map_rejected = 0;  ///< position fixes from the map (PositionReading)
  long long slip_corrections = 0;  ///< complex_vo: camera intervals whose travel replaced the wheels'
  double slip_corrected_m = 0;     ///< ... and the distance they moved the position by, in all
};

/// Beyond the paper: where the remembered map puts the robot (mapping::registerToMap), a position in
/// the world frame with its covariance (wide along a wall, narrow across it).
struct PositionReading {
  double time_s = 0;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance_m2 = Eigen::Matrix2d::Identity();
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
  /// Beyond the paper: a heading change the camera measured; only the visual estimator uses it.
  virtual ReadingStatus updateVisual(const VisualHeadingReading&) { return ReadingStatus::kNotUsed; }
  /// Beyond the paper: a position fix; every estimator but dead reckoning (the encoders alone) takes it.
  virtual ReadingStatus updatePosition(const PositionReading&) { return ReadingStatus::kNotUsed; }
  virtual Pose3 pose() const = 0;
  /// 3x3 covariance of (x, y, yaw) where the estimator has one.
  virtual std::optional<Eigen::Matrix3d> covariance() const { return std::nullopt; }
  const EstimatorStats& stats() const { return stats_; }

 protected:
  enum class Sensor { kEncoders, kCompass, kCamera, kMap };
  ReadingStatus count(ReadingStatus s, Sensor sensor);
  /// Checks a position fix's values: finite, a positive definite covariance; kUsed when it may be used.
  static ReadingStatus screenPosition(const PositionReading& r);
  /// A fix for the estimators without a covariance: their position is taken as known to
  /// kAssumedPositionSigmaM in each axis, and moves by the Kalman gain P (P + R)^-1 towards the fix.
  ReadingStatus blendPosition(const PositionReading& r, Pose3& pose);
  static constexpr double kAssumedPositionSigmaM = 0.03;
  /// Checks a compass reading's values and time; kUsed when it may be used.
  ReadingStatus screenCompass(const CompassReading& r);
  /// Checks an encoder reading's time and that it is a motion the wheels can make since `dr`'s last
  /// (DeadReckoning::plausible); kUsed when `dr` may take it. After kImplausibleResync implausible
  /// readings in a row the counters are taken to have jumped for good (a reset): `dr` restarts
  /// from the latest, which moves nothing.
  ReadingStatus screenEncoders(const EncoderReading& r, DeadReckoning& dr);
  static constexpr double kMaxWheelAccelMps2 = 5.0;  ///< over three times what the robot's motors give
  static constexpr int kImplausibleResync = 3;
  int implausible_in_a_row_ = 0;
  /// The field gate: magnitude and inclination of the tilt-compensated field.
  static bool fieldLooksClean(const CompassReading& r, const ExpectedField& expected);

  EstimatorStats stats_;
  double last_compass_time_ = -1e300, last_encoder_time_ = -1e300;
  std::optional<CompassReading> last_compass_;  ///< the last one screened
  double encoder_turn_rad_ = 0;                 ///< the encoders' heading change since the start (unwrapped)
  double yaw_at_last_compass_ = 0;              ///< encoder_turn_rad_ when the compass's value was first read
  static constexpr double kStuckTurnRad = 0.0174533;  ///< 1 degree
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
  /// The visual estimator (complex_vo): a camera heading change whose difference from the encoders'
  /// over the same frames exceeds this is taken for a failed solve (a flipped pose) and rejected.
  /// Wide, because the differences it must let through are the encoders' own errors: a wheel that
  /// slipped on a bump can turn their heading by tens of degrees in one frame.
  double visual_gate_rad = 0.7853981633974483;  ///< 45 degrees
  /// ... and its mean of eq. 8 forgets over this distance, the start heading weighing as if measured
  /// over the prior distance: with the camera's heading changes the relative heading drifts far less
  /// than the encoders' (about 0.3 degrees in 30 m against 3-30), so the compass only has to bound
  /// that drift, and its local errors (iron, 20 degrees and more) are averaged over a long stretch.
  double visual_averaging_distance_m = 100.0;
  /// A start heading that is known (positioning-eval starts from the true pose) weighs as much as the
  /// whole window; the mission, which starts from the compass's own heading, sets prior_distance_m.
  double visual_prior_distance_m = 100.0;
  /// complex_vo: the wheels slip when, over the camera's last `slip_window_m` of travel, their
  /// forward travel departs from the camera's by more than this share of it (and 2 cm), and still does
  /// without its largest interval (one bad reading is no slip); then the
  /// camera's travel replaces theirs while they disagree. 0 turns the check off.
  double slip_share = 0.07;
  double slip_window_m = 0.5;
  void validate() const;
};

struct EkfOptions {
  double heading_noise_per_m = 0.05;    ///< encoder heading random walk [rad / sqrt(m) of wheel travel]
  double position_noise_per_m = 0.01;   ///< [m / sqrt(m)]
  double bias_noise_per_m = 0.002;      ///< compass bias random walk [rad / sqrt(m)]
  /// The compass's error: noise, what calibration leaves, and iron's local distortion, which is an
  /// error of the place: correlated over compass_correlation_m of travel, so the readings within that
  /// distance count as one measurement of this standard deviation.
  double compass_sigma_rad = 0.087;  ///< 5 degrees
  double compass_correlation_m = 1.0;
  double initial_bias_sigma_rad = 0.05;  ///< a calibrated compass: a few degrees
  double initial_heading_sigma_rad = 0.001;  ///< the start heading's uncertainty (a known start)
  /// ekf_vo: the camera's heading change between two frames, its noise and a gate on its innovation
  /// (a change this far from the filter's is taken for a failed solve).
  double visual_sigma_rad = 0.003;
  double visual_gate_rad = 0.7853981633974483;  ///< 45 degrees
  double gate_chi2 = 9.0;               ///< Mahalanobis gate, chi-square 1 dof at 99.7 %
  int reacquire_after = 40;             ///< this many gated readings in a row widen the heading's variance
  bool field_gate = true;
  ExpectedField field;
  void validate() const;
};

enum class EstimatorKind { kDeadReckoning, kCompass, kComplex, kEkf, kComplexVisual, kEkfVisual };
inline constexpr std::array<EstimatorKind, 6> kEstimatorKinds = {EstimatorKind::kDeadReckoning, EstimatorKind::kCompass,
                                                                 EstimatorKind::kComplex,       EstimatorKind::kEkf,
                                                                 EstimatorKind::kComplexVisual, EstimatorKind::kEkfVisual};
/// Whether an estimator wants the camera's heading changes (the caller runs visual odometry for it).
inline bool usesCamera(EstimatorKind k) { return k == EstimatorKind::kComplexVisual || k == EstimatorKind::kEkfVisual; }
std::string_view toString(EstimatorKind k);
std::optional<EstimatorKind> estimatorKindFromString(std::string_view s);
/// Every kind's name, comma-separated (for messages).
std::string estimatorKindNames();

/// The estimators: encoders alone (eq. 2-5), compass heading with encoder distance (§II.B),
/// complex positioning (§II.C, eq. 6-8, with gating), an EKF over pose + compass bias, and (beyond the
/// paper) complex positioning whose relative heading is the encoders' corrected by the camera's
/// heading changes (visual odometry) between frames.
std::unique_ptr<Estimator> makeEstimator(EstimatorKind kind, const OdometryGeometry& odometry, const Pose2& start,
                                         const ComplexOptions& complex = {}, const EkfOptions& ekf = {});

}  // namespace stereonav::positioning
