#pragma once
// The size an image file declares, read from its header before any decoder allocates for it
// (found by fuzz_image: a 60-byte PGM whose header says 4033 x 233333 pixels made OpenCV allocate
// 941 MB). PNM (P1-P6), PNG (IHDR) and JPEG (the first SOF marker): the formats stereonav reads.
#include <cstdint>
#include <optional>
#include <string_view>

namespace stereonav::io::detail {

struct ImageHeader {
  std::uint64_t width_px = 0, height_px = 0;
  /// The fewest bytes a whole file of this header can have (PNM only: its samples are stored
  /// uncompressed, at least one byte each; 0 for the compressed formats).
  std::uint64_t min_file_bytes = 0;
  /// JPEG only: how many scans (SOS markers) the file holds at most. A decoder passes over the whole
  /// image once a scan, so a few kilobytes of repeated progressive scans over a large frame take
  /// minutes (a decompression bomb; found by tests/fuzz/fuzz_image's own bomb probe, see
  /// docs/fuzzing.md). 0 for the other formats.
  std::uint64_t scans = 0;
  const char* format = "";
};

/// The header of `bytes`' image, or nullopt when it is none of PNM, PNG and JPEG or too broken to
/// tell its size.
std::optional<ImageHeader> readImageHeader(std::string_view bytes);

}  // namespace stereonav::io::detail
