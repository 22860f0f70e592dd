#pragma once
// Fault injection at the RobotIO seam (docs/faults.md): a FaultyRobotIO wraps any RobotIO (the
// simulator, the serial robot, a replayed log) and spoils what it senses and how it obeys, as a spec
// says: spikes, dropouts and stuck values, encoder glitches and slips, a stalled wheel, lost, dark,
// blurred or unsynchronised camera frames, a jittering or reversed clock, late commands, a chattering
// bumper. The stack behind it cannot tell the faults from the robot's own.
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "stereonav/core/rng.hpp"
#include "stereonav/core/robot_io.hpp"

namespace stereonav::robot {

enum class FaultKind {
  kCompassSpike,       ///< a reading (its heading and its field) turned by `magnitude` degrees (180)
  kCompassDropout,     ///< no compass reading
  kCompassStuck,       ///< the compass repeats its reading from the fault's start, with fresh times
  kEncoderGlitch,      ///< one counter of one reading off by +-`magnitude` ticks (500), right the next
  kEncoderDropout,     ///< the board repeats its last encoder reading, time stamp and all
  kEncoderWrap,        ///< both counters start `magnitude` ticks (100) before they wrap
  kWheelSlip,          ///< the left wheel's encoder counts (1 + `magnitude`) (0.5) times its travel
  kWheelStall,         ///< the left wheel stands, whatever is commanded (its encoder shows it)
  kCameraDrop,         ///< no stereo pair where one was asked for
  kCameraBlack,        ///< both images black
  kCameraOverexposed,  ///< both images washed out: grey values times `magnitude` (4), clipped at 255
  kCameraBlur,         ///< both images blurred along the rows over `magnitude` pixels (9)
  kCameraLost,         ///< the right camera black: one camera lost
  kCameraDesync,       ///< the right image is the previous pair's: the pair out of sync by a frame
  kClockJitter,        ///< every time stamp moved by a normal error of `magnitude` seconds (0.02)
  kClockBackwards,     ///< from the fault's start every time stamp `magnitude` seconds (1) earlier
  kCommandLatency,     ///< commands reach the motors `magnitude` seconds (0.3) late
  kBumperChatter,      ///< the bumper reports a press without any contact
};
inline constexpr int kFaultKinds = static_cast<int>(FaultKind::kBumperChatter) + 1;

std::string_view toString(FaultKind k);
std::optional<FaultKind> faultKindFromString(std::string_view name);
/// Every kind's name, comma-separated (for messages).
std::string faultKindNames();
/// The kind's `magnitude` when the spec gives none, and its unit (for the docs and messages).
double defaultMagnitude(FaultKind k);
std::string_view magnitudeUnit(FaultKind k);

/// One fault: active from `from_s` to `to_s` of the robot's own clock (the inner RobotIO's time),
/// on a `share` of the readings (or cycles) in that window, drawn at random.
struct Fault {
  FaultKind kind = FaultKind::kCompassSpike;
  double from_s = 0, to_s = std::numeric_limits<double>::infinity();
  double share = 1.0;
  double magnitude = std::numeric_limits<double>::quiet_NaN();  ///< NaN: defaultMagnitude(kind)
  double magnitudeOrDefault() const;
};

struct FaultSpec {
  std::vector<Fault> faults;
  std::optional<std::uint64_t> seed;  ///< the faults' draws; none: the mission's seed
  bool empty() const { return faults.empty(); }
};

/// A fault spec file (docs/faults.md): `faults:` a list of {kind, from_s, to_s, share, magnitude},
/// optional `seed:`. Throws Error naming the file, the line and the key.
FaultSpec parseFaultSpec(std::string_view yaml, const std::string& source);
FaultSpec loadFaultSpec(const std::string& path);
/// A flag's fault: KIND[:key=value,...] with keys from_s, to_s, share, magnitude,
/// e.g. "compass_spike:share=0.05" or "camera_black:from_s=20,to_s=30". Throws Error naming it.
Fault parseFaultFlag(const std::string& text);

/// The spec in the flags' words ("" for none): "compass_spike:share=0.05;camera_black:from_s=20,to_s=30",
/// the keys left at their defaults left out, the seed last ("seed=7") where the spec has one.
std::string describeFaults(const FaultSpec& spec);

/// What the faults did: readings (or cycles, or commands) each kind changed.
struct FaultCounts {
  std::array<long long, kFaultKinds> changed{};
  long long total() const;
};

class FaultyRobotIO final : public RobotIO {
 public:
  /// `inner` must outlive this. `wheel_base_m`: for a stalled wheel, the body speeds that leave the
  /// other wheel's speed as commanded; `counter_bits`: where the encoder counters wrap.
  FaultyRobotIO(RobotIO& inner, FaultSpec spec, std::uint64_t seed, double wheel_base_m = 0.26, int counter_bits = 16);
  void command(const MotorCommand& command) override;
  SensorFrame advance(double dt_s, bool want_stereo) override;
  const FaultCounts& counts() const { return counts_; }

 private:
  struct Active {
    Fault fault;
    Rng rng;
  };
  /// Whether `a` strikes this reading at inner time `t_s` (a draw per reading within its window).
  bool strikes(Active& a, double t_s);
  void spoilCompass(SensorFrame& f);
  void spoilEncoders(SensorFrame& f);
  void spoilCamera(SensorFrame& f);
  void spoilClock(SensorFrame& f);
  MotorCommand obeyed(const MotorCommand& wanted, double t_s);
  /// A counter difference as the shortest signed way round.
  std::int64_t signedTicks(std::uint32_t delta) const;

  RobotIO& inner_;
  std::vector<Active> active_;
  double wheel_base_m_;
  std::uint32_t tick_mask_;
  FaultCounts counts_;
  double time_s_ = 0;  ///< the inner clock at the last advance
  std::optional<CompassReading> stuck_compass_;
  std::optional<EncoderReading> last_encoders_;  ///< as delivered (the stack's last reading)
  std::optional<EncoderReading> last_true_encoders_;
  std::int64_t slip_extra_ticks_ = 0;
  std::optional<ImageU8> previous_right_;
  struct Pending {
    double due_s;
    MotorCommand command;
  };
  std::vector<Pending> pending_;
  MotorCommand wanted_;
};

}  // namespace stereonav::robot
