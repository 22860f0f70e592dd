#pragma once
// A serial port through termios: raw 8N1 at a stated baud rate, held exclusively (a second program
// on the same port is refused), reads with a time-out. The board's link (docs/protocol.md) runs on it.
#include <chrono>
#include <string>
#include <string_view>

namespace stereonav::robot {

/// `--robot serial:PATH[@BAUD]` (e.g. serial:/dev/ttyUSB0@115200); throws Error naming --robot.
struct SerialSpec {
  std::string path;
  int baud = 115200;
};
SerialSpec parseSerialSpec(const std::string& text);

class SerialPort {
 public:
  /// Opens and configures the port. Throws Error naming it: missing, not a terminal, in use by
  /// another program, a baud rate termios does not have.
  SerialPort(const std::string& path, int baud);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  /// Up to `capacity` bytes into `out`, waiting at most `timeout` for the first; 0 on time-out.
  /// Throws Error when the port went away (a USB adapter unplugged).
  std::size_t read(char* out, std::size_t capacity, std::chrono::milliseconds timeout);
  /// All of `bytes`, waiting at most 100 ms for room; throws Error when the port went away or stays full.
  void write(std::string_view bytes);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace stereonav::robot
