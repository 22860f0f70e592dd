#include "stereonav/log/robot_messages.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "stereonav/core/error.hpp"

namespace stereonav::log {

using nlohmann::json;

const char* const kSensorFrameSchema = R"({"title": "stereonav.SensorFrame", "type": "object", "properties": {
  "time_s": {"type": "number"}, "dt_s": {"type": "number", "description": "the time the stack let pass"},
  "want_stereo": {"type": "boolean"},
  "encoders": {"type": "object", "properties": {"time_s": {"type": "number"},
    "left_ticks": {"type": "integer"}, "right_ticks": {"type": "integer"}}},
  "compass": {"type": ["object", "null"], "properties": {"time_s": {"type": "number"}, "yaw_rad": {"type": "number"},
    "pitch_rad": {"type": "number"}, "roll_rad": {"type": "number"}, "field_body": {"type": "array", "items": {"type": "number"}}}},
  "pan_rad": {"type": "number"}, "tilt_rad": {"type": "number"}, "bumper": {"type": "boolean"},
  "stereo": {"type": ["object", "null"], "properties": {"time_s": {"type": "number"}, "width_px": {"type": "integer"},
    "height_px": {"type": "integer"}, "focal_px": {"type": "number"}, "cx_px": {"type": "number"}, "cy_px": {"type": "number"},
    "baseline_m": {"type": "number"}, "doffs_px": {"type": "number"}}}}})";

const char* const kMotorCommandSchema = R"({"title": "stereonav.MotorCommand", "type": "object", "properties": {
  "time_s": {"type": "number"}, "v_mps": {"type": "number"}, "omega_radps": {"type": "number"},
  "pan_target_rad": {"type": "number"}, "tilt_target_rad": {"type": "number"}}})";

const char* const kCycleSchema = R"({"title": "stereonav.Cycle", "type": "object", "properties": {
  "time_s": {"type": "number"}, "layer": {"type": "string"},
  "estimated": {"type": "object", "properties": {"x_m": {"type": "number"}, "y_m": {"type": "number"}, "z_m": {"type": "number"},
    "yaw_rad": {"type": "number"}, "pitch_rad": {"type": "number"}, "roll_rad": {"type": "number"}}},
  "goal": {"type": "array", "items": {"type": "number"}}, "has_goal": {"type": "boolean"},
  "goals_reached": {"type": "integer"}, "compass_used": {"type": "integer"}, "compass_rejected": {"type": "integer"},
  "visual_used": {"type": "integer"}, "visual_rejected": {"type": "integer"}}})";

const char* const kPlanSchema = R"({"title": "stereonav.Plan", "type": "object", "properties": {
  "time_s": {"type": "number"}, "status": {"type": "string"}, "chosen": {"type": "integer"},
  "v_mps": {"type": "number"}, "omega_radps": {"type": "number"}, "direct_path_clear": {"type": "boolean"},
  "goal_level": {"type": "array", "items": {"type": "number"}},
  "arcs": {"type": "array", "items": {"type": "object", "properties": {"feasible": {"type": "boolean"},
    "reason": {"type": "string"}, "failed_at_m": {"type": "number"}}}}}})";

const char* const kGoalSchema = R"({"title": "stereonav.Goal", "type": "object", "properties": {
  "time_s": {"type": "number"}, "x_m": {"type": "number"}, "y_m": {"type": "number"}}})";

namespace {

json pose(const Pose3& p) {
  return {{"x_m", p.x_m},          {"y_m", p.y_m}, {"z_m", p.z_m}, {"yaw_rad", p.yaw_rad}, {"pitch_rad", p.pitch_rad},
          {"roll_rad", p.roll_rad}};
}

/// A parsed message and where it came from, for errors that name both.
class Fields {
 public:
  Fields(std::string_view text, const std::string& where) : where_(where) {
    j_ = json::parse(text, nullptr, false);
    if (j_.is_discarded() || !j_.is_object()) throw Error(fmt::format("{}: not a JSON object", where_));
  }
  const json& root() const { return j_; }
  double number(const json& j, const char* key) const {
    if (!j.is_object() || !j.contains(key) || !j[key].is_number())
      throw Error(fmt::format("{}: '{}' missing or not a number", where_, key));
    return j[key].get<double>();
  }
  std::uint32_t ticks(const json& j, const char* key) const {
    if (!j.is_object() || !j.contains(key) || !j[key].is_number_unsigned() ||
        j[key].get<std::uint64_t>() > 0xFFFFFFFFu) {
      throw Error(fmt::format("{}: '{}' missing or not a 32-bit counter", where_, key));
    }
    return j[key].get<std::uint32_t>();
  }
  bool flag(const json& j, const char* key) const {
    if (!j.contains(key) || !j[key].is_boolean())
      throw Error(fmt::format("{}: '{}' missing or not true/false", where_, key));
    return j[key].get<bool>();
  }
  Pose3 pose(const json& j) const {
    return Pose3{number(j, "x_m"),     number(j, "y_m"),       number(j, "z_m"),
                 number(j, "yaw_rad"), number(j, "pitch_rad"), number(j, "roll_rad")};
  }

 private:
  json j_;
  const std::string& where_;
};

}  // namespace

std::string sensorFrameJson(const SensorFrame& f, double dt_s, bool want_stereo) {
  json j{
      {"time_s", f.time_s},
      {"dt_s", dt_s},
      {"want_stereo", want_stereo},
      {"encoders",
       {{"time_s", f.encoders.time_s}, {"left_ticks", f.encoders.left_ticks}, {"right_ticks", f.encoders.right_ticks}}},
      {"compass", nullptr},
      {"pan_rad", f.pan_rad},
      {"tilt_rad", f.tilt_rad},
      {"bumper", f.bumper},
      {"stereo", nullptr}};
  if (f.compass) {
    const CompassReading& c = *f.compass;
    j["compass"] = {{"time_s", c.time_s},
                    {"yaw_rad", c.yaw_rad},
                    {"pitch_rad", c.pitch_rad},
                    {"roll_rad", c.roll_rad},
                    {"field_body", {c.field_body.x(), c.field_body.y(), c.field_body.z()}}};
  }
  if (f.stereo) {
    const RectifiedGeometry& g = f.stereo->geometry;
    j["stereo"] = {{"time_s", f.stereo->time_s}, {"width_px", g.width_px}, {"height_px", g.height_px},
                   {"focal_px", g.focal_px},     {"cx_px", g.cx_px},       {"cy_px", g.cy_px},
                   {"baseline_m", g.baseline_m}, {"doffs_px", g.doffs_px}};
  }
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

SensorRecord parseSensorFrame(std::string_view text, const std::string& where) {
  const Fields f(text, where);
  const json& j = f.root();
  SensorRecord r;
  r.dt_s = f.number(j, "dt_s");
  r.want_stereo = f.flag(j, "want_stereo");
  r.frame.time_s = f.number(j, "time_s");
  if (!j.contains("encoders")) throw Error(fmt::format("{}: 'encoders' missing", where));
  const json& e = j["encoders"];
  r.frame.encoders = EncoderReading{f.number(e, "time_s"), f.ticks(e, "left_ticks"), f.ticks(e, "right_ticks")};
  if (j.contains("compass") && !j["compass"].is_null()) {
    const json& c = j["compass"];
    CompassReading reading{f.number(c, "time_s"), f.number(c, "yaw_rad"), f.number(c, "pitch_rad"),
                           f.number(c, "roll_rad"), Eigen::Vector3d::Zero()};
    if (!c.contains("field_body") || !c["field_body"].is_array() || c["field_body"].size() != 3) {
      throw Error(fmt::format("{}: compass 'field_body' must be 3 numbers", where));
    }
    for (int i = 0; i < 3; ++i) {
      if (!c["field_body"][i].is_number())
        throw Error(fmt::format("{}: compass 'field_body' must be 3 numbers", where));
      reading.field_body[i] = c["field_body"][i].get<double>();
    }
    r.frame.compass = reading;
  }
  r.frame.pan_rad = f.number(j, "pan_rad");
  r.frame.tilt_rad = f.number(j, "tilt_rad");
  r.frame.bumper = f.flag(j, "bumper");
  if (j.contains("stereo") && !j["stereo"].is_null()) {
    const json& s = j["stereo"];
    StereoFrame stereo;
    stereo.time_s = f.number(s, "time_s");
    RectifiedGeometry& g = stereo.geometry;
    g.width_px = static_cast<int>(f.number(s, "width_px"));
    g.height_px = static_cast<int>(f.number(s, "height_px"));
    g.focal_px = f.number(s, "focal_px");
    g.cx_px = f.number(s, "cx_px");
    g.cy_px = f.number(s, "cy_px");
    g.baseline_m = f.number(s, "baseline_m");
    g.doffs_px = f.number(s, "doffs_px");
    if (g.width_px <= 0 || g.height_px <= 0 || g.width_px > 8192 || g.height_px > 8192) {
      throw Error(fmt::format("{}: stereo size {}x{} is not an image size (1..8192)", where, g.width_px, g.height_px));
    }
    r.frame.stereo = std::move(stereo);
  }
  return r;
}

std::string motorCommandJson(double time_s, const MotorCommand& c) {
  return json{{"time_s", time_s},
              {"v_mps", c.v_mps},
              {"omega_radps", c.omega_radps},
              {"pan_target_rad", c.pan_target_rad},
              {"tilt_target_rad", c.tilt_target_rad}}
      .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::pair<double, MotorCommand> parseMotorCommand(std::string_view text, const std::string& where) {
  const Fields f(text, where);
  const json& j = f.root();
  return {f.number(j, "time_s"), MotorCommand{f.number(j, "v_mps"), f.number(j, "omega_radps"),
                                              f.number(j, "pan_target_rad"), f.number(j, "tilt_target_rad")}};
}

std::string goalJson(const behavior::GoalRecord& g) {
  return json{{"time_s", g.time_s}, {"x_m", g.goal_m.x()}, {"y_m", g.goal_m.y()}}.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::pair<double, Eigen::Vector2d> parseGoal(std::string_view text, const std::string& where) {
  const Fields f(text, where);
  const json& j = f.root();
  return {f.number(j, "time_s"), Eigen::Vector2d(f.number(j, "x_m"), f.number(j, "y_m"))};
}

std::string cycleJson(const behavior::CycleRecord& c) {
  return json{{"time_s", c.time_s},
              {"layer", c.layer},
              {"estimated", pose(c.estimated)},
              {"goal", {c.goal_m.x(), c.goal_m.y()}},
              {"has_goal", c.has_goal},
              {"goals_reached", c.goals_reached},
              {"compass_used", c.positioning.compass_used},
              {"compass_rejected", c.positioning.compass_rejected},
              {"visual_used", c.positioning.visual_used},
              {"visual_rejected", c.positioning.visual_rejected}}
      .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::pair<double, Pose3> parseCycle(std::string_view text, const std::string& where) {
  const Fields f(text, where);
  const json& j = f.root();
  if (!j.contains("estimated")) throw Error(fmt::format("{}: 'estimated' missing", where));
  return {f.number(j, "time_s"), f.pose(j["estimated"])};
}

std::string planJson(const behavior::PlanRecord& p) {
  json arcs = json::array();
  for (const planning::ArcVerdict& v : p.plan->verdicts) {
    arcs.push_back({{"feasible", v.feasible},
                    {"reason", std::string(planning::toString(v.reason))},
                    {"failed_at_m", v.failed_at_m}});
  }
  return json{{"time_s", p.time_s},
              {"status", std::string(planning::toString(p.plan->status))},
              {"chosen", p.plan->chosen},
              {"v_mps", p.plan->v_mps},
              {"omega_radps", p.plan->omega_radps},
              {"direct_path_clear", p.direct_path_clear},
              {"goal_level", {p.goal_level.x(), p.goal_level.y()}},
              {"arcs", arcs}}
      .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace stereonav::log
