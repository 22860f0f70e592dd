#include "capture_stereo_source.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <optional>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "stereonav/core/error.hpp"
#include "stereonav/io/calibration_io.hpp"
#include "stereonav/io/image_io.hpp"
#include "stereonav/io/kitti.hpp"
#include "stereonav/stereo/rectification.hpp"

namespace stereonav::robot {
namespace {

namespace fs = std::filesystem;

enum class Layout { kTwoCaptures, kSideBySide };

std::pair<std::string, std::string> splitPair(const std::string& spec, const std::string& body, const char* example) {
  const std::size_t comma = body.find(',');
  if (comma == std::string::npos || comma == 0 || comma + 1 == body.size() ||
      body.find(',', comma + 1) != std::string::npos) {
    throw Error(fmt::format("--camera '{}': give the left and the right, comma-separated ({})", spec, example));
  }
  return {body.substr(0, comma), body.substr(comma + 1)};
}

cv::VideoCapture openCapture(const std::string& spec, const std::string& what, int api, const char* hint) {
  cv::VideoCapture cap;
  try {
    cap.open(what, api);
  } catch (const cv::Exception& e) {
    throw Error(fmt::format("--camera '{}': cannot open {}: {}", spec, what, e.what()));
  }
  if (!cap.isOpened()) throw Error(fmt::format("--camera '{}': cannot open {} ({})", spec, what, hint));
  return cap;
}

/// The image-sequence pattern of a folder's first image (000000.png -> DIR/%06d.png), for CAP_IMAGES.
std::string sequencePattern(const std::string& spec, const fs::path& dir) {
  std::vector<fs::path> images;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (e.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".pgm" || ext == ".ppm"))
      images.push_back(e.path());
  }
  if (ec || images.empty()) {
    throw Error(
        fmt::format("--camera '{}': no images in {} (files:DIR reads DIR/left/ and DIR/right/)", spec, dir.string()));
  }
  std::sort(images.begin(), images.end());
  const std::string stem = images.front().stem().string();
  std::size_t end = stem.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(stem[end - 1]))) --end;
  std::size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(stem[begin - 1]))) --begin;
  if (begin == end) {
    throw Error(fmt::format("--camera '{}': {} is not numbered (an image sequence is NNNNNN.png, ...)", spec,
                            images.front().string()));
  }
  return (dir / fmt::format("{}%0{}d{}{}", stem.substr(0, begin), end - begin, stem.substr(end),
                            images.front().extension().string()))
      .string();
}

ImageU8 toGrey(const cv::Mat& m) {
  cv::Mat grey;
  if (m.channels() == 3) {
    cv::cvtColor(m, grey, cv::COLOR_BGR2GRAY);
  } else if (m.channels() == 4) {
    cv::cvtColor(m, grey, cv::COLOR_BGRA2GRAY);
  } else {
    grey = m;
  }
  if (grey.depth() != CV_8U) grey.convertTo(grey, CV_8U);
  return io::fromMatU8(grey);
}

class CaptureStereoSource final : public StereoSource {
 public:
  CaptureStereoSource(std::string spec, Layout layout, cv::VideoCapture left, cv::VideoCapture right,
                      const StereoSourceOptions& options, const fs::path& default_calib)
      : spec_(std::move(spec)), layout_(layout), left_(std::move(left)), right_(std::move(right)), options_(options) {
    std::optional<std::pair<ImageU8, ImageU8>> first = read();
    if (!first) throw Error(fmt::format("--camera '{}': opened, but it gives no frame", spec_));
    const int w = first->first.width(), h = first->first.height();
    if (first->second.width() != w || first->second.height() != h) {
      throw Error(fmt::format("--camera '{}': the left camera gives {}x{}, the right {}x{}: a pair must match", spec_,
                              w, h, first->second.width(), first->second.height()));
    }
    fs::path calib = options_.calib.empty() ? default_calib : fs::path(options_.calib);
    if (calib.empty() || !fs::exists(calib)) {
      throw Error(
          fmt::format("--camera '{}': give --calib: the calibration `stereonav calibrate` writes (raw cameras), "
                      "or a KITTI calib.txt (rectified images){}",
                      spec_, options_.calib.empty() ? "" : fmt::format("; {} does not exist", calib.string())));
    }
    if (calib.extension() == ".txt") {
      geometry_ = io::readKittiCalibration(calib, w, h);
    } else {
      try {
        rectifier_.emplace(io::readStereoCalibration(calib), w, h);
      } catch (const Error& e) {
        throw Error(fmt::format("--calib {}: {}", calib.string(), e.what()));
      }
      geometry_ = rectifier_->geometry();
    }
    first_ = make(std::move(*first));
  }

  std::optional<StereoFrame> grab(std::uint32_t) override {
    if (first_) {
      std::optional<StereoFrame> f = std::move(first_);
      first_.reset();
      ++counters_.pairs;
      return f;
    }
    std::optional<std::pair<ImageU8, ImageU8>> raw = read();
    if (!raw) return std::nullopt;  // counted in read()
    if (raw->first.width() != geometry_.width_px || raw->first.height() != geometry_.height_px ||
        raw->second.width() != geometry_.width_px || raw->second.height() != geometry_.height_px) {
      ++counters_.failed;  // the device changed its mode under us
      return std::nullopt;
    }
    ++counters_.pairs;
    return make(std::move(*raw));
  }
  const StereoSourceCounters& counters() const override { return counters_; }
  std::string describe() const override { return spec_; }

 private:
  /// The next raw pair, grey; empty (counted) at the end of a file, a device gone, or a pair whose
  /// two frames are further apart than max_skew_s.
  std::optional<std::pair<ImageU8, ImageU8>> read() {
    cv::Mat l, r;
    if (atEnd(left_) || (layout_ == Layout::kTwoCaptures && atEnd(right_))) {  // a file's end, without a read past it
      ++counters_.failed;
      return std::nullopt;
    }
    if (layout_ == Layout::kTwoCaptures) {
      // Both grabbed before either is decoded: the two exposures as close as the devices allow.
      if (!left_.grab() || !right_.grab()) {
        ++counters_.failed;
        return std::nullopt;
      }
      const double skew_ms = std::abs(left_.get(cv::CAP_PROP_POS_MSEC) - right_.get(cv::CAP_PROP_POS_MSEC));
      if (std::isfinite(skew_ms) && skew_ms > options_.max_skew_s * 1000.0) {
        ++counters_.dropped;
        return std::nullopt;
      }
      if (!left_.retrieve(l) || !right_.retrieve(r) || l.empty() || r.empty()) {
        ++counters_.failed;
        return std::nullopt;
      }
    } else {
      cv::Mat both;
      if (!left_.read(both) || both.empty() || both.cols % 2 != 0) {
        ++counters_.failed;
        return std::nullopt;
      }
      l = both.colRange(0, both.cols / 2).clone();
      r = both.colRange(both.cols / 2, both.cols).clone();
    }
    return std::make_pair(toGrey(l), toGrey(r));
  }

  /// A file or sequence whose frames are all read (a device has no frame count).
  static bool atEnd(const cv::VideoCapture& c) {
    const double count = c.get(cv::CAP_PROP_FRAME_COUNT);
    return count > 0 && c.get(cv::CAP_PROP_POS_FRAMES) >= count;
  }

  StereoFrame make(std::pair<ImageU8, ImageU8> raw) const {
    StereoFrame f;
    if (rectifier_) {
      std::tie(f.left, f.right) = rectifier_->rectify(raw.first, raw.second);
    } else {
      f.left = std::move(raw.first);
      f.right = std::move(raw.second);
    }
    f.geometry = geometry_;
    return f;
  }

  std::string spec_;
  Layout layout_;
  cv::VideoCapture left_, right_;
  StereoSourceOptions options_;
  std::optional<stereo::Rectifier> rectifier_;
  RectifiedGeometry geometry_;
  std::optional<StereoFrame> first_;
  StereoSourceCounters counters_;
};

}  // namespace

std::unique_ptr<StereoSource> openCaptureSource(const std::string& spec, const StereoSourceOptions& options) {
  const std::size_t colon = spec.find(':');
  const std::string kind = colon == std::string::npos ? "" : spec.substr(0, colon);
  const std::string body = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (body.empty()) {
    throw Error(
        fmt::format("--camera '{}': write v4l2:/dev/video0,/dev/video1, sbs:/dev/video0, video:L.avi,R.avi, "
                    "files:DIR or sim:SOCKET",
                    spec));
  }
  if (kind == "v4l2") {
    const auto [l, r] = splitPair(spec, body, "v4l2:/dev/video0,/dev/video1");
    constexpr const char* hint = "is it plugged in? v4l2-ctl --list-devices";
    cv::VideoCapture left = openCapture(spec, l, cv::CAP_V4L2, hint);  // the left first: the error names it
    return std::make_unique<CaptureStereoSource>(spec, Layout::kTwoCaptures, std::move(left),
                                                 openCapture(spec, r, cv::CAP_V4L2, hint), options, fs::path());
  }
  if (kind == "sbs") {
    return std::make_unique<CaptureStereoSource>(spec, Layout::kSideBySide,
                                                 openCapture(spec, body, cv::CAP_ANY, "a device or a video file"),
                                                 cv::VideoCapture(), options, fs::path());
  }
  if (kind == "video") {
    const auto [l, r] = splitPair(spec, body, "video:left.avi,right.avi");
    constexpr const char* hint = "a video file OpenCV's FFmpeg reads";
    cv::VideoCapture left = openCapture(spec, l, cv::CAP_FFMPEG, hint);
    return std::make_unique<CaptureStereoSource>(spec, Layout::kTwoCaptures, std::move(left),
                                                 openCapture(spec, r, cv::CAP_FFMPEG, hint), options, fs::path());
  }
  if (kind == "files") {
    std::string l, r;
    fs::path calib;
    if (body.find(',') != std::string::npos) {
      std::tie(l, r) = splitPair(spec, body, "files:img/left%02d.png,img/right%02d.png");
    } else {
      const fs::path dir(body);
      if (!fs::is_directory(dir)) throw Error(fmt::format("--camera '{}': {} is not a directory", spec, body));
      l = sequencePattern(spec, dir / "left");
      r = sequencePattern(spec, dir / "right");
      calib = dir / "calib.txt";
    }
    constexpr const char* hint = "an image sequence: a printf pattern such as left%02d.png";
    cv::VideoCapture left = openCapture(spec, l, cv::CAP_IMAGES, hint);
    return std::make_unique<CaptureStereoSource>(spec, Layout::kTwoCaptures, std::move(left),
                                                 openCapture(spec, r, cv::CAP_IMAGES, hint), options, calib);
  }
  throw Error(fmt::format("--camera '{}': the source must be v4l2:, sbs:, video:, files: or sim:", spec));
}

}  // namespace stereonav::robot
