#include "stereonav/robot/faults.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include <fmt/format.h>
#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/text_file.hpp"
#include "stereonav/io/yaml_reader.hpp"

namespace stereonav::robot {
namespace {

struct KindInfo {
  FaultKind kind;
  std::string_view name;
  double magnitude;  ///< NaN: the kind takes none
  std::string_view unit;
};

constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
constexpr std::array<KindInfo, kFaultKinds> kKinds = {{
    {FaultKind::kCompassSpike, "compass_spike", 180, "deg"},
    {FaultKind::kCompassDropout, "compass_dropout", kNone, ""},
    {FaultKind::kCompassStuck, "compass_stuck", kNone, ""},
    {FaultKind::kEncoderGlitch, "encoder_glitch", 500, "ticks"},
    {FaultKind::kEncoderDropout, "encoder_dropout", kNone, ""},
    {FaultKind::kEncoderWrap, "encoder_wrap", 100, "ticks"},
    {FaultKind::kWheelSlip, "wheel_slip", 0.5, "share of travel"},
    {FaultKind::kWheelStall, "wheel_stall", kNone, ""},
    {FaultKind::kCameraDrop, "camera_drop", kNone, ""},
    {FaultKind::kCameraBlack, "camera_black", kNone, ""},
    {FaultKind::kCameraOverexposed, "camera_overexposed", 4, "gain"},
    {FaultKind::kCameraBlur, "camera_blur", 9, "px"},
    {FaultKind::kCameraLost, "camera_lost", kNone, ""},
    {FaultKind::kCameraDesync, "camera_desync", kNone, ""},
    {FaultKind::kClockJitter, "clock_jitter", 0.02, "s"},
    {FaultKind::kClockBackwards, "clock_backwards", 1, "s"},
    {FaultKind::kCommandLatency, "command_latency", 0.3, "s"},
    {FaultKind::kBumperChatter, "bumper_chatter", kNone, ""},
}};

const KindInfo& info(FaultKind k) { return kKinds[static_cast<std::size_t>(k)]; }

/// The bounds of a kind's magnitude: what a sensor or a motor can plausibly do.
std::pair<double, double> magnitudeRange(FaultKind k) {
  switch (k) {
    case FaultKind::kCompassSpike: return {-360, 360};
    case FaultKind::kEncoderGlitch: return {1, 30000};
    case FaultKind::kEncoderWrap: return {0, 65535};
    case FaultKind::kWheelSlip: return {-1, 10};
    case FaultKind::kCameraOverexposed: return {1, 255};
    case FaultKind::kCameraBlur: return {2, 101};
    case FaultKind::kClockJitter: return {0, 1};
    case FaultKind::kClockBackwards: return {0, 3600};
    case FaultKind::kCommandLatency: return {0, 5};
    default: return {0, 0};
  }
}

void validate(const Fault& f, const std::string& where) {
  if (!(f.from_s >= 0) || !(f.to_s > f.from_s)) {
    throw Error(fmt::format("{}: from_s {} and to_s {}: need 0 <= from_s < to_s", where, f.from_s, f.to_s));
  }
  if (!(f.share > 0 && f.share <= 1)) throw Error(fmt::format("{}: share {} must be in (0, 1]", where, f.share));
  const KindInfo& k = info(f.kind);
  if (std::isnan(f.magnitude)) return;
  if (std::isnan(k.magnitude)) throw Error(fmt::format("{}: {} takes no magnitude", where, k.name));
  const auto [lo, hi] = magnitudeRange(f.kind);
  if (!(f.magnitude >= lo && f.magnitude <= hi)) {
    throw Error(fmt::format("{}: magnitude {} of {} is outside [{}, {}] {}", where, f.magnitude, k.name, lo, hi, k.unit));
  }
}

FaultKind kindOrThrow(std::string_view name, const std::string& where) {
  if (const auto k = faultKindFromString(name)) return *k;
  throw Error(fmt::format("{}: unknown fault kind '{}'; the kinds: {}", where, name, faultKindNames()));
}

}  // namespace

std::string_view toString(FaultKind k) { return info(k).name; }

std::optional<FaultKind> faultKindFromString(std::string_view name) {
  for (const KindInfo& k : kKinds)
    if (k.name == name) return k.kind;
  return std::nullopt;
}

std::string faultKindNames() {
  std::string names;
  for (const KindInfo& k : kKinds) names += (names.empty() ? "" : ", ") + std::string(k.name);
  return names;
}

double defaultMagnitude(FaultKind k) { return info(k).magnitude; }
std::string_view magnitudeUnit(FaultKind k) { return info(k).unit; }

double Fault::magnitudeOrDefault() const { return std::isnan(magnitude) ? defaultMagnitude(kind) : magnitude; }

long long FaultCounts::total() const {
  long long n = 0;
  for (const long long c : changed) n += c;
  return n;
}

FaultSpec parseFaultSpec(std::string_view yaml, const std::string& source) {
  const io::YamlReader rd("faults", source);
  return rd.guard([&] {
    const YAML::Node root = rd.load(yaml);
    FaultSpec spec;
    if (!root || root.IsNull()) return spec;  // an empty file: no faults
    if (!root.IsMap()) rd.fail(root, "faults", "write a map with a 'faults:' list (docs/faults.md)");
    rd.allowKeys(root, "faults file", {"faults", "seed"});
    if (root["seed"]) {
      const double seed = rd.number(root, "faults file", "seed", std::nullopt, 0, 9007199254740992.0);
      if (seed != std::floor(seed)) rd.fail(root["seed"], "seed", "must be a whole number");
      spec.seed = static_cast<std::uint64_t>(seed);
    }
    const YAML::Node list = root["faults"];
    if (!list || list.IsNull()) return spec;
    if (!list.IsSequence()) rd.fail(list, "faults", "must be a list of {kind, from_s, to_s, share, magnitude}");
    if (list.size() > 1000) rd.fail(list, "faults", fmt::format("{} faults; at most 1000", list.size()));
    for (std::size_t i = 0; i < list.size(); ++i) {
      const YAML::Node n = list[i];
      const std::string ctx = fmt::format("faults[{}]", i);
      if (!n.IsMap()) rd.fail(n, ctx, "must be a map {kind, from_s, to_s, share, magnitude}");
      rd.allowKeys(n, ctx, {"kind", "from_s", "to_s", "share", "magnitude"});
      Fault f;
      const YAML::Node kind = rd.required(n, ctx, "kind");
      const std::string name = rd.text(n, ctx, "kind", "");
      if (!faultKindFromString(name)) rd.fail(kind, ctx + ".kind", fmt::format("'{}' is not a fault kind; the kinds: {}", name, faultKindNames()));
      f.kind = *faultKindFromString(name);
      f.from_s = rd.number(n, ctx, "from_s", 0.0, 0, 1e7);
      f.to_s = n["to_s"] ? rd.number(n, ctx, "to_s", std::nullopt, 0, 1e7) : std::numeric_limits<double>::infinity();
      f.share = rd.number(n, ctx, "share", 1.0, 0, 1);
      if (n["magnitude"]) f.magnitude = rd.number(n, ctx, "magnitude", std::nullopt);
      try {
        validate(f, ctx);
      } catch (const Error& e) {
        rd.fail(n, ctx, std::string(e.what()).substr(ctx.size() + 2));
      }
      spec.faults.push_back(f);
    }
    return spec;
  });
}

FaultSpec loadFaultSpec(const std::string& path) {
  return parseFaultSpec(io::readTextFileBounded(path, 1u << 20, "--faults"), path);
}

Fault parseFaultFlag(const std::string& text) {
  const std::string where = fmt::format("--fault '{}'", text);
  const std::size_t colon = text.find(':');
  Fault f;
  f.kind = kindOrThrow(text.substr(0, colon), where);
  if (colon != std::string::npos) {
    std::stringstream rest(text.substr(colon + 1));
    std::string item;
    while (std::getline(rest, item, ',')) {
      const std::size_t eq = item.find('=');
      const std::string key = item.substr(0, eq);
      double value = NAN;
      try {
        std::size_t used = 0;
        if (eq == std::string::npos) throw std::invalid_argument(key);
        value = std::stod(item.substr(eq + 1), &used);
        if (used != item.size() - eq - 1) throw std::invalid_argument(key);
      } catch (const std::exception&) {
        throw Error(fmt::format("{}: write KIND[:key=value,...] with keys from_s, to_s, share, magnitude, e.g. compass_spike:share=0.05", where));
      }
      if (key == "from_s") f.from_s = value;
      else if (key == "to_s") f.to_s = value;
      else if (key == "share") f.share = value;
      else if (key == "magnitude") f.magnitude = value;
      else throw Error(fmt::format("{}: unknown key '{}'; the keys: from_s, to_s, share, magnitude", where, key));
    }
  }
  validate(f, where);
  return f;
}

std::string describeFaults(const FaultSpec& spec) {
  std::string out;
  for (const Fault& f : spec.faults) {
    std::string keys;
    const auto add = [&keys](std::string_view key, double v) { keys += fmt::format("{}{}={}", keys.empty() ? "" : ",", key, v); };
    if (f.from_s != 0) add("from_s", f.from_s);
    if (std::isfinite(f.to_s)) add("to_s", f.to_s);
    if (f.share != 1) add("share", f.share);
    if (!std::isnan(f.magnitude)) add("magnitude", f.magnitude);
    out += fmt::format("{}{}{}{}", out.empty() ? "" : ";", toString(f.kind), keys.empty() ? "" : ":", keys);
  }
  if (spec.seed) out += fmt::format("{}seed={}", out.empty() ? "" : ";", *spec.seed);
  return out;
}

FaultyRobotIO::FaultyRobotIO(RobotIO& inner, FaultSpec spec, std::uint64_t seed, double wheel_base_m, int counter_bits)
    : inner_(inner),
      wheel_base_m_(wheel_base_m),
      tick_mask_(counter_bits >= 32 ? 0xffffffffu : (std::uint32_t{1} << counter_bits) - 1) {
  if (!(wheel_base_m > 0) || counter_bits < 8 || counter_bits > 32)
    throw Error(fmt::format("fault injection: wheel base {} m and counter bits {}: need > 0 and 8..32", wheel_base_m, counter_bits));
  const std::uint64_t base = spec.seed.value_or(seed);
  for (std::size_t i = 0; i < spec.faults.size(); ++i) {
    active_.push_back(Active{.fault = spec.faults[i], .rng = Rng(base * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull * (i + 1))});
  }
}

bool FaultyRobotIO::strikes(Active& a, double t_s) {
  if (t_s < a.fault.from_s || t_s >= a.fault.to_s) return false;
  return a.fault.share >= 1.0 || a.rng.uniform() < a.fault.share;
}

MotorCommand FaultyRobotIO::obeyed(const MotorCommand& wanted, double t_s) {
  MotorCommand c = wanted;
  for (Active& a : active_) {
    if (a.fault.kind != FaultKind::kWheelStall || !strikes(a, t_s)) continue;
    // The left wheel stands; the right turns as commanded: v_r = v + w B/2 (eq. 1).
    const double v_right = c.v_mps + c.omega_radps * wheel_base_m_ / 2;
    c.v_mps = v_right / 2;
    c.omega_radps = v_right / wheel_base_m_;
    ++counts_.changed[static_cast<std::size_t>(a.fault.kind)];
  }
  return c;
}

void FaultyRobotIO::command(const MotorCommand& command) {
  double delay_s = 0;
  for (Active& a : active_) {
    if (a.fault.kind == FaultKind::kCommandLatency && strikes(a, time_s_)) {
      delay_s = std::max(delay_s, a.fault.magnitudeOrDefault());
      ++counts_.changed[static_cast<std::size_t>(a.fault.kind)];
    }
  }
  pending_.push_back(Pending{.due_s = time_s_ + delay_s, .command = command});
  // The newest command that is due reaches the motors; older ones are overtaken.
  std::size_t due = pending_.size();
  for (std::size_t i = 0; i < pending_.size(); ++i)
    if (pending_[i].due_s <= time_s_ + 1e-9) due = i;
  if (due < pending_.size()) {
    wanted_ = pending_[due].command;
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(due) + 1);
  }
  inner_.command(obeyed(wanted_, time_s_));
}

SensorFrame FaultyRobotIO::advance(double dt_s, bool want_stereo) {
  SensorFrame f = inner_.advance(dt_s, want_stereo);
  time_s_ = f.time_s;
  spoilEncoders(f);
  spoilCompass(f);
  spoilCamera(f);
  for (Active& a : active_) {
    if (a.fault.kind == FaultKind::kBumperChatter && !f.bumper && strikes(a, f.time_s)) {
      f.bumper = true;
      ++counts_.changed[static_cast<std::size_t>(a.fault.kind)];
    }
  }
  spoilClock(f);
  return f;
}

void FaultyRobotIO::spoilCompass(SensorFrame& f) {
  bool stuck = false;
  for (Active& a : active_) {
    const auto k = a.fault.kind;
    if (k != FaultKind::kCompassSpike && k != FaultKind::kCompassDropout && k != FaultKind::kCompassStuck) continue;
    if (k == FaultKind::kCompassStuck && f.compass && strikes(a, f.time_s)) {
      if (!stuck_compass_) stuck_compass_ = *f.compass;
      const double t = f.compass->time_s;
      *f.compass = *stuck_compass_;
      f.compass->time_s = t;
      stuck = true;
      ++counts_.changed[static_cast<std::size_t>(k)];
    } else if (k == FaultKind::kCompassSpike && f.compass && strikes(a, f.time_s)) {
      // The heading and the magnetometer's field turn together (a calibrated compass reads the
      // heading from the field): the levelled field turns the other way about the vertical.
      const double turn = degToRad(a.fault.magnitudeOrDefault());
      CompassReading& c = *f.compass;
      const Eigen::Matrix3d level = (Eigen::AngleAxisd(c.pitch_rad, Eigen::Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(c.roll_rad, Eigen::Vector3d::UnitX()))
                                        .toRotationMatrix();
      c.field_body = level.transpose() * Eigen::AngleAxisd(-turn, Eigen::Vector3d::UnitZ()) * level * c.field_body;
      c.yaw_rad = wrapAngle(c.yaw_rad + turn);
      ++counts_.changed[static_cast<std::size_t>(k)];
    } else if (k == FaultKind::kCompassDropout && f.compass && strikes(a, f.time_s)) {
      f.compass.reset();
      ++counts_.changed[static_cast<std::size_t>(k)];
    }
  }
  if (!stuck) stuck_compass_.reset();
}

void FaultyRobotIO::spoilEncoders(SensorFrame& f) {
  const EncoderReading truth = f.encoders;
  for (Active& a : active_) {
    const auto k = a.fault.kind;
    const auto count = [&] { ++counts_.changed[static_cast<std::size_t>(k)]; };
    if (k == FaultKind::kEncoderWrap) {
      // An offset, not a draw: the counters simply started elsewhere.
      const std::uint32_t offset = tick_mask_ - static_cast<std::uint32_t>(a.fault.magnitudeOrDefault()) + 1;
      if (f.time_s >= a.fault.from_s && f.time_s < a.fault.to_s) {
        f.encoders.left_ticks = (f.encoders.left_ticks + offset) & tick_mask_;
        f.encoders.right_ticks = (f.encoders.right_ticks + offset) & tick_mask_;
        count();
      }
    } else if (k == FaultKind::kWheelSlip) {
      if (last_true_encoders_ && strikes(a, f.time_s)) {
        const std::int64_t moved = signedTicks(truth.left_ticks - last_true_encoders_->left_ticks);
        slip_extra_ticks_ += static_cast<std::int64_t>(std::llround(moved * a.fault.magnitudeOrDefault()));
        count();
      }
      f.encoders.left_ticks = static_cast<std::uint32_t>(static_cast<std::int64_t>(f.encoders.left_ticks) + slip_extra_ticks_) & tick_mask_;
    } else if (k == FaultKind::kEncoderGlitch && strikes(a, f.time_s)) {
      const bool left = a.rng.uniform() < 0.5;
      const auto jump = static_cast<std::int64_t>(a.fault.magnitudeOrDefault()) * (a.rng.uniform() < 0.5 ? -1 : 1);
      std::uint32_t& ticks = left ? f.encoders.left_ticks : f.encoders.right_ticks;
      ticks = static_cast<std::uint32_t>(static_cast<std::int64_t>(ticks) + jump) & tick_mask_;
      count();
    } else if (k == FaultKind::kEncoderDropout && last_encoders_ && strikes(a, f.time_s)) {
      f.encoders = *last_encoders_;
      count();
    }
  }
  last_true_encoders_ = truth;
  last_encoders_ = f.encoders;
}

std::int64_t FaultyRobotIO::signedTicks(std::uint32_t delta) const {
  delta &= tick_mask_;
  return delta > tick_mask_ / 2 ? static_cast<std::int64_t>(delta) - static_cast<std::int64_t>(tick_mask_) - 1 : delta;
}

void FaultyRobotIO::spoilCamera(SensorFrame& f) {
  if (!f.stereo) return;
  const bool desync = std::any_of(active_.begin(), active_.end(), [](const Active& a) { return a.fault.kind == FaultKind::kCameraDesync; });
  std::optional<ImageU8> right_before;
  if (desync) right_before = f.stereo->right;
  for (Active& a : active_) {
    const auto k = a.fault.kind;
    if (k < FaultKind::kCameraDrop || k > FaultKind::kCameraDesync || !f.stereo) continue;
    if (!strikes(a, f.time_s)) continue;
    if (k == FaultKind::kCameraDesync && !previous_right_) continue;
    ++counts_.changed[static_cast<std::size_t>(k)];
    StereoFrame& s = *f.stereo;
    const auto each = [&](auto&& op) {
      for (ImageU8* img : {&s.left, &s.right}) {
        std::uint8_t* p = img->data();
        for (std::size_t i = 0; i < static_cast<std::size_t>(img->width()) * static_cast<std::size_t>(img->height()); ++i) p[i] = op(p[i]);
      }
    };
    switch (k) {
      case FaultKind::kCameraDrop: f.stereo.reset(); break;
      case FaultKind::kCameraBlack: each([](std::uint8_t) { return std::uint8_t{0}; }); break;
      case FaultKind::kCameraOverexposed: {
        const double gain = a.fault.magnitudeOrDefault();
        each([gain](std::uint8_t v) { return static_cast<std::uint8_t>(std::min(255.0, v * gain)); });
        break;
      }
      case FaultKind::kCameraBlur: {
        const int k_px = static_cast<int>(a.fault.magnitudeOrDefault());
        for (ImageU8* img : {&s.left, &s.right}) {
          cv::Mat m(img->height(), img->width(), CV_8UC1, img->data());
          cv::Mat blurred;
          cv::blur(m, blurred, cv::Size(k_px, 1));
          blurred.copyTo(m);
        }
        break;
      }
      case FaultKind::kCameraLost: std::fill(s.right.data(), s.right.data() + static_cast<std::size_t>(s.right.width()) * static_cast<std::size_t>(s.right.height()), std::uint8_t{0}); break;
      case FaultKind::kCameraDesync:
        if (previous_right_->width() == s.right.width() && previous_right_->height() == s.right.height()) s.right = *previous_right_;
        break;
      default: break;
    }
  }
  if (desync) previous_right_ = std::move(right_before);
}

void FaultyRobotIO::spoilClock(SensorFrame& f) {
  for (Active& a : active_) {
    const auto k = a.fault.kind;
    if (k == FaultKind::kClockBackwards && f.time_s >= a.fault.from_s && f.time_s < a.fault.to_s) {
      const double back = a.fault.magnitudeOrDefault();
      f.time_s -= back;
      f.encoders.time_s -= back;
      if (f.compass) f.compass->time_s -= back;
      if (f.stereo) f.stereo->time_s -= back;
      ++counts_.changed[static_cast<std::size_t>(k)];
    } else if (k == FaultKind::kClockJitter && strikes(a, f.time_s)) {
      // Each reading's stamp on its own: the board's and the camera's clocks jitter apart.
      const double sigma = a.fault.magnitudeOrDefault();
      f.encoders.time_s += a.rng.normal(0, sigma);
      if (f.compass) f.compass->time_s += a.rng.normal(0, sigma);
      if (f.stereo) f.stereo->time_s += a.rng.normal(0, sigma);
      ++counts_.changed[static_cast<std::size_t>(k)];
    }
  }
}

}  // namespace stereonav::robot
