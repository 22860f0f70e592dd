#include "stereonav/io/image_io.hpp"

#include <optional>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "stereonav/core/error.hpp"
#include "stereonav/io/atomic_file.hpp"
#include "stereonav/io/text_file.hpp"
#include "image_header.hpp"

namespace stereonav::io {
namespace {

/// Codec libraries (libpng, libjpeg) print their own diagnostics on stderr before OpenCV returns an
/// empty image; stereonav reports the problem itself, in one line, so they are silenced meanwhile.
class SilencedStderr {
 public:
  SilencedStderr() : saved_(::dup(STDERR_FILENO)) {
    const int null_fd = ::open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null_fd >= 0) ::dup2(null_fd, STDERR_FILENO);
    if (null_fd >= 0) ::close(null_fd);
  }
  ~SilencedStderr() {
    if (saved_ >= 0) {
      ::dup2(saved_, STDERR_FILENO);
      ::close(saved_);
    }
  }
  SilencedStderr(const SilencedStderr&) = delete;
  SilencedStderr& operator=(const SilencedStderr&) = delete;

 private:
  int saved_;
};

}  // namespace

cv::Mat decodeChecked(std::string_view bytes, int flags, const std::string& what) {
  // The declared size is checked before a decoder allocates for it; formats other than these three
  // never reach OpenCV's decoders.
  const std::optional<detail::ImageHeader> header = detail::readImageHeader(bytes);
  if (!header) throw Error(fmt::format("cannot read {}: not a PNG, PPM/PGM or JPEG image", what));
  if (header->width_px * header->height_px > kMaxImagePixels) {
    throw Error(fmt::format("cannot read {}: its {} header says {}x{} pixels; stereonav reads images of at most {} megapixels",
                            what, header->format, header->width_px, header->height_px, kMaxImagePixels / 1'000'000));
  }
  if (header->scans > 1 && header->scans * header->width_px * header->height_px > kMaxJpegPixelScans) {
    throw Error(fmt::format("cannot read {}: its JPEG holds {} scans over {}x{} pixels; stereonav reads at most {} scans at "
                            "that size (a decompression bomb?)",
                            what, header->scans, header->width_px, header->height_px,
                            kMaxJpegPixelScans / (header->width_px * header->height_px)));
  }
  if (bytes.size() < header->min_file_bytes) {
    throw Error(fmt::format("cannot read {}: truncated: its {} header says {}x{} pixels, more than its {} bytes hold", what,
                            header->format, header->width_px, header->height_px, bytes.size()));
  }
  try {
    const cv::Mat encoded(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
    return cv::imdecode(encoded, flags);
  } catch (const std::exception& e) {
    throw Error(fmt::format("cannot read {}: {}", what, e.what()));
  }
}

cv::Mat imreadChecked(const std::filesystem::path& path, int flags) {
  const std::string bytes = readTextFileBounded(path, kMaxImageFileBytes, "cannot read image");
  return decodeChecked(bytes, flags, fmt::format("image '{}'", path.string()));
}

namespace {

cv::Mat readEightBit(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) {
    throw Error(fmt::format("cannot read image '{}': no such file", path.string()));
  }
  cv::Mat m;
  {
    const SilencedStderr quiet;
    m = imreadChecked(path, cv::IMREAD_UNCHANGED);
  }
  if (m.empty()) {
    throw Error(fmt::format("cannot read image '{}': not a PNG, PPM/PGM or JPEG image", path.string()));
  }
  if (m.depth() != CV_8U) {
    throw Error(fmt::format("image '{}' has {}-bit samples: stereonav reads 8-bit grey or colour images",
                            path.string(), m.depth() == CV_16U ? 16 : 32));
  }
  return m;
}

}  // namespace

cv::Mat toMat(const ImageU8& image) {
  cv::Mat m(image.height(), image.width(), CV_8UC1);
  for (int v = 0; v < image.height(); ++v) std::copy_n(image.row(v), image.width(), m.ptr<std::uint8_t>(v));
  return m;
}

cv::Mat toMatBgr(const ImageRgb8& image) {
  cv::Mat m(image.height(), image.width(), CV_8UC3);
  for (int v = 0; v < image.height(); ++v) {
    auto* dst = m.ptr<cv::Vec3b>(v);
    const Rgb8* src = image.row(v);
    for (int u = 0; u < image.width(); ++u) dst[u] = cv::Vec3b(src[u].b, src[u].g, src[u].r);
  }
  return m;
}

ImageU8 fromMatU8(const cv::Mat& grey) {
  STEREONAV_CHECK(grey.type() == CV_8UC1, "fromMatU8 needs an 8-bit single-channel Mat");
  ImageU8 out(grey.cols, grey.rows);
  for (int v = 0; v < grey.rows; ++v) std::copy_n(grey.ptr<std::uint8_t>(v), grey.cols, out.row(v));
  return out;
}

ImageRgb8 fromMatBgr(const cv::Mat& bgr) {
  STEREONAV_CHECK(bgr.type() == CV_8UC3, "fromMatBgr needs an 8-bit 3-channel Mat");
  ImageRgb8 out(bgr.cols, bgr.rows);
  for (int v = 0; v < bgr.rows; ++v) {
    const auto* src = bgr.ptr<cv::Vec3b>(v);
    Rgb8* dst = out.row(v);
    for (int u = 0; u < bgr.cols; ++u) dst[u] = Rgb8{src[u][2], src[u][1], src[u][0]};
  }
  return out;
}

ImageU8 readGreyImage(const std::filesystem::path& path) {
  cv::Mat m = readEightBit(path);
  if (m.channels() == 3) cv::cvtColor(m, m, cv::COLOR_BGR2GRAY);
  else if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2GRAY);
  return fromMatU8(m);
}

ImageRgb8 readColourImage(const std::filesystem::path& path) {
  cv::Mat m = readEightBit(path);
  if (m.channels() == 1) cv::cvtColor(m, m, cv::COLOR_GRAY2BGR);
  else if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  return fromMatBgr(m);
}

std::string encodePng(const cv::Mat& image, const std::filesystem::path& path) {
  std::vector<std::uint8_t> bytes;
  if (!cv::imencode(".png", image, bytes)) {
    throw Error(fmt::format("cannot encode '{}' as PNG", path.string()));
  }
  return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

void writePng(const std::filesystem::path& path, const cv::Mat& image) { writeFileAtomically(path, encodePng(image, path)); }

void writePng(const std::filesystem::path& path, const ImageU8& image) { writePng(path, toMat(image)); }
void writePng(const std::filesystem::path& path, const ImageRgb8& image) { writePng(path, toMatBgr(image)); }

}  // namespace stereonav::io
