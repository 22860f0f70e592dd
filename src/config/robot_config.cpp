// The robot config file: one table of keys serves the reader, the writer and the range checks.
#include "stereonav/config/robot_config.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <fmt/format.h>

#include "stereonav/core/angles.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/io/text_file.hpp"
#include "stereonav/io/yaml_reader.hpp"

namespace stereonav::config {
namespace {

/// One number of the file: where it lives in RobotConfig, the file's unit (value in file = value /
/// to_internal), its range in file units, and the comment the writer puts beside it.
struct NumberKey {
  const char* key;
  double& (*ref)(RobotConfig&);
  double to_internal, lo, hi;
  const char* help;
};

struct Section {
  const char* name;
  const char* help;
  std::vector<NumberKey> numbers;
  std::vector<std::pair<const char*, bool& (*)(RobotConfig&)>> flags;
  std::vector<std::pair<const char*, int& (*)(RobotConfig&)>> integers;  // (range checked by validate())
};

const double kDeg = std::numbers::pi / 180.0;

const std::vector<Section>& sections() {
  static const std::vector<Section> s{
      {"odometry",
       "the encoder geometry the estimators believe (calibrate-odometry --write-config fills it in)",
       {{"wheel_base_m", [](RobotConfig& c) -> double& { return c.odometry.wheel_base_m; }, 1, 0.01, 10, "B of eq. 2-4 [m]"},
        {"left_wheel_radius_m", [](RobotConfig& c) -> double& { return c.odometry.left_wheel_radius_m; }, 1, 0.001, 2, "[m]"},
        {"right_wheel_radius_m", [](RobotConfig& c) -> double& { return c.odometry.right_wheel_radius_m; }, 1, 0.001, 2, "[m]"}},
       {},
       {{"ticks_per_rev", [](RobotConfig& c) -> int& { return c.odometry.ticks_per_rev; }},
        {"counter_bits", [](RobotConfig& c) -> int& { return c.odometry.counter_bits; }}}},
      {"complex",
       "complex positioning, eq. 6-8 (docs/positioning.md)",
       {{"averaging_distance_m", [](RobotConfig& c) -> double& { return c.complex.averaging_distance_m; }, 1, 0.01, 1000,
         "eq. 8's mean forgets over this distance travelled [m]"},
        {"gate_deg", [](RobotConfig& c) -> double& { return c.complex.gate_rad; }, kDeg, 0.1, 180,
         "reject a correction this far from the running one [deg]"},
        {"prior_distance_m", [](RobotConfig& c) -> double& { return c.complex.prior_distance_m; }, 1, 0, 1000,
         "weight of the start heading, as if measured over this distance [m]"},
        {"max_drift_deg_per_m", [](RobotConfig& c) -> double& { return c.complex.max_drift_rad_per_m; }, kDeg, 0.001, 57,
         "the trend's slope bound: what the encoders can drift [deg/m]"},
        {"reacquire_distance_m", [](RobotConfig& c) -> double& { return c.complex.reacquire_distance_m; }, 1, 0.01, 1000,
         "re-acquire after gated corrections this long ... [m]"},
        {"reacquire_spread_deg", [](RobotConfig& c) -> double& { return c.complex.reacquire_spread_rad; }, kDeg, 0, 180,
         "... that agree within this (std; 0 = never) [deg]"},
        {"visual_gate_deg", [](RobotConfig& c) -> double& { return c.complex.visual_gate_rad; }, kDeg, 0.1, 180,
         "complex_vo: reject a camera heading change this far from the encoders' [deg]"},
        {"visual_averaging_distance_m", [](RobotConfig& c) -> double& { return c.complex.visual_averaging_distance_m; }, 1, 0.01,
         100000, "complex_vo: eq. 8's mean forgets over this distance [m]"},
        {"visual_prior_distance_m", [](RobotConfig& c) -> double& { return c.complex.visual_prior_distance_m; }, 1, 0, 100000,
         "complex_vo: weight of the start heading [m]"},
        {"slip_share", [](RobotConfig& c) -> double& { return c.complex.slip_share; }, 1, 0, 0.99,
         "complex_vo: wheels slip when their travel departs from the camera's by this share (0 = off)"},
        {"slip_window_m", [](RobotConfig& c) -> double& { return c.complex.slip_window_m; }, 1, 0.01, 100,
         "complex_vo: ... over this much of the camera's travel [m]"}},
       {{"follow_trend", [](RobotConfig& c) -> bool& { return c.complex.follow_trend; }},
        {"field_gate", [](RobotConfig& c) -> bool& { return c.complex.field_gate; }}},
       {}},
      {"ekf",
       "the extended Kalman filter (pose + compass bias)",
       {{"heading_noise_per_m", [](RobotConfig& c) -> double& { return c.ekf.heading_noise_per_m; }, 1, 1e-6, 10,
         "encoder heading random walk [rad/sqrt(m)]"},
        {"position_noise_per_m", [](RobotConfig& c) -> double& { return c.ekf.position_noise_per_m; }, 1, 1e-6, 10, "[m/sqrt(m)]"},
        {"bias_noise_per_m", [](RobotConfig& c) -> double& { return c.ekf.bias_noise_per_m; }, 1, 1e-6, 10,
         "compass bias random walk [rad/sqrt(m)]"},
        {"compass_sigma_deg", [](RobotConfig& c) -> double& { return c.ekf.compass_sigma_rad; }, kDeg, 0.01, 90,
         "compass error: noise, what calibration leaves, iron's distortion [deg]"},
        {"compass_correlation_m", [](RobotConfig& c) -> double& { return c.ekf.compass_correlation_m; }, 1, 0.001, 1000,
         "the compass error's correlation length: readings within it are one measurement [m]"},
        {"initial_bias_sigma_deg", [](RobotConfig& c) -> double& { return c.ekf.initial_bias_sigma_rad; }, kDeg, 0.01, 180, "[deg]"},
        {"initial_heading_sigma_deg", [](RobotConfig& c) -> double& { return c.ekf.initial_heading_sigma_rad; }, kDeg, 0.001, 180,
         "the start heading's uncertainty [deg]"},
        {"visual_sigma_deg", [](RobotConfig& c) -> double& { return c.ekf.visual_sigma_rad; }, kDeg, 0.001, 90,
         "ekf_vo: noise of the camera's heading change between two frames [deg]"},
        {"visual_gate_deg", [](RobotConfig& c) -> double& { return c.ekf.visual_gate_rad; }, kDeg, 0.1, 180,
         "ekf_vo: reject a camera heading change this far from the filter's [deg]"},
        {"gate_chi2", [](RobotConfig& c) -> double& { return c.ekf.gate_chi2; }, 1, 0.01, 1000, "Mahalanobis gate on the compass"}},
       {{"field_gate", [](RobotConfig& c) -> bool& { return c.ekf.field_gate; }}},
       {{"reacquire_after", [](RobotConfig& c) -> int& { return c.ekf.reacquire_after; }}}},
      {"field",
       "the earth field the compass should see after calibration; readings far off are iron (complex and ekf)",
       {{"horizontal", [](RobotConfig& c) -> double& { return c.complex.field.horizontal; }, 1, 1e-6, 1e6,
         "horizontal magnitude [the calibration's units]"},
        {"inclination_deg", [](RobotConfig& c) -> double& { return c.complex.field.inclination_rad; }, kDeg, -90, 90,
         "dip below the horizon [deg]"},
        {"magnitude_tolerance", [](RobotConfig& c) -> double& { return c.complex.field.magnitude_tolerance; }, 1, 0.001, 10,
         "relative"},
        {"inclination_tolerance_deg", [](RobotConfig& c) -> double& { return c.complex.field.inclination_tolerance_rad; }, kDeg,
         0.01, 180, "[deg]"}},
       {},
       {}},
  };
  return s;
}

}  // namespace

void RobotConfig::validate() const {
  odometry.validate();
  complex.validate();
  ekf.validate();
}

RobotConfig parseRobotConfig(std::string_view text, const std::string& source, const RobotConfig& defaults) {
  const io::YamlReader rd("config", source);
  return rd.guard([&] {
    const YAML::Node root = rd.load(text);
    RobotConfig c = defaults;
    if (!root || root.IsNull()) return c;  // an empty file: all defaults
    rd.allowKeys(root, "config",
                 {"estimator", "matcher", "moving_tracker", "watch_between_paces", "look_where_people_stood", "odometry", "complex",
                  "ekf", "field", "robot"});
    c.moving_tracker = rd.boolean(root, "config", "moving_tracker", c.moving_tracker);
    c.watch_between_paces = rd.boolean(root, "config", "watch_between_paces", c.watch_between_paces);
    c.look_where_people_stood = rd.boolean(root, "config", "look_where_people_stood", c.look_where_people_stood);
    if (const YAML::Node r = root["robot"]) {
      rd.allowKeys(r, "robot", {"port", "baud", "camera", "calib"});
      c.robot.port = rd.text(r, "robot", "port", c.robot.port);
      c.robot.camera = rd.text(r, "robot", "camera", c.robot.camera);
      c.robot.calib = rd.text(r, "robot", "calib", c.robot.calib);
      const double baud = rd.number(r, "robot", "baud", c.robot.baud, 300, 4e6);
      if (baud != std::floor(baud)) rd.fail(r["baud"], "robot.baud", fmt::format("{} is not a whole number", baud));
      c.robot.baud = static_cast<int>(baud);
    }
    if (const YAML::Node e = root["estimator"]) {
      const auto kind = e.IsScalar() ? positioning::estimatorKindFromString(e.Scalar()) : std::nullopt;
      if (!kind)
        rd.fail(e, "estimator",
                fmt::format("'{}': use one of {}", e.IsScalar() ? e.Scalar() : "?", positioning::estimatorKindNames()));
      c.estimator = *kind;
    }
    if (const YAML::Node m = root["matcher"]) {
      const auto kind = m.IsScalar() ? stereo::matcherKindFromString(m.Scalar()) : std::nullopt;
      if (!kind) rd.fail(m, "matcher", fmt::format("'{}': use sad or sgm", m.IsScalar() ? m.Scalar() : "?"));
      c.matcher = *kind;
    }
    for (const Section& s : sections()) {
      const YAML::Node n = root[s.name];
      if (!n) continue;
      std::vector<std::string_view> names;
      for (const auto& k : s.numbers) names.emplace_back(k.key);
      for (const auto& [k, ref] : s.flags) names.emplace_back(k);
      for (const auto& [k, ref] : s.integers) names.emplace_back(k);
      rd.allowKeys(n, s.name, names);
      for (const NumberKey& k : s.numbers) {
        double& v = k.ref(c);
        v = rd.number(n, s.name, k.key, v / k.to_internal, k.lo, k.hi) * k.to_internal;
      }
      for (const auto& [k, ref] : s.flags) ref(c) = rd.boolean(n, s.name, k, ref(c));
      for (const auto& [k, ref] : s.integers) {
        int& v = ref(c);
        const double x = rd.number(n, s.name, k, static_cast<double>(v), 0, 1e9);
        if (x != std::floor(x))
          rd.fail(n[k], fmt::format("{}.{}", s.name, k), fmt::format("{} is not a whole number", x));
        v = static_cast<int>(x);
      }
    }
    c.ekf.field = c.complex.field;
    try {
      c.validate();
    } catch (const Error& e) {
      throw Error(fmt::format("config '{}': {}", source, e.what()));
    }
    return c;
  });
}

std::string readRobotConfigFile(const std::string& path) {
  return io::readTextFileBounded(path, 1u << 20, "config", "write one with calibrate-odometry --write-config");
}

RobotConfig loadRobotConfig(const std::string& path, const RobotConfig& defaults) {
  return parseRobotConfig(readRobotConfigFile(path), path, defaults);
}

std::string robotConfigYaml(const RobotConfig& config, std::initializer_list<std::string_view> wanted) {
  RobotConfig c = config;
  const auto want = [&](std::string_view name) { return std::find(wanted.begin(), wanted.end(), name) != wanted.end(); };
  std::string out =
      "# stereonav robot configuration (docs/formats.md). Angles in degrees, lengths in metres;\n"
      "# a key left out keeps the command's default.\n";
  if (want("estimator")) out += fmt::format("estimator: {}   # {}\n", positioning::toString(c.estimator), positioning::estimatorKindNames());
  if (want("matcher")) {
    out += fmt::format("matcher: {}   # sad (block matching, eq. 9) or sgm (semi-global matching; docs/sgm.md)\n",
                       stereo::toString(c.matcher));
  }
  if (want("moving_tracker")) {
    out += fmt::format("moving_tracker: {}   # track what moves and plan round it (docs/planning.md)\n",
                       c.moving_tracker ? "true" : "false");
  }
  if (want("watch_between_paces")) {
    out += fmt::format("watch_between_paces: {}   # look at the pairs between the paces for what comes into the way (docs/planning.md)\n",
                       c.watch_between_paces ? "true" : "false");
  }
  if (want("look_where_people_stood")) {
    out += fmt::format("look_where_people_stood: {}   # before driving on, look where a person stood beside or behind the robot (docs/planning.md)\n",
                       c.look_where_people_stood ? "true" : "false");
  }
  for (const Section& s : sections()) {
    if (!want(s.name)) continue;
    out += fmt::format("\n{}:   # {}\n", s.name, s.help);
    for (const NumberKey& k : s.numbers) {
      out += fmt::format("  {}: {}   # {}\n", k.key,
                         k.to_internal == 1 ? fmt::format("{:.9g}", k.ref(c)) : fmt::format("{:.6g}", k.ref(c) / k.to_internal), k.help);
    }
    for (const auto& [k, ref] : s.integers) out += fmt::format("  {}: {}\n", k, ref(c));
    for (const auto& [k, ref] : s.flags) out += fmt::format("  {}: {}\n", k, ref(c) ? "true" : "false");
  }
  if (want("robot")) {
    const auto quoted = [](const std::string& t) { return YAML::Dump(YAML::Node(t)); };
    out += "\nrobot:   # a real robot's devices (run --robot serial); --robot serial:PATH, --camera, --calib override\n";
    out += fmt::format("  port: {}   # the board's serial port (docs/protocol.md)\n", quoted(c.robot.port));
    out += fmt::format("  baud: {}\n", c.robot.baud);
    out += fmt::format("  camera: {}   # the stereo source (docs/cameras.md)\n", quoted(c.robot.camera));
    out += fmt::format("  calib: {}   # its calibration (stereonav calibrate), or a KITTI calib.txt\n", quoted(c.robot.calib));
  }
  return out;
}

std::string withOdometry(std::string_view text, const std::string& source, const positioning::OdometryGeometry& odometry) {
  parseRobotConfig(text, source, {});  // every check of a config, before anything is rewritten
  YAML::Node root = io::YamlReader("config", source).load(text);
  if (!root || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  YAML::Node odo = root["odometry"];
  odo["wheel_base_m"] = fmt::format("{:.9g}", odometry.wheel_base_m);
  odo["left_wheel_radius_m"] = fmt::format("{:.9g}", odometry.left_wheel_radius_m);
  odo["right_wheel_radius_m"] = fmt::format("{:.9g}", odometry.right_wheel_radius_m);
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

}  // namespace stereonav::config
