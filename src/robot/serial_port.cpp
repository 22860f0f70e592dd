#include "stereonav/robot/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/file.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"

namespace stereonav::robot {
namespace {

speed_t termiosSpeed(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 2000000:
      return B2000000;
    default:
      return B0;
  }
}

}  // namespace

SerialSpec parseSerialSpec(const std::string& text) {
  const std::string prefix = "serial:";
  if (!text.starts_with(prefix) || text.size() == prefix.size()) {
    throw Error(fmt::format("--robot '{}': write serial:PATH[@BAUD], e.g. serial:/dev/ttyUSB0@115200 (or sim)", text));
  }
  SerialSpec s;
  s.path = text.substr(prefix.size());
  if (const std::size_t at = s.path.rfind('@'); at != std::string::npos) {
    const std::string baud = s.path.substr(at + 1);
    s.path = s.path.substr(0, at);
    std::size_t used = 0;
    try {
      s.baud = std::stoi(baud, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != baud.size() || termiosSpeed(s.baud) == B0) {
      throw Error(
          fmt::format("--robot '{}': the baud rate '{}' is not one of 9600, 19200, 38400, 57600, 115200, "
                      "230400, 460800, 921600, 1000000, 2000000",
                      text, baud));
    }
  }
  if (s.path.empty()) throw Error(fmt::format("--robot '{}': the port's path is missing (serial:/dev/ttyUSB0)", text));
  return s;
}

SerialPort::SerialPort(const std::string& path, int baud) : path_(path) {
  const speed_t speed = termiosSpeed(baud);
  if (speed == B0)
    throw Error(fmt::format("serial port {}: {} baud is not a rate termios has (115200 is usual)", path, baud));
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    const int e = errno;
    if (e == ENOENT) {
      throw Error(
          fmt::format("serial port {}: no such device (is the board plugged in? ls /dev/ttyUSB* /dev/ttyACM*)", path));
    }
    if (e == EACCES) {
      throw Error(fmt::format("serial port {}: permission denied (add yourself to the dialout group)", path));
    }
    throw Error(fmt::format("serial port {}: cannot open it: {}", path, std::strerror(e)));
  }
  const auto fail = [&](const std::string& why) {
    ::close(fd_);
    fd_ = -1;
    throw Error(fmt::format("serial port {}: {}", path, why));
  };
  if (!::isatty(fd_)) fail("not a serial device (a terminal is needed: /dev/ttyUSB0, /dev/ttyACM0, a /dev/pts/N)");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) fail("in use by another program (close it, or check: fuser " + path + ")");
  termios tio{};
  if (::tcgetattr(fd_, &tio) != 0) fail(std::string("cannot read its settings: ") + std::strerror(errno));
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd_, TCSANOW, &tio) != 0) fail(std::string("cannot set raw 8N1: ") + std::strerror(errno));
  ::tcflush(fd_, TCIOFLUSH);  // what a board sent before we listened
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) ::close(fd_);
}

std::size_t SerialPort::read(char* out, std::size_t capacity, std::chrono::milliseconds timeout) {
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, static_cast<int>(std::max<long long>(0, timeout.count())));
  if (ready < 0) {
    if (errno == EINTR) return 0;
    throw Error(fmt::format("serial port {}: {}", path_, std::strerror(errno)));
  }
  if (ready == 0) return 0;
  if ((p.revents & (POLLERR | POLLNVAL)) != 0 || ((p.revents & POLLHUP) != 0 && (p.revents & POLLIN) == 0)) {
    throw Error(fmt::format("serial port {}: the device went away (unplugged?)", path_));
  }
  const ssize_t n = ::read(fd_, out, capacity);
  if (n < 0) {
    if (errno == EAGAIN || errno == EINTR) return 0;
    throw Error(fmt::format("serial port {}: the device went away (unplugged?): {}", path_, std::strerror(errno)));
  }
  return static_cast<std::size_t>(n);
}

void SerialPort::write(std::string_view bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EINTR) {
      throw Error(fmt::format("serial port {}: the device went away (unplugged?): {}", path_, std::strerror(errno)));
    }
    pollfd p{fd_, POLLOUT, 0};
    if (::poll(&p, 1, 100) <= 0)
      throw Error(fmt::format("serial port {}: the line stays full (is the board reading?)", path_));
  }
}

}  // namespace stereonav::robot
