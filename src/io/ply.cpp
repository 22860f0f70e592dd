#include "stereonav/io/ply.hpp"

#include <cstring>
#include <string>

#include <fmt/format.h>

#include "stereonav/io/atomic_file.hpp"

namespace stereonav::io {

void writePly(const std::filesystem::path& path, const CameraPointCloud& points) {
  std::string bytes = fmt::format(
      "ply\nformat binary_little_endian 1.0\ncomment stereonav point cloud, left camera frame "
      "(x right, y down, z forward), metres\nelement vertex {}\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n",
      points.size());
  constexpr std::size_t kVertexBytes = 3 * sizeof(float) + 3;
  const std::size_t header = bytes.size();
  bytes.resize(header + points.size() * kVertexBytes);
  char* out = bytes.data() + header;
  for (const CameraPoint& p : points) {
    const float xyz[3] = {p.x_m, p.y_m, p.z_m};
    std::memcpy(out, xyz, sizeof xyz);
    out[12] = static_cast<char>(p.colour.r);
    out[13] = static_cast<char>(p.colour.g);
    out[14] = static_cast<char>(p.colour.b);
    out += kVertexBytes;
  }
  writeFileAtomically(path, bytes);
}

}  // namespace stereonav::io
