#include "stereonav/robot/stereo_source.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>

#include <fmt/format.h>

#include "capture_stereo_source.hpp"
#include "stereonav/core/error.hpp"
#include "stereonav/core/validate.hpp"

namespace stereonav::robot {
namespace {

constexpr char kMagic[4] = {'S', 'N', 'C', 'F'};
constexpr std::uint32_t kFrameVersion = 1;
constexpr std::size_t kHeaderBytes = 64;

template <class T>
void put(std::string& out, T value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof value);  // little-endian hosts (x86-64, ARM)
}
template <class T>
T get(const char* at) {
  T value;
  std::memcpy(&value, at, sizeof value);
  return value;
}

/// The emulator's pairs over a Unix socket: ask with one byte `F`, read one frame.
class SimCameraSource final : public StereoSource {
 public:
  explicit SimCameraSource(std::string path) : path_(std::move(path)) {
    sockaddr_un addr{};
    if (path_.size() >= sizeof addr.sun_path)
      throw Error(fmt::format("--camera sim:{}: the socket path is too long", path_));
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw Error(fmt::format("--camera sim:{}: no socket: {}", path_, std::strerror(errno)));
    addr.sun_family = AF_UNIX;
    std::memcpy(addr.sun_path, path_.c_str(), path_.size());
    if (::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      const int e = errno;
      ::close(fd_);
      throw Error(
          fmt::format("--camera sim:{}: nobody serves it ({}): start `stereonav sim board` first and give the "
                      "camera socket it prints",
                      path_, std::strerror(e)));
    }
    timeval tv{1, 0};  // an emulator that stops reading does not hold the host
    ::setsockopt(fd_, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  }
  ~SimCameraSource() override { ::close(fd_); }
  SimCameraSource(const SimCameraSource&) = delete;
  SimCameraSource& operator=(const SimCameraSource&) = delete;

  std::optional<StereoFrame> grab(std::uint32_t board_ms) override {
    if (broken_) return failure("the camera link is broken (the emulator went away, or a frame came cut short)");
    // Frames asked for before that did not come in time come first: read and drop them, or the
    // answers would stay one request behind.
    while (outstanding_ > 0) {
      bool timed_out = false;
      if (!readFrame(std::chrono::steady_clock::now() + std::chrono::seconds(1), timed_out)) {
        return failure(timed_out ? "the emulator does not answer" : "the camera link broke");
      }
      --outstanding_;
    }
    char request[5] = {'F'};
    std::memcpy(request + 1, &board_ms, 4);
    const ssize_t sent = ::send(fd_, request, sizeof request, MSG_NOSIGNAL);
    if (sent != static_cast<ssize_t>(sizeof request)) {
      if (sent < 0 && (errno == EAGAIN || errno == EWOULDBLOCK))
        return failure("the emulator does not read its camera link");
      broken_ = true;
      return failure("the emulator closed the camera link");
    }
    bool timed_out = false;
    std::optional<StereoFrame> f = readFrame(std::chrono::steady_clock::now() + std::chrono::seconds(1), timed_out);
    if (!f) {
      if (timed_out) ++outstanding_;  // it may still come
      return failure(timed_out ? "no frame within 1 s" : "the camera link broke");
    }
    ++counters_.pairs;
    return f;
  }
  const StereoSourceCounters& counters() const override { return counters_; }
  std::string describe() const override { return "sim:" + path_; }
  bool boardClock() const override { return true; }

 private:
  std::optional<StereoFrame> failure(const std::string& why) {
    ++counters_.failed;
    if (why != last_failure_) fmt::print(stderr, "camera sim:{}: {}\n", path_, why);
    last_failure_ = why;
    return std::nullopt;
  }
  /// One frame; empty on a time-out before its first byte (`timed_out`) or a broken link (broken_).
  std::optional<StereoFrame> readFrame(std::chrono::steady_clock::time_point deadline, bool& timed_out) {
    std::string header(kHeaderBytes, '\0');
    const std::size_t got = readAll(header.data(), header.size(), deadline);
    if (got < header.size()) {
      timed_out = got == 0 && !broken_;
      if (got > 0) broken_ = true;  // the rest of this header would be read as the next one
      return std::nullopt;
    }
    if (std::memcmp(header.data(), kMagic, 4) != 0 || get<std::uint32_t>(header.data() + 4) != kFrameVersion) {
      broken_ = true;
      fmt::print(stderr, "camera sim:{}: not a camera frame of version 1 (another program on the socket?)\n", path_);
      return std::nullopt;
    }
    const auto t_ms = get<std::uint32_t>(header.data() + 8);
    const auto w = get<std::uint32_t>(header.data() + 12), h = get<std::uint32_t>(header.data() + 16);
    if (w == 0 || h == 0 || w > kMaxCameraSidePx || h > kMaxCameraSidePx) {  // before any allocation
      broken_ = true;
      fmt::print(stderr, "camera sim:{}: a {}x{} frame (at most {} px a side)\n", path_, w, h, kMaxCameraSidePx);
      return std::nullopt;
    }
    StereoFrame f;
    f.time_s = t_ms * 1e-3;
    f.geometry.width_px = static_cast<int>(w);
    f.geometry.height_px = static_cast<int>(h);
    f.geometry.focal_px = get<double>(header.data() + 20);
    f.geometry.cx_px = get<double>(header.data() + 28);
    f.geometry.cy_px = get<double>(header.data() + 36);
    f.geometry.baseline_m = get<double>(header.data() + 44);
    f.geometry.doffs_px = get<double>(header.data() + 52);
    f.left = ImageU8(static_cast<int>(w), static_cast<int>(h));
    f.right = ImageU8(static_cast<int>(w), static_cast<int>(h));
    const std::size_t pixels = std::size_t{w} * h;
    const auto rest = std::max(deadline, std::chrono::steady_clock::now() + std::chrono::seconds(1));
    if (readAll(reinterpret_cast<char*>(f.left.data()), pixels, rest) < pixels ||
        readAll(reinterpret_cast<char*>(f.right.data()), pixels, rest) < pixels) {
      broken_ = true;  // the rest of this frame would be read as the next one's header
      return std::nullopt;
    }
    return f;
  }

  /// Reads up to `n` bytes by `deadline`; returns how many came (a closed link sets broken_).
  std::size_t readAll(char* out, std::size_t n, std::chrono::steady_clock::time_point deadline) {
    std::size_t done = 0;
    while (done < n) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return done;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      const ssize_t got = ::recv(fd_, out + done, n - done, 0);
      if (got == 0 || (got < 0 && errno != EINTR && errno != EAGAIN)) {
        broken_ = true;
        return done;
      }
      if (got > 0) done += static_cast<std::size_t>(got);
    }
    return done;
  }

  std::string path_;
  int fd_ = -1;
  bool broken_ = false;
  int outstanding_ = 0;  ///< frames asked for that did not come in time
  StereoSourceCounters counters_;
  std::string last_failure_;
};

}  // namespace

void StereoSourceOptions::validate() const {
  requireThat(max_skew_s > 0 && max_skew_s <= 1, "--max-skew", max_skew_s, "in (0, 1] s");
}

std::unique_ptr<StereoSource> openStereoSource(const std::string& spec, const StereoSourceOptions& options) {
  options.validate();
  if (spec.starts_with("sim:") && spec.size() > 4) return std::make_unique<SimCameraSource>(spec.substr(4));
  return openCaptureSource(spec, options);
}

std::string encodeCameraFrame(const StereoFrame& f, std::uint32_t t_ms) {
  std::string out;
  const std::size_t pixels = static_cast<std::size_t>(f.left.width()) * f.left.height();
  out.reserve(kHeaderBytes + 2 * pixels);
  out.append(kMagic, 4);
  put(out, kFrameVersion);
  put(out, t_ms);
  put(out, static_cast<std::uint32_t>(f.left.width()));
  put(out, static_cast<std::uint32_t>(f.left.height()));
  put(out, f.geometry.focal_px);
  put(out, f.geometry.cx_px);
  put(out, f.geometry.cy_px);
  put(out, f.geometry.baseline_m);
  put(out, f.geometry.doffs_px);
  out.resize(kHeaderBytes, '\0');
  out.append(reinterpret_cast<const char*>(f.left.data()), pixels);
  out.append(reinterpret_cast<const char*>(f.right.data()), pixels);
  return out;
}

}  // namespace stereonav::robot
