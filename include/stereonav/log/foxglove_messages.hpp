#pragma once
// Foxglove's well-known message types (foxglove.CompressedImage, foxglove.PoseInFrame,
// foxglove.FrameTransform, foxglove.Grid) in their JSON encoding with JSON schemas: what the MCAP
// logs and the Foxglove WebSocket bridge both carry, so that Foxglove Studio shows either.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "stereonav/core/pose.hpp"
#include "stereonav/mapping/world_grid.hpp"

namespace stereonav::log {

struct FoxgloveSchema {
  const char* name;         ///< e.g. "foxglove.CompressedImage"
  const std::string& json;  ///< its JSON schema
};
FoxgloveSchema compressedImageSchema();
FoxgloveSchema poseInFrameSchema();
FoxgloveSchema frameTransformSchema();
FoxgloveSchema gridSchema();

/// Robot seconds as the nanoseconds of a log time (negative times clamp to 0).
std::uint64_t toNanoseconds(double time_s);

std::string compressedImageJson(double time_s, const std::string& frame_id, const std::string& format,
                                std::span<const std::uint8_t> bytes);
/// A foxglove.CompressedImage's format and bytes; throws Error naming `where` when it is not one.
std::pair<std::string, std::vector<std::uint8_t>> parseCompressedImage(std::string_view json, const std::string& where);
/// A pose's position and its yaw, pitch and roll as a quaternion.
std::string poseInFrameJson(double time_s, const std::string& frame_id, const Pose3& pose);
/// poseInFrameJson's pose back (yaw, pitch and roll from the quaternion); throws Error naming `where`.
Pose3 parsePoseInFrame(std::string_view json, const std::string& where);
std::string frameTransformJson(double time_s, const std::string& parent, const std::string& child, const Pose3& pose);
/// The world grid, one byte per cell: 0 unknown, 1 passable, 2 obstacle; rows along +y.
std::string gridJson(const mapping::WorldGrid& grid, double time_s);

}  // namespace stereonav::log
