// §II.B-C: compass, complex positioning (eq. 6-8) and an EKF, beside dead reckoning (eq. 2-5).
#include <algorithm>
#include <cmath>
#include <deque>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/validate.hpp"
#include "stereonav/positioning/estimator.hpp"

namespace stereonav::positioning {

std::string_view toString(ReadingStatus s) {
  switch (s) {
    case ReadingStatus::kUsed: return "used";
    case ReadingStatus::kRejectedNotFinite: return "not finite";
    case ReadingStatus::kRejectedOutOfRange: return "out of range";
    case ReadingStatus::kRejectedTimeReversed: return "time went backwards";
    case ReadingStatus::kRejectedGate: return "outside the gate";
    case ReadingStatus::kRejectedField: return "field magnitude or inclination off";
    case ReadingStatus::kRejectedNoHistory: return "older than the encoder history";
    case ReadingStatus::kNotUsed: return "not used by this estimator";
    case ReadingStatus::kRejectedStuck: return "stuck: the same as the reading before";
    case ReadingStatus::kRejectedImplausible: return "implausible: a wheel's speed jumped beyond what a motor gives";
  }
  return "?";
}

std::string_view toString(EstimatorKind k) {
  switch (k) {
    case EstimatorKind::kDeadReckoning: return "dead_reckoning";
    case EstimatorKind::kCompass: return "compass";
    case EstimatorKind::kComplex: return "complex";
    case EstimatorKind::kEkf: return "ekf";
    case EstimatorKind::kComplexVisual: return "complex_vo";
    case EstimatorKind::kEkfVisual: return "ekf_vo";
  }
  return "?";
}

std::optional<EstimatorKind> estimatorKindFromString(std::string_view s) {
  for (const auto k : kEstimatorKinds)
    if (toString(k) == s) return k;
  return std::nullopt;
}

std::string estimatorKindNames() {
  std::string names;
  for (const auto k : kEstimatorKinds) names += (names.empty() ? "" : ", ") + std::string(toString(k));
  return names;
}

void ComplexOptions::validate() const {
  requireThat(averaging_distance_m > 0.0, "complex.averaging_distance_m", averaging_distance_m, "> 0");
  requireThat(gate_rad > 0.0 && gate_rad <= std::numbers::pi, "complex.gate_rad", gate_rad, "in (0, pi]");
  requireThat(prior_distance_m >= 0.0, "complex.prior_distance_m", prior_distance_m, ">= 0");
  requireThat(max_drift_rad_per_m > 0.0 && max_drift_rad_per_m <= 1.0, "complex.max_drift_rad_per_m", max_drift_rad_per_m,
              "in (0, 1] rad/m");
  requireThat(reacquire_distance_m > 0.0, "complex.reacquire_distance_m", reacquire_distance_m, "> 0");
  requireThat(reacquire_spread_rad >= 0.0, "complex.reacquire_spread_rad", reacquire_spread_rad, ">= 0 (0 = never)");
  requireThat(visual_gate_rad > 0.0 && visual_gate_rad <= std::numbers::pi, "complex.visual_gate_rad", visual_gate_rad, "in (0, pi]");
  requireThat(visual_averaging_distance_m > 0.0, "complex.visual_averaging_distance_m", visual_averaging_distance_m, "> 0");
  requireThat(visual_prior_distance_m >= 0.0, "complex.visual_prior_distance_m", visual_prior_distance_m, ">= 0");
  requireThat(slip_share >= 0.0 && slip_share < 1.0, "complex.slip_share", slip_share, "in [0, 1) (0 = off)");
  requireThat(slip_window_m > 0.0 && std::isfinite(slip_window_m), "complex.slip_window_m", slip_window_m, "> 0");
}

void EkfOptions::validate() const {
  requireThat(reacquire_after > 0, "ekf.reacquire_after", reacquire_after, "> 0");
  requireThat(visual_gate_rad > 0.0 && visual_gate_rad <= std::numbers::pi, "ekf.visual_gate_rad", visual_gate_rad, "in (0, pi]");
  for (const auto& [n, v] : {std::pair{"ekf.heading_noise_per_m", heading_noise_per_m}, {"ekf.position_noise_per_m", position_noise_per_m},
                             {"ekf.bias_noise_per_m", bias_noise_per_m}, {"ekf.compass_sigma_rad", compass_sigma_rad}, {"ekf.gate_chi2", gate_chi2},
                             {"ekf.compass_correlation_m", compass_correlation_m},
                             {"ekf.initial_heading_sigma_rad", initial_heading_sigma_rad}, {"ekf.visual_sigma_rad", visual_sigma_rad}}) {
    requireThat(v > 0.0 && std::isfinite(v), n, v, "> 0");
  }
}

ReadingStatus Estimator::count(ReadingStatus s, Sensor sensor) {
  ++stats_.by_status[static_cast<std::size_t>(s)];
  const bool used = s == ReadingStatus::kUsed;
  switch (sensor) {
    case Sensor::kEncoders: stats_.encoder_rejected += !used; break;
    case Sensor::kCompass: (used ? stats_.compass_used : stats_.compass_rejected)++; break;
    case Sensor::kCamera: (used ? stats_.visual_used : stats_.visual_rejected)++; break;
    case Sensor::kMap: (used ? stats_.map_used : stats_.map_rejected)++; break;
  }
  return s;
}

ReadingStatus Estimator::screenPosition(const PositionReading& r) {
  if (!std::isfinite(r.time_s) || !r.position_m.allFinite() || !r.covariance_m2.allFinite()) {
    return ReadingStatus::kRejectedNotFinite;
  }
  const Eigen::Matrix2d& c = r.covariance_m2;
  if (!(c(0, 0) > 0 && c(1, 1) > 0 && c.determinant() > 0) || std::abs(c(0, 1) - c(1, 0)) > 1e-12) {
    return ReadingStatus::kRejectedOutOfRange;
  }
  return ReadingStatus::kUsed;
}

ReadingStatus Estimator::blendPosition(const PositionReading& r, Pose3& pose) {
  const ReadingStatus s = screenPosition(r);
  if (s != ReadingStatus::kUsed) return count(s, Sensor::kMap);
  const Eigen::Matrix2d P = Eigen::Matrix2d::Identity() * (kAssumedPositionSigmaM * kAssumedPositionSigmaM);
  const Eigen::Vector2d innovation = r.position_m - Eigen::Vector2d(pose.x_m, pose.y_m);
  const Eigen::Vector2d step = P * (P + r.covariance_m2).inverse() * innovation;
  pose.x_m += step.x();
  pose.y_m += step.y();
  return count(s, Sensor::kMap);
}

ReadingStatus Estimator::screenCompass(const CompassReading& r) {
  if (!std::isfinite(r.time_s) || !std::isfinite(r.yaw_rad) || !std::isfinite(r.pitch_rad) ||
      !std::isfinite(r.roll_rad) || !r.field_body.allFinite()) {
    return ReadingStatus::kRejectedNotFinite;
  }
  if (std::abs(r.yaw_rad) > std::numbers::pi + 1e-6 || std::abs(r.pitch_rad) > degToRad(80) ||
      std::abs(r.roll_rad) > degToRad(80)) {
    return ReadingStatus::kRejectedOutOfRange;
  }
  if (r.time_s < last_compass_time_) return ReadingStatus::kRejectedTimeReversed;
  last_compass_time_ = r.time_s;
  // A frozen compass (a hung bus that returns its last registers) repeats its reading to the last
  // bit while the robot turns; believed, its steady wrong heading would be reacquired. A reading
  // equal to the one before while the encoders have turned the robot since is refused.
  const double yaw_now = encoder_turn_rad_;
  const bool same = last_compass_ && last_compass_->yaw_rad == r.yaw_rad && last_compass_->pitch_rad == r.pitch_rad &&
                    last_compass_->roll_rad == r.roll_rad && last_compass_->field_body == r.field_body;
  const bool stuck = same && std::abs(angleDifference(yaw_now, yaw_at_last_compass_)) > kStuckTurnRad;
  if (!same) yaw_at_last_compass_ = yaw_now;  // repeated: the turn counts from the first of them
  last_compass_ = r;
  return stuck ? ReadingStatus::kRejectedStuck : ReadingStatus::kUsed;
}

ReadingStatus Estimator::screenEncoders(const EncoderReading& r, DeadReckoning& dr) {
  if (!std::isfinite(r.time_s)) return ReadingStatus::kRejectedNotFinite;
  if (r.time_s < last_encoder_time_) return ReadingStatus::kRejectedTimeReversed;
  if (!dr.plausible(r, kMaxWheelAccelMps2)) {
    // A counter glitch (a bit error on the line, a loose cable): one reading off, the next right
    // again relative to the last taken. A counter that jumped for good is taken as the new origin.
    if (++implausible_in_a_row_ >= kImplausibleResync) {
      dr.resync(r);
      implausible_in_a_row_ = 0;
      last_encoder_time_ = r.time_s;
    }
    return ReadingStatus::kRejectedImplausible;
  }
  implausible_in_a_row_ = 0;
  last_encoder_time_ = r.time_s;
  return ReadingStatus::kUsed;
}

bool Estimator::fieldLooksClean(const CompassReading& r, const ExpectedField& e) {
  const Eigen::Matrix3d level = (Eigen::AngleAxisd(r.pitch_rad, Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(r.roll_rad, Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
  const Eigen::Vector3d h = level * r.field_body;
  const double horizontal = h.head<2>().norm();
  const double inclination = std::atan2(-h.z(), horizontal);
  return std::abs(horizontal - e.horizontal) <= e.magnitude_tolerance * e.horizontal &&
         std::abs(inclination - e.inclination_rad) <= e.inclination_tolerance_rad;
}

namespace {

Pose3 fromPlanar(const Pose2& p) {
  Pose3 q;
  q.x_m = p.x_m;
  q.y_m = p.y_m;
  q.yaw_rad = p.yaw_rad;
  return q;
}

/// eq. 2: one step of `travel` along `heading`.
void advance(Pose3& p, double travel, double heading) {
  p.x_m += travel * std::cos(heading);
  p.y_m += travel * std::sin(heading);
}

/// eq. 2-5 alone.
class DeadReckoningEstimator final : public Estimator {
 public:
  DeadReckoningEstimator(const OdometryGeometry& g, const Pose2& start) : dr_(g, start) {}
  std::string_view name() const override { return "dead_reckoning"; }
  ReadingStatus updateEncoders(const EncoderReading& r) override {
    const ReadingStatus s = screenEncoders(r, dr_);
    if (s == ReadingStatus::kUsed) {
      dr_.update(r);
      encoder_turn_rad_ += dr_.lastTurn();
    }
    return count(s, Sensor::kEncoders);
  }
  ReadingStatus updateCompass(const CompassReading& r) override { return count(screenCompass(r), Sensor::kCompass); }
  Pose3 pose() const override { return dr_.pose(); }

 private:
  DeadReckoning dr_;
};

/// §II.B: the heading is the compass's (its last reading), the distance the encoders'.
class CompassEstimator final : public Estimator {
 public:
  CompassEstimator(const OdometryGeometry& g, const Pose2& start) : dr_(g, start), pose_(fromPlanar(start)) {}
  std::string_view name() const override { return "compass"; }
  ReadingStatus updateEncoders(const EncoderReading& r) override {
    const ReadingStatus s = screenEncoders(r, dr_);
    if (s != ReadingStatus::kUsed) return count(s, Sensor::kEncoders);
    dr_.update(r);
    encoder_turn_rad_ += dr_.lastTurn();
    advance(pose_, dr_.lastTravel(), pose_.yaw_rad);
    return count(s, Sensor::kEncoders);
  }
  ReadingStatus updateCompass(const CompassReading& r) override {
    const ReadingStatus s = screenCompass(r);
    if (s == ReadingStatus::kUsed) pose_.yaw_rad = r.yaw_rad;
    return count(s, Sensor::kCompass);
  }
  ReadingStatus updatePosition(const PositionReading& r) override { return blendPosition(r, pose_); }
  Pose3 pose() const override { return pose_; }

 private:
  DeadReckoning dr_;
  Pose3 pose_;
};

/// §II.C: theta_rec = theta_enc + mean(theta_comp - theta_enc) (eq. 6-8), the mean taken over distance
/// travelled: each reading weighs the distance since the previous one, and the mean forgets over
/// averaging_distance_m, so standing still changes nothing. Corrections are unwrapped around the running
/// value, so +-180 degrees cannot break the mean. Beyond the paper: readings whose correction departs
/// from the running value by more than the gate, or whose field magnitude or inclination is off, are
/// rejected; and (follow_trend) the corrections' linear trend over distance is fitted, removing the
/// plain mean's lag behind a drifting encoder heading.
constexpr double kMaxTrendExtrapolationM = 0.5;
/// The most distance one compass reading weighs: at 20 Hz a robot covers a few centimetres between
/// readings; more than this means the compass was silent or rejected on the way.
constexpr double kMaxReadingWeightM = 0.25;

/// A camera heading change's own values: finite, at most half a turn.
ReadingStatus screenVisual(const VisualHeadingReading& r) {
  if (!std::isfinite(r.time_s) || !std::isfinite(r.reference_time_s) || !std::isfinite(r.yaw_change_rad)) {
    return ReadingStatus::kRejectedNotFinite;
  }
  return std::abs(r.yaw_change_rad) > std::numbers::pi ? ReadingStatus::kRejectedOutOfRange : ReadingStatus::kUsed;
}

/// An encoder quantity recorded by time (their unwrapped heading, their travel) at `t`: linear
/// between records; after the last, on at the last two's rate for at most `max_extrapolation_s`
/// (then held), so that a camera frame stamped a little after the newest encoder reading is not
/// measured against a value that lags it (clock_jitter, docs/faults.md); nullopt before the first.
std::optional<double> recordedAt(const std::deque<std::pair<double, double>>& history, double t, double max_extrapolation_s) {
  if (history.empty() || t < history.front().first) return std::nullopt;
  const auto later =
      std::upper_bound(history.begin(), history.end(), t, [](double time, const auto& e) { return time < e.first; });
  if (later == history.end()) {
    const auto& [t1, v1] = history.back();
    if (history.size() < 2) return v1;
    const auto& [t0, v0] = history[history.size() - 2];
    return t1 > t0 ? v1 + (v1 - v0) / (t1 - t0) * std::min(t - t1, max_extrapolation_s) : v1;
  }
  const auto& [t1, v1] = *later;
  const auto& [t0, v0] = *std::prev(later);
  return t1 > t0 ? v0 + (v1 - v0) * (t - t0) / (t1 - t0) : v1;
}

/// The encoders' heading corrected by the camera: over an interval the camera measured, its heading
/// change replaces the encoders' (which slip and a wrong wheel base bend). Keeps the encoders' recent
/// (unwrapped) heading by time, to find their change over the camera's interval.
class VisualHeadingCorrection {
 public:
  static constexpr double kHistoryS = 30.0;
  static constexpr double kMaxExtrapolationS = 0.1;  ///< one control cycle
  void recordEncoders(double time_s, double unwrapped_heading_rad) {
    history_.emplace_back(time_s, unwrapped_heading_rad);
    while (history_.front().first < time_s - kHistoryS) history_.pop_front();
    // The last interval used ended after the encoders' newest reading then (a reading repeated or
    // late, a frame stamped early): now that the encoders have passed its end, its end's heading is
    // known and replaces the one extrapolated. Else that guess would stay in the offset wherever the
    // next interval does not start at this end (a frame the camera could not measure).
    if (unsettled_ && time_s >= last_time_s_) {
      const double settled = *headingAt(last_time_s_);
      offset_rad_ += last_heading_rad_ - settled;
      last_heading_rad_ = settled;
      unsettled_ = false;
    }
  }
  ReadingStatus apply(const VisualHeadingReading& r, double gate_rad) {
    if (const ReadingStatus s = screenVisual(r); s != ReadingStatus::kUsed) return s;
    // Intervals must follow one another: one that began before the last one used ended would count
    // the turn between twice.
    if (r.time_s < r.reference_time_s || r.reference_time_s < last_time_s_) return ReadingStatus::kRejectedTimeReversed;
    // An interval that starts where the last one used ended starts from the heading that one ended
    // at, not from the history as it is now: then a chain of intervals counts the encoders' turn
    // exactly once whatever the stamps, even where an end was past the newest encoder reading.
    const auto before = r.reference_time_s == last_time_s_ ? std::optional<double>(last_heading_rad_) : headingAt(r.reference_time_s);
    const auto after = headingAt(r.time_s);
    if (!before || !after) return ReadingStatus::kRejectedNoHistory;
    const double difference = r.yaw_change_rad - (*after - *before);
    if (std::abs(difference) > gate_rad) return ReadingStatus::kRejectedGate;
    offset_rad_ += difference;
    rate_radps_ = r.time_s > r.reference_time_s ? difference / (r.time_s - r.reference_time_s) : 0.0;
    last_time_s_ = r.time_s;
    last_heading_rad_ = *after;
    unsettled_ = r.time_s > history_.back().first;
    return ReadingStatus::kUsed;
  }
  double offset() const { return offset_rad_; }
  /// While the wheels slip, their heading turns away between the camera's frames at about the rate
  /// the last interval's correction showed; this is that turn undone up to `now_s` (at most
  /// kMaxPredictionS past the last interval), so the position between frames is not integrated
  /// along a heading that the next frame will find wrong.
  double predictedSince(double now_s) const {
    return rate_radps_ * std::clamp(now_s - last_time_s_, 0.0, kMaxPredictionS);
  }
  static constexpr double kMaxPredictionS = 0.5;

 private:
  std::optional<double> headingAt(double t) const { return recordedAt(history_, t, kMaxExtrapolationS); }
  std::deque<std::pair<double, double>> history_;  ///< (time, unwrapped encoder heading)
  double offset_rad_ = 0, last_time_s_ = -1e300, last_heading_rad_ = 0;  ///< the last interval used: its end
  double rate_radps_ = 0;  ///< the last interval's correction per second
  bool unsettled_ = false;  ///< its end's heading extrapolated, past the encoders' newest reading
};

/// Beyond the paper (complex_vo): the wheels' travel checked against the camera's. A slipping or
/// spinning wheel counts travel the robot did not make, which the heading correction cannot undo.
/// Over a sliding window of the camera's intervals, when the encoders' forward travel departs from
/// the camera's by more than `slip_share` of it (and at least kMinSlipM), the wheels are taken to
/// slip: the window's difference is applied to the position, each interval's along the heading it
/// was travelled on, and every later interval's while the window still disagrees. The camera's
/// translation is noisier than the encoders' per interval, so it is not used while the two agree.
class WheelTravelCheck {
 public:
  static constexpr double kMinSlipM = 0.02;
  static constexpr std::size_t kMaxIntervals = 50, kMinIntervals = 3;
  WheelTravelCheck(double share, double window_m) : share_(share), window_m_(window_m) {}

  void recordEncoders(double time_s, double travel_m) {
    history_.emplace_back(time_s, travel_m);
    while (history_.size() > 2 && history_[1].first < time_s - VisualHeadingCorrection::kHistoryS) history_.pop_front();
  }

  /// The position correction (world frame) that an interval the camera measured calls for; zero
  /// while the wheels and the camera agree.
  Eigen::Vector2d apply(const VisualHeadingReading& r, double heading_rad) {
    if (share_ <= 0.0 || !std::isfinite(r.forward_m)) return Eigen::Vector2d::Zero();
    // Chained as the heading's intervals are: one that starts where the last one ended starts from
    // the travel that one ended at, so a reading missing at an interval's end (extrapolated there)
    // is made up in the next interval instead of lost.
    const auto before = r.reference_time_s == last_time_s_ ? std::optional<double>(last_travel_m_) : travelAt(r.reference_time_s);
    const auto after = travelAt(r.time_s);
    if (!before || !after) return Eigen::Vector2d::Zero();
    last_time_s_ = r.time_s;
    last_travel_m_ = *after;
    const double encoders_m = *after - *before;
    intervals_.push_back({r.forward_m - encoders_m, std::max(std::abs(r.forward_m), std::abs(encoders_m)), heading_rad, false});
    double span_m = 0;
    for (const Interval& i : intervals_) span_m += i.span_m;
    while (intervals_.size() > kMaxIntervals || (intervals_.size() > 1 && span_m - intervals_.front().span_m >= window_m_)) {
      span_m -= intervals_.front().span_m;
      intervals_.pop_front();
    }
    // A slip lasts: the window must disagree without its largest interval too, so that one bad
    // interval (a repeated or glitched encoder reading, a frame stamped off) is not taken for one.
    double difference_m = 0, largest_m = 0;
    for (const Interval& i : intervals_) {
      difference_m += i.difference_m;
      if (std::abs(i.difference_m) > std::abs(largest_m)) largest_m = i.difference_m;
    }
    const double threshold_m = std::max(kMinSlipM, share_ * span_m);
    const double rest_m = difference_m - largest_m;
    slipping_ = intervals_.size() >= kMinIntervals && std::abs(difference_m) > threshold_m &&
                std::abs(rest_m) > threshold_m * static_cast<double>(intervals_.size() - 1) / static_cast<double>(intervals_.size()) &&
                (rest_m > 0) == (difference_m > 0);
    Eigen::Vector2d correction = Eigen::Vector2d::Zero();
    if (!slipping_) return correction;
    for (Interval& i : intervals_) {
      if (i.applied) continue;
      correction += i.difference_m * Eigen::Vector2d(std::cos(i.heading_rad), std::sin(i.heading_rad));
      i.applied = true;
    }
    return correction;
  }
  /// Whether the last interval's window found the wheels slipping.
  bool slipping() const { return slipping_; }

 private:
  std::optional<double> travelAt(double t) const {
    return recordedAt(history_, t, VisualHeadingCorrection::kMaxExtrapolationS);
  }
  struct Interval {
    double difference_m, span_m, heading_rad;
    bool applied;
  };
  double share_, window_m_;
  std::deque<std::pair<double, double>> history_;  ///< (time, the encoders' signed travel since the start)
  std::deque<Interval> intervals_;
  bool slipping_ = false;
  double last_time_s_ = -1e300, last_travel_m_ = 0;  ///< the last interval checked: its end
};

class ComplexEstimator final : public Estimator {
 public:
  ComplexEstimator(const OdometryGeometry& g, const Pose2& start, const ComplexOptions& o, bool visual)
      : dr_(g, start), o_(o), pose_(fromPlanar(start)) {
    o_.validate();
    s0_ = o.prior_distance_m;  // the start heading: correction 0, here
    if (visual) {
      visual_.emplace();
      travel_.emplace(o_.slip_share, o_.slip_window_m);
      o_.averaging_distance_m = o_.visual_averaging_distance_m;
      o_.follow_trend = false;  // the camera's heading does not drift as the encoders' does: no trend
      s0_ = o_.visual_prior_distance_m;
    }
  }
  std::string_view name() const override { return visual_ ? "complex_vo" : "complex"; }

  ReadingStatus updateEncoders(const EncoderReading& r) override {
    const ReadingStatus s = screenEncoders(r, dr_);
    if (s != ReadingStatus::kUsed) return count(s, Sensor::kEncoders);
    const double before = headingRec();
    dr_.update(r);
    encoder_turn_rad_ += dr_.lastTurn();
    advance(pose_, dr_.lastTravel(), before);  // eq. 2 with the corrected heading
    since_reading_m_ += std::abs(dr_.lastTravel());
    encoder_heading_unwrapped_ += dr_.lastTurn();
    encoder_travel_m_ += dr_.lastTravel();
    now_s_ = r.time_s;
    if (visual_) visual_->recordEncoders(r.time_s, encoder_heading_unwrapped_);
    if (travel_) travel_->recordEncoders(r.time_s, encoder_travel_m_);
    pose_.yaw_rad = headingRec();
    return count(s, Sensor::kEncoders);
  }

  ReadingStatus updateVisual(const VisualHeadingReading& r) override {
    if (!visual_) return ReadingStatus::kNotUsed;
    const ReadingStatus s = visual_->apply(r, o_.visual_gate_rad);
    pose_.yaw_rad = headingRec();
    if (s == ReadingStatus::kUsed) {
      const Eigen::Vector2d correction = travel_->apply(r, pose_.yaw_rad);
      if (!correction.isZero()) {
        pose_.x_m += correction.x();
        pose_.y_m += correction.y();
        stats_.slip_corrected_m += correction.norm();
        ++stats_.slip_corrections;
      }
    }
    return count(s, Sensor::kCamera);
  }

  ReadingStatus updateCompass(const CompassReading& r) override {
    ReadingStatus s = screenCompass(r);
    if (s != ReadingStatus::kUsed) return count(s, Sensor::kCompass);
    const double now = correctionHere();
    const double correction = now + angleDifference(angleDifference(r.yaw_rad, relativeHeading()), now);  // eq. 7, unwrapped
    if (o_.field_gate && !fieldLooksClean(r, o_.field)) {
      s = ReadingStatus::kRejectedField;
    } else if (std::abs(correction - now) > o_.gate_rad && rejected_run_m_ < o_.averaging_distance_m) {
      s = ReadingStatus::kRejectedGate;
    }
    // Distance, not time; but one reading stands for at most kMaxReadingWeightM: after an outage the
    // unobserved stretch is not all its own (it would nearly replace the mean), it only moves the origin.
    const double w = std::min(since_reading_m_, kMaxReadingWeightM);
    pending_m_ += since_reading_m_ - w;
    since_reading_m_ = 0.0;
    if (s == ReadingStatus::kRejectedGate && steadyAfterGating(correction, w)) {
      // The compass has been steady against the encoders for a while: restart the mean from its
      // gated corrections (their distance-weighted mean), as if they had been accepted.
      s0_ = gated_.s0;
      sc_ = gated_.mean() * gated_.s0;
      s1_ = s2_ = sxc_ = 0.0;
      pending_m_ = 0.0;
      rejected_run_m_ = 0.0;
      gated_ = GatedRun{};
      ++stats_.compass_reacquired;
      pose_.yaw_rad = headingRec();
      return count(s, Sensor::kCompass);
    }
    if (s != ReadingStatus::kUsed) {
      pending_m_ += w;       // travelled since the last accepted reading
      rejected_run_m_ += w;  // after a long run of rejections the gate lets the compass back in
      if (s != ReadingStatus::kRejectedGate) gated_ = GatedRun{};  // iron: start again
      return count(s, Sensor::kCompass);
    }
    rejected_run_m_ = 0.0;
    gated_ = GatedRun{};
    // Move the sums' origin to here (x = distance relative to now), forget, then add this reading.
    const double d = w + pending_m_;
    pending_m_ = 0.0;
    s2_ += -2.0 * d * s1_ + d * d * s0_;
    s1_ -= d * s0_;
    sxc_ -= d * sc_;
    const double forget = std::exp(-w / o_.averaging_distance_m);
    s0_ *= forget;
    s1_ *= forget;
    s2_ *= forget;
    sc_ *= forget;
    sxc_ *= forget;
    s0_ += w;
    sc_ += w * correction;
    pose_.yaw_rad = headingRec();
    return count(s, Sensor::kCompass);
  }

  ReadingStatus updatePosition(const PositionReading& r) override { return blendPosition(r, pose_); }
  Pose3 pose() const override { return pose_; }

 private:
  /// The correction at the current distance: the weighted mean (eq. 8) or the trend's value.
  double correctionHere() const {
    if (s0_ <= 0.0) return 0.0;
    const double mean = sc_ / s0_;
    if (!o_.follow_trend) return mean;
    const double det = s0_ * s2_ - s1_ * s1_;
    if (det <= 1e-9 * s0_ * s0_ || s2_ < 0.5 * s0_) return mean;  // too little spread for a slope yet
    const double a = (s2_ * sc_ - s1_ * sxc_) / det,
                 b = std::clamp((s0_ * sxc_ - s1_ * sc_) / det, -o_.max_drift_rad_per_m, o_.max_drift_rad_per_m);
    // Extrapolated over the distance since the last accepted reading, but not far: across a long run
    // of rejected readings (iron nearby) a slope would otherwise run the heading away.
    return a + b * std::min(since_reading_m_ + pending_m_, kMaxTrendExtrapolationM);
  }
  /// theta_enc of eq. 6: the encoders' heading, with the camera's corrections for complex_vo.
  double relativeHeading() const {
    if (!visual_) return dr_.pose().yaw_rad;
    return dr_.pose().yaw_rad + visual_->offset() + (travel_->slipping() ? visual_->predictedSince(now_s_) : 0.0);
  }
  double headingRec() const { return wrapAngle(relativeHeading() + correctionHere()); }  // eq. 6

  /// Adds a gated correction to the run of gated ones (forgetting over reacquire_distance_m) and
  /// says whether that run is long and steady enough to re-acquire the compass on.
  bool steadyAfterGating(double correction, double w) {
    if (o_.reacquire_spread_rad <= 0.0) return false;
    // Unwrapped around the run's mean, so that +-180 degrees cannot spread it.
    const double c = gated_.s0 > 0 ? gated_.mean() + angleDifference(correction, gated_.mean()) : correction;
    const double forget = std::exp(-w / o_.reacquire_distance_m);
    gated_.s0 = gated_.s0 * forget + w;
    gated_.sc = gated_.sc * forget + w * c;
    gated_.scc = gated_.scc * forget + w * c * c;
    // Forgetting over reacquire_distance_m, the weight reaches (1 - 1/e) of it after that distance.
    if (gated_.s0 < (1.0 - std::exp(-1.0)) * o_.reacquire_distance_m) return false;  // not long enough yet
    const double mean = gated_.mean();
    const double variance = std::max(0.0, gated_.scc / gated_.s0 - mean * mean);
    return std::sqrt(variance) <= o_.reacquire_spread_rad;
  }

  DeadReckoning dr_;
  ComplexOptions o_;
  std::optional<VisualHeadingCorrection> visual_;
  std::optional<WheelTravelCheck> travel_;
  double encoder_heading_unwrapped_ = 0, encoder_travel_m_ = 0, now_s_ = 0;  ///< now_s_: the newest encoder time
  // Distance-weighted sums of the accepted corrections c at distances x relative to now:
  // s0 = sum w, s1 = sum w x, s2 = sum w x^2, sc = sum w c, sxc = sum w x c (forgetting over distance).
  double s0_ = 0, s1_ = 0, s2_ = 0, sc_ = 0, sxc_ = 0;
  double since_reading_m_ = 0, pending_m_ = 0, rejected_run_m_ = 0;
  // The run of gated corrections since the last accepted one (distance-weighted sums of c and c^2).
  struct GatedRun {
    double s0 = 0, sc = 0, scc = 0;
    double mean() const { return sc / s0; }
  } gated_;
  Pose3 pose_;
};

/// An extended Kalman filter over (x, y, yaw, compass bias): odometry predicts, the compass corrects,
/// with a Mahalanobis gate on its innovation. ekf_vo (N = 5) adds a clone of the yaw at the camera's
/// last frame (stochastic cloning), so that a heading change the camera measured between two frames
/// is an exact measurement of yaw - yaw_clone, whatever the compass did to the yaw in between.
template <int N>
class EkfEstimator final : public Estimator {
  static_assert(N == 4 || N == 5);
  static constexpr double kMaxEncoderLagS = 0.02;  ///< a camera frame's stamp past the newest encoder reading
  static constexpr bool kVisual = N == 5;
  static constexpr double kPositionGateChi2 = 13.8;  ///< chi-square 2 dof at 99.9 %
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;
  using Row = Eigen::Matrix<double, 1, N>;

 public:
  EkfEstimator(const OdometryGeometry& g, const Pose2& start, const EkfOptions& o)
      : dr_(g, start), o_(o), wheel_base_m_(g.wheel_base_m) {
    o_.validate();
    x_.setZero();
    x_.template head<4>() << start.x_m, start.y_m, start.yaw_rad, 0.0;
    P_.setZero();
    P_.template topLeftCorner<4, 4>() =
        Eigen::Vector4d(1e-6, 1e-6, std::pow(o_.initial_heading_sigma_rad, 2), std::pow(o_.initial_bias_sigma_rad, 2)).asDiagonal();
    if constexpr (kVisual) cloneYaw(-1e300);
  }
  std::string_view name() const override { return kVisual ? "ekf_vo" : "ekf"; }

  ReadingStatus updateEncoders(const EncoderReading& r) override {
    const ReadingStatus s = screenEncoders(r, dr_);
    if (s != ReadingStatus::kUsed) return count(s, Sensor::kEncoders);
    dr_.update(r);
    encoder_turn_rad_ += dr_.lastTurn();
    const double du = dr_.lastTravel(), dth = dr_.lastTurn(), heading = x_[2] + 0.5 * dth;
    x_[0] += du * std::cos(heading);
    x_[1] += du * std::sin(heading);
    x_[2] = wrapAngle(x_[2] + dth);
    Matrix F = Matrix::Identity();
    F(0, 2) = -du * std::sin(heading);
    F(1, 2) = du * std::cos(heading);
    const double d = std::abs(du) + 0.5 * wheel_base_m_ * std::abs(dth);  // wheel travel drives the noise
    since_compass_m_ += std::abs(du);
    Vector q = Vector::Zero();  // the clone does not move
    q.template head<4>() << std::pow(o_.position_noise_per_m, 2) * d, std::pow(o_.position_noise_per_m, 2) * d,
        std::pow(o_.heading_noise_per_m, 2) * d, std::pow(o_.bias_noise_per_m, 2) * d;
    P_ = F * P_ * F.transpose();
    P_.diagonal() += q;
    return count(s, Sensor::kEncoders);
  }

  ReadingStatus updateCompass(const CompassReading& r) override {
    const ReadingStatus s = screenCompass(r);
    if (s != ReadingStatus::kUsed) return count(s, Sensor::kCompass);
    // Distance, not time (as eq. 8): the compass's errors near iron are errors of the place, so the
    // readings within one correlation length are one measurement, not many. Each reading's variance
    // is scaled by the correlation length over the distance it stands for: standing still, none counts.
    const double travelled = std::min(since_compass_m_, o_.compass_correlation_m);
    since_compass_m_ = 0.0;
    if (o_.field_gate && !fieldLooksClean(r, o_.field)) return count(ReadingStatus::kRejectedField, Sensor::kCompass);
    if (travelled < 1e-9) return count(s, Sensor::kCompass);  // weighs nothing
    Row H = Row::Zero();  // the compass reads yaw + bias
    H[2] = H[3] = 1.0;
    const double innovation = angleDifference(r.yaw_rad, x_[2] + x_[3]);
    const double R = o_.compass_sigma_rad * o_.compass_sigma_rad * o_.compass_correlation_m / travelled;
    const double S = (H * P_ * H.transpose())(0, 0) + R;
    if (innovation * innovation / S > o_.gate_chi2) {
      // A long run of rejections means the filter, not the compass, is off: let it listen again.
      if (++gated_in_a_row_ >= o_.reacquire_after) {
        P_(2, 2) += std::pow(degToRad(10), 2);
        gated_in_a_row_ = 0;
      }
      return count(ReadingStatus::kRejectedGate, Sensor::kCompass);
    }
    gated_in_a_row_ = 0;
    correct(H, innovation, S);
    return count(s, Sensor::kCompass);
  }

  ReadingStatus updateVisual(const VisualHeadingReading& r) override {
    if constexpr (!kVisual) {
      return ReadingStatus::kNotUsed;
    } else {
      if (const ReadingStatus s = screenVisual(r); s != ReadingStatus::kUsed) return count(s, Sensor::kCamera);
      // A frame after the encoders' newest reading (a reading repeated or late): the filter's yaw is
      // not yet the frame's, so neither a correction nor a clone can be taken from it; the next
      // interval then starts afresh. Else the encoders' turn since their reading would count twice
      // wherever the next interval does not start at this frame (encoder_dropout, docs/faults.md).
      if (r.time_s > last_encoder_time_ + kMaxEncoderLagS) {
        clone_time_s_ = -1e300;
        return count(ReadingStatus::kRejectedNoHistory, Sensor::kCamera);
      }
      if (r.time_s < r.reference_time_s || r.reference_time_s < clone_time_s_ - 1e-9) {
        return count(ReadingStatus::kRejectedTimeReversed, Sensor::kCamera);
      }
      // The clone is the yaw at the frame the last reading ended on; an interval that starts at a frame
      // this filter never heard of (the camera lost its track there) cannot be used, and starts afresh.
      if (r.reference_time_s > clone_time_s_ + 1e-9) {
        cloneYaw(r.time_s);
        return count(ReadingStatus::kRejectedNoHistory, Sensor::kCamera);
      }
      Row H = Row::Zero();  // the camera measures yaw - yaw_clone
      H[2] = 1.0;
      H[4] = -1.0;
      const double innovation = angleDifference(r.yaw_change_rad, angleDifference(x_[2], x_[4]));
      if (std::abs(innovation) > o_.visual_gate_rad) {
        cloneYaw(r.time_s);
        return count(ReadingStatus::kRejectedGate, Sensor::kCamera);
      }
      correct(H, innovation, (H * P_ * H.transpose())(0, 0) + o_.visual_sigma_rad * o_.visual_sigma_rad);
      cloneYaw(r.time_s);
      return count(ReadingStatus::kUsed, Sensor::kCamera);
    }
  }

  ReadingStatus updatePosition(const PositionReading& r) override {
    const ReadingStatus s = screenPosition(r);
    if (s != ReadingStatus::kUsed) return count(s, Sensor::kMap);
    Eigen::Matrix<double, 2, N> H = Eigen::Matrix<double, 2, N>::Zero();  // the map reads (x, y)
    H(0, 0) = H(1, 1) = 1.0;
    const Eigen::Vector2d innovation = r.position_m - x_.template head<2>();
    const Eigen::Matrix2d S = H * P_ * H.transpose() + r.covariance_m2;
    if (innovation.dot(S.ldlt().solve(innovation)) > kPositionGateChi2) return count(ReadingStatus::kRejectedGate, Sensor::kMap);
    const Eigen::Matrix<double, N, 2> K = P_ * H.transpose() * S.inverse();
    x_ += K * innovation;
    x_[2] = wrapAngle(x_[2]);
    P_ = (Matrix::Identity() - K * H) * P_;
    P_ = 0.5 * (P_ + P_.transpose()).eval();
    return count(s, Sensor::kMap);
  }

  Pose3 pose() const override {
    Pose3 p = dr_.pose();
    p.x_m = x_[0];
    p.y_m = x_[1];
    p.yaw_rad = x_[2];
    return p;
  }
  std::optional<Eigen::Matrix3d> covariance() const override { return P_.template topLeftCorner<3, 3>(); }

 private:
  void correct(const Row& H, double innovation, double S) {
    const Vector K = P_ * H.transpose() / S;
    x_ += K * innovation;
    x_[2] = wrapAngle(x_[2]);
    P_ = (Matrix::Identity() - K * H) * P_;
  }
  /// The clone := the yaw now, fully correlated with it.
  void cloneYaw(double time_s) {
    if constexpr (kVisual) {
      x_[4] = x_[2];
      P_.row(4) = P_.row(2);
      P_.col(4) = P_.col(2);
      P_(4, 4) = P_(2, 2);
      clone_time_s_ = time_s;
    }
  }

  DeadReckoning dr_;
  EkfOptions o_;
  double wheel_base_m_;
  int gated_in_a_row_ = 0;
  double since_compass_m_ = 0.0;  ///< travelled since the last compass reading
  double clone_time_s_ = -1e300;
  Vector x_;
  Matrix P_;
};

}  // namespace

std::unique_ptr<Estimator> makeEstimator(EstimatorKind kind, const OdometryGeometry& odometry, const Pose2& start,
                                         const ComplexOptions& complex, const EkfOptions& ekf) {
  switch (kind) {
    case EstimatorKind::kDeadReckoning: return std::make_unique<DeadReckoningEstimator>(odometry, start);
    case EstimatorKind::kCompass: return std::make_unique<CompassEstimator>(odometry, start);
    case EstimatorKind::kComplex: return std::make_unique<ComplexEstimator>(odometry, start, complex, false);
    case EstimatorKind::kComplexVisual: return std::make_unique<ComplexEstimator>(odometry, start, complex, true);
    case EstimatorKind::kEkf: return std::make_unique<EkfEstimator<4>>(odometry, start, ekf);
    case EstimatorKind::kEkfVisual: return std::make_unique<EkfEstimator<5>>(odometry, start, ekf);
  }
  return nullptr;
}

}  // namespace stereonav::positioning
