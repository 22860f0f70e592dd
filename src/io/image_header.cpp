#include "image_header.hpp"

#include <cctype>

namespace stereonav::io::detail {
namespace {

constexpr std::uint64_t kNumberLimit = 1'000'000'000;  // larger than any side; keeps products in 64 bits

/// PNM: "P1".."P6", then width, height and (but for P1, P4) the largest sample, as decimal numbers
/// between whitespace and '#' comments (netpbm's format, which OpenCV's decoder reads the same way).
std::optional<ImageHeader> readPnm(std::string_view b) {
  const char kind = b[1];
  std::size_t i = 2;
  const auto number = [&]() -> std::optional<std::uint64_t> {
    while (i < b.size() && (std::isspace(static_cast<unsigned char>(b[i])) || b[i] == '#')) {
      if (b[i] == '#')
        while (i < b.size() && b[i] != '\n' && b[i] != '\r') ++i;
      else
        ++i;
    }
    if (i >= b.size() || !std::isdigit(static_cast<unsigned char>(b[i]))) return std::nullopt;
    std::uint64_t v = 0;
    while (i < b.size() && std::isdigit(static_cast<unsigned char>(b[i]))) {
      v = v * 10 + static_cast<std::uint64_t>(b[i++] - '0');
      if (v > kNumberLimit) return kNumberLimit;
    }
    return v;
  };
  const std::optional<std::uint64_t> w = number(), h = number();
  if (!w || !h) return std::nullopt;
  const std::optional<std::uint64_t> max_sample = kind == '1' || kind == '4' ? std::optional<std::uint64_t>(1) : number();
  const std::uint64_t channels = kind == '3' || kind == '6' ? 3 : 1;
  const std::uint64_t sample_bytes = max_sample && *max_sample > 255 ? 2 : 1;
  ImageHeader header{.width_px = *w, .height_px = *h, .min_file_bytes = 0, .format = "PNM"};
  const std::uint64_t samples = *w * *h * channels;
  header.min_file_bytes = kind == '4' ? (*w + 7) / 8 * *h : kind >= '4' ? samples * sample_bytes : samples;
  return header;
}

std::uint64_t bigEndian(std::string_view b, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int k = 0; k < bytes; ++k) v = v << 8 | static_cast<unsigned char>(b[at + static_cast<std::size_t>(k)]);
  return v;
}

/// PNG: the signature, then the IHDR chunk's width and height (big-endian).
std::optional<ImageHeader> readPng(std::string_view b) {
  if (b.size() < 24 || b.substr(12, 4) != "IHDR") return std::nullopt;
  return ImageHeader{.width_px = bigEndian(b, 16, 4), .height_px = bigEndian(b, 20, 4), .min_file_bytes = 0, .format = "PNG"};
}

/// Every 0xFF 0xDA pair: entropy-coded data stuffs each 0xFF with 0x00, so this bounds the scans a
/// decoder can find from above.
std::uint64_t countScanMarkers(std::string_view b) {
  std::uint64_t scans = 0;
  for (std::size_t at = b.find('\xff'); at != std::string_view::npos && at + 1 < b.size(); at = b.find('\xff', at + 1)) {
    if (static_cast<unsigned char>(b[at + 1]) == 0xda) ++scans;
  }
  return scans;
}

/// JPEG: the segments after SOI, up to the first start of frame (SOF0-SOF15 but DHT, JPG and DAC),
/// whose height and width follow its length and precision.
std::optional<ImageHeader> readJpeg(std::string_view b) {
  std::size_t i = 2;
  while (i + 4 <= b.size()) {
    if (static_cast<unsigned char>(b[i]) != 0xff) return std::nullopt;
    const auto marker = static_cast<unsigned char>(b[i + 1]);
    if (marker == 0xff) {  // fill bytes
      ++i;
      continue;
    }
    const std::uint64_t length = bigEndian(b, i + 2, 2);
    const bool sof = marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc;
    if (sof) {
      if (i + 9 > b.size()) return std::nullopt;
      return ImageHeader{.width_px = bigEndian(b, i + 7, 2), .height_px = bigEndian(b, i + 5, 2), .min_file_bytes = 0,
                         .scans = countScanMarkers(b.substr(i)), .format = "JPEG"};
    }
    if (marker == 0xda || marker == 0xd9 || length < 2) return std::nullopt;  // scan data or the end before a frame
    i += 2 + length;
  }
  return std::nullopt;
}

}  // namespace

std::optional<ImageHeader> readImageHeader(std::string_view bytes) {
  // Each test is the signature by which OpenCV's imdecode picks that decoder: a file that passes ours
  // but not OpenCV's goes to whichever decoder claims it next, unchecked (found by fuzz_image: "P3#"
  // with "DICM" at byte 128 went to GDCM's DICOM reader, which hung). PNM: 'P', '1'-'6', whitespace.
  if (bytes.size() >= 3 && bytes[0] == 'P' && bytes[1] >= '1' && bytes[1] <= '6' &&
      std::isspace(static_cast<unsigned char>(bytes[2]))) {
    return readPnm(bytes);
  }
  if (bytes.size() >= 8 && bytes.substr(0, 8) == std::string_view("\x89PNG\r\n\x1a\n", 8)) return readPng(bytes);
  if (bytes.size() >= 4 && static_cast<unsigned char>(bytes[0]) == 0xff && static_cast<unsigned char>(bytes[1]) == 0xd8) {
    return readJpeg(bytes);
  }
  return std::nullopt;
}

}  // namespace stereonav::io::detail
