#include "stereonav/log/foxglove_messages.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "stereonav/core/error.hpp"
#include "stereonav/io/base64.hpp"

namespace stereonav::log {
namespace {

constexpr const char* kTimeSchema =
    R"("timestamp": {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}})";
constexpr const char* kVector3 =
    R"({"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}})";
constexpr const char* kQuaternion =
    R"({"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"}}})";

const std::string kImage = fmt::format(
    R"({{"title": "foxglove.CompressedImage", "type": "object", "properties": {{{}, "frame_id": {{"type": "string"}},
    "data": {{"type": "string", "contentEncoding": "base64"}}, "format": {{"type": "string"}}}}}})",
    kTimeSchema);
const std::string kPose = fmt::format(
    R"({{"title": "foxglove.PoseInFrame", "type": "object", "properties": {{{}, "frame_id": {{"type": "string"}},
    "pose": {{"type": "object", "properties": {{"position": {}, "orientation": {}}}}}}}}})",
    kTimeSchema, kVector3, kQuaternion);
const std::string kTransform = fmt::format(
    R"({{"title": "foxglove.FrameTransform", "type": "object", "properties": {{{}, "parent_frame_id": {{"type": "string"}},
    "child_frame_id": {{"type": "string"}}, "translation": {}, "rotation": {}}}}})",
    kTimeSchema, kVector3, kQuaternion);
const std::string kGrid = fmt::format(
    R"({{"title": "foxglove.Grid", "type": "object", "properties": {{{}, "frame_id": {{"type": "string"}},
    "pose": {{"type": "object", "properties": {{"position": {}, "orientation": {}}}}}, "column_count": {{"type": "integer"}},
    "cell_size": {{"type": "object", "properties": {{"x": {{"type": "number"}}, "y": {{"type": "number"}}}}}},
    "row_stride": {{"type": "integer"}}, "cell_stride": {{"type": "integer"}},
    "fields": {{"type": "array", "items": {{"type": "object", "properties": {{"name": {{"type": "string"}},
      "offset": {{"type": "integer"}}, "type": {{"type": "integer"}}}}}}}},
    "data": {{"type": "string", "contentEncoding": "base64"}}}}}})",
    kTimeSchema, kVector3, kQuaternion);

nlohmann::json stamp(double time_s) {
  const std::uint64_t ns = toNanoseconds(time_s);
  return {{"sec", ns / 1000000000u}, {"nsec", ns % 1000000000u}};
}

nlohmann::json quaternion(const Pose3& p) {
  // Body to world: yaw about z, then pitch about the body's y (nose down > 0), then roll about x.
  const Eigen::Quaterniond q = Eigen::AngleAxisd(p.yaw_rad, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(p.pitch_rad, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(p.roll_rad, Eigen::Vector3d::UnitX());
  return {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}};
}

nlohmann::json position(const Pose3& p) { return {{"x", p.x_m}, {"y", p.y_m}, {"z", p.z_m}}; }

}  // namespace

FoxgloveSchema compressedImageSchema() { return {"foxglove.CompressedImage", kImage}; }
FoxgloveSchema poseInFrameSchema() { return {"foxglove.PoseInFrame", kPose}; }
FoxgloveSchema frameTransformSchema() { return {"foxglove.FrameTransform", kTransform}; }
FoxgloveSchema gridSchema() { return {"foxglove.Grid", kGrid}; }

std::uint64_t toNanoseconds(double time_s) {
  return time_s > 0 ? static_cast<std::uint64_t>(std::llround(time_s * 1e9)) : 0;
}

std::string compressedImageJson(double time_s, const std::string& frame_id, const std::string& format,
                                std::span<const std::uint8_t> bytes) {
  return nlohmann::json{
      {"timestamp", stamp(time_s)}, {"frame_id", frame_id}, {"data", io::base64Encode(bytes)}, {"format", format}}
      .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::pair<std::string, std::vector<std::uint8_t>> parseCompressedImage(std::string_view text,
                                                                       const std::string& where) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("data") || !j["data"].is_string() || !j.contains("format") ||
      !j["format"].is_string()) {
    throw Error(fmt::format("{}: not a foxglove.CompressedImage (data and format strings)", where));
  }
  auto bytes = io::base64Decode(j["data"].get<std::string>());
  if (!bytes) throw Error(fmt::format("{}: the image's data is not base64", where));
  return {j["format"].get<std::string>(), std::move(*bytes)};
}

std::string poseInFrameJson(double time_s, const std::string& frame_id, const Pose3& pose) {
  return nlohmann::json{{"timestamp", stamp(time_s)},
                        {"frame_id", frame_id},
                        {"pose", {{"position", position(pose)}, {"orientation", quaternion(pose)}}}}
      .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

Pose3 parsePoseInFrame(std::string_view text, const std::string& where) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  const auto number = [&](const nlohmann::json& o, const char* key) {
    if (!o.is_object() || !o.contains(key) || !o[key].is_number()) {
      throw Error(fmt::format("{}: not a foxglove.PoseInFrame ('{}' missing or not a number)", where, key));
    }
    return o[key].get<double>();
  };
  const bool ok = !j.is_discarded() && j.is_object() && j.contains("pose") && j["pose"].is_object() &&
                  j["pose"].contains("position") && j["pose"].contains("orientation");
  if (!ok) throw Error(fmt::format("{}: not a foxglove.PoseInFrame (pose.position and pose.orientation)", where));
  const nlohmann::json& p = j["pose"]["position"];
  const nlohmann::json& q = j["pose"]["orientation"];
  const double w = number(q, "w"), x = number(q, "x"), y = number(q, "y"), z = number(q, "z");
  // The inverse of quaternion(): Rz(yaw) Ry(pitch) Rx(roll), each angle in its full range.
  return Pose3{number(p, "x"),
               number(p, "y"),
               number(p, "z"),
               std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)),
               std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0)),
               std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))};
}

std::string frameTransformJson(double time_s, const std::string& parent, const std::string& child, const Pose3& pose) {
  return nlohmann::json{{"timestamp", stamp(time_s)},
                        {"parent_frame_id", parent},
                        {"child_frame_id", child},
                        {"translation", position(pose)},
                        {"rotation", quaternion(pose)}}
      .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string gridJson(const mapping::WorldGrid& g, double time_s) {
  const mapping::WorldGridOptions& o = g.options();
  std::vector<std::uint8_t> cells(static_cast<std::size_t>(g.cols()) * static_cast<std::size_t>(g.rows()));
  for (int j = 0; j < g.rows(); ++j)
    for (int i = 0; i < g.cols(); ++i) {
      const mapping::CellClass c = g.classAt(o.x_min_m + (i + 0.5) * o.cell_m, o.y_min_m + (j + 0.5) * o.cell_m);
      cells[static_cast<std::size_t>(j) * static_cast<std::size_t>(g.cols()) + static_cast<std::size_t>(i)] =
          c == mapping::CellClass::kPassable   ? 1
          : c == mapping::CellClass::kObstacle ? 2
                                               : 0;
    }
  Pose3 origin;
  origin.x_m = o.x_min_m;
  origin.y_m = o.y_min_m;
  return nlohmann::json{{"timestamp", stamp(time_s)},
                        {"frame_id", "world"},
                        {"pose", {{"position", position(origin)}, {"orientation", quaternion(origin)}}},
                        {"column_count", g.cols()},
                        {"cell_size", {{"x", o.cell_m}, {"y", o.cell_m}}},
                        {"row_stride", g.cols()},
                        {"cell_stride", 1},
                        {"fields", {{{"name", "class"}, {"offset", 0}, {"type", 1}}}},  // 1 = UINT8
                        {"data", io::base64Encode(cells)}}
      .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace stereonav::log
