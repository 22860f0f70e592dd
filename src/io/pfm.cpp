#include "stereonav/io/pfm.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"
#include "stereonav/io/atomic_file.hpp"

namespace stereonav::io {

void writePfm(const std::filesystem::path& path, const ImageF32& image) {
  static_assert(std::endian::native == std::endian::little, "PFM writer assumes a little-endian host");
  std::string bytes = fmt::format("Pf\n{} {}\n-1\n", image.width(), image.height());
  const std::size_t header = bytes.size();
  bytes.resize(header + image.size() * sizeof(float));
  char* out = bytes.data() + header;
  const float inf = std::numeric_limits<float>::infinity();
  for (int v = image.height() - 1; v >= 0; --v) {  // PFM stores the bottom row first
    const float* row = image.row(v);
    for (int u = 0; u < image.width(); ++u) {
      const float value = std::isnan(row[u]) ? inf : row[u];
      std::memcpy(out, &value, sizeof(float));
      out += sizeof(float);
    }
  }
  writeFileAtomically(path, bytes);
}

ImageF32 readPfm(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("cannot read PFM '{}': no such file or not readable", path.string()));
  std::string magic;
  long long width = 0, height = 0;
  double scale = 0.0;
  in >> magic >> width >> height >> scale;
  if (!in || (magic != "Pf" && magic != "PF")) {
    throw Error(fmt::format("'{}' is not a PFM file (expected header 'Pf W H SCALE')", path.string()));
  }
  if (magic == "PF") {
    throw Error(fmt::format("PFM '{}' has 3 channels: a disparity or depth map must be single-channel ('Pf')",
                            path.string()));
  }
  if (width <= 0 || height <= 0 || width > 100000 || height > 100000 || scale == 0.0) {
    throw Error(fmt::format("PFM '{}' has a bad header: size {}x{}, scale {}", path.string(), width, height, scale));
  }
  in.get();  // the single whitespace after the scale
  const auto count = static_cast<std::size_t>(width * height);
  // The header's size against the bytes the file has, before anything is allocated (found by
  // fuzz_pfm: a 30-byte file that declared 100000x20000 floats, 8 GB).
  std::error_code ec;
  const std::uintmax_t file_bytes = std::filesystem::file_size(path, ec);
  const std::streamoff header_bytes = in.tellg();
  if (ec || header_bytes < 0 || file_bytes < static_cast<std::uintmax_t>(header_bytes) + count * sizeof(float)) {
    throw Error(fmt::format("PFM '{}' is truncated: its header says {}x{} floats, more than the file holds",
                            path.string(), width, height));
  }
  std::vector<char> raw(count * sizeof(float));
  in.read(raw.data(), static_cast<std::streamsize>(raw.size()));
  if (in.gcount() != static_cast<std::streamsize>(raw.size())) {
    throw Error(fmt::format("PFM '{}' is truncated: expected {} floats", path.string(), count));
  }
  const bool big_endian = scale > 0.0;
  ImageF32 image(static_cast<int>(width), static_cast<int>(height));
  const char* src = raw.data();
  for (int v = image.height() - 1; v >= 0; --v) {
    float* row = image.row(v);
    for (int u = 0; u < image.width(); ++u, src += sizeof(float)) {
      std::uint32_t bits;
      std::memcpy(&bits, src, sizeof bits);
      if (big_endian) bits = __builtin_bswap32(bits);
      float value;
      std::memcpy(&value, &bits, sizeof value);
      row[u] = std::isfinite(value) ? value : std::numeric_limits<float>::quiet_NaN();
    }
  }
  return image;
}

}  // namespace stereonav::io
