#pragma once
// Image files through OpenCV's imgcodecs: PNG, PPM/PGM, JPEG (8-bit grey or colour) in;
// PNG out (atomically). Conversion between stereonav::Image and cv::Mat lives here only.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include <opencv2/core/mat.hpp>

#include "stereonav/core/image.hpp"

namespace stereonav::io {

/// Reads an 8-bit grey or colour image and converts it to grey. Throws Error naming the file.
ImageU8 readGreyImage(const std::filesystem::path& path);
/// Reads an 8-bit image as RGB (grey is replicated). Throws Error naming the file.
ImageRgb8 readColourImage(const std::filesystem::path& path);

void writePng(const std::filesystem::path& path, const ImageU8& image);
void writePng(const std::filesystem::path& path, const ImageRgb8& image);
/// Writes any cv::Mat that PNG supports (8-bit 1/3 channel BGR), atomically.
void writePng(const std::filesystem::path& path, const cv::Mat& image);
/// The PNG file's bytes of an 8-bit grey or BGR image (for io::StagedFiles); `path` names it in errors.
std::string encodePng(const cv::Mat& image, const std::filesystem::path& path);

/// The largest image stereonav reads (a 4K camera's frame is 8.3 megapixels) and the largest file.
inline constexpr std::uint64_t kMaxImagePixels = 64'000'000;
inline constexpr std::uintmax_t kMaxImageFileBytes = std::uintmax_t{512} << 20;
/// A JPEG's scans times its pixels, the passes a decoder makes over the image: a 64-megapixel
/// progressive JPEG of 15 scans (libjpeg writes 10 for colour, 6 for grey), or 8 megapixels of 125.
inline constexpr std::uint64_t kMaxJpegPixelScans = 1'000'000'000;

/// cv::imdecode of a PNG, PNM or JPEG file, its declared size checked before a decoder allocates
/// (at most kMaxImagePixels; a PNM's samples must fit in the file; a JPEG's scans are bounded by
/// kMaxJpegPixelScans: found by fuzz_image and its bomb probe), other
/// formats refused, and OpenCV's exceptions as one Error naming the file; an empty Mat when the
/// decoder cannot decode it.
cv::Mat imreadChecked(const std::filesystem::path& path, int flags);
/// The same checks and decode for bytes in memory (e.g. a log's image message); `what` names them in
/// errors ("cannot read <what>: ...").
cv::Mat decodeChecked(std::string_view bytes, int flags, const std::string& what);

/// Views and copies between stereonav images and cv::Mat (no ownership tricks: copies).
cv::Mat toMat(const ImageU8& image);
cv::Mat toMatBgr(const ImageRgb8& image);
ImageU8 fromMatU8(const cv::Mat& grey);
ImageRgb8 fromMatBgr(const cv::Mat& bgr);

}  // namespace stereonav::io
