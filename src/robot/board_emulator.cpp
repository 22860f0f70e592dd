#include "stereonav/robot/board_emulator.hpp"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <random>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"
#include "stereonav/core/validate.hpp"
#include "stereonav/robot/board_protocol.hpp"
#include "stereonav/robot/stereo_source.hpp"

namespace stereonav::robot {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kStepS = 0.01;            ///< S lines at 100 Hz, as the physics
constexpr std::uint32_t kBootMs = 120000;  ///< the board's clock when the host says HELLO (it has been up a while)

int milli(double x) { return static_cast<int>(std::lround(x * 1000.0)); }

}  // namespace

void BoardEmulatorOptions::validate() const {
  requireThat(line_noise >= 0 && line_noise <= 1, "--noise", line_noise, "a share in [0, 1]");
  requireThat(speed >= 0.1 && speed <= 10, "--speed", speed, "board seconds per wall second in [0.1, 10]");
  requireThat(watchdog_ms >= 20 && watchdog_ms <= 10000, "--watchdog-ms", watchdog_ms, "in [20, 10000] ms");
}

struct BoardEmulator::Impl {
  sim::World world;
  BoardEmulatorOptions options;
  sim::SimulatedRobotIO simulator;
  EmulatorCounters counters;
  std::mt19937_64 noise;
  int master = -1, holder = -1;  ///< the pty's two ends (the emulator holds the host's end open)
  int listener = -1, camera = -1;
  std::string device, socket_path;
  LineSplitter splitter;
  std::uint16_t seq = 0;
  // The link.
  bool linked = false;
  Clock::time_point link_start;
  double board_s = 0;  ///< the simulated time since HELLO
  DriveCommand drive;
  HeadCommand head;
  double last_drive_s = 0;
  bool watchdog_fired = false, estop = false;
  std::deque<std::uint32_t> pairs_wanted;  ///< the board times the host wants pairs taken at
  std::string camera_in;                   ///< a request's bytes not yet complete

  Impl(const sim::World& w, const sim::SimulationOptions& s, const BoardEmulatorOptions& o)
      : world(w), options(o), simulator(world, s), noise(o.noise_seed) {}

  /// The board's clock at `s` seconds of simulated time since HELLO.
  static std::uint32_t boardMs(double s) { return kBootMs + static_cast<std::uint32_t>(std::lround(s * 1000.0)); }

  void sendLine(const BoardMessage& m) {
    std::string line = formatLine(seq++, m);
    if (options.line_noise > 0 && std::uniform_real_distribution<double>(0, 1)(noise) < options.line_noise) {
      // One byte changed between `$` and the line end: a checksum or framing error at the host.
      const std::size_t at = 1 + std::uniform_int_distribution<std::size_t>(0, line.size() - 3)(noise);
      line[at] = static_cast<char>(line[at] == '#' ? '%' : '#');
      ++counters.garbled;
    }
    const ssize_t n = ::write(master, line.data(), line.size());
    if (n == static_cast<ssize_t>(line.size())) {
      ++counters.lines_sent;
    } else {
      ++counters.unsent;  // the host does not read: a UART would overrun
    }
  }

  void onHostLine(const std::string& text) {
    const Parsed<HostMessage> p = parseHostLine(text);
    if (!p.message) {
      ++counters.host_bad;
      return;
    }
    ++counters.host_lines;
    std::visit(
        [&](const auto& m) {
          using T = std::decay_t<decltype(m)>;
          if constexpr (std::is_same_v<T, HostHello>) {
            const sim::RobotGeometry& g = simulator.robot().geometry();
            sendLine(BoardHello{kProtocolVersion, "stereonav-sim-board-1", g.encoder_counter_bits,
                                g.encoder_ticks_per_rev, options.watchdog_ms});
            if (!linked) link_start = Clock::now();
            linked = true;
            last_drive_s = board_s;
          } else if constexpr (std::is_same_v<T, DriveCommand>) {
            drive = m;
            last_drive_s = board_s;
            watchdog_fired = false;
          } else if constexpr (std::is_same_v<T, HeadCommand>) {
            head = m;
          } else if constexpr (std::is_same_v<T, EmergencyStop>) {
            estop = true;
          } else if constexpr (std::is_same_v<T, Resume>) {
            estop = false;
          }
        },
        *p.message);
  }

  void step() {
    if (!watchdog_fired && milli(board_s - last_drive_s) > options.watchdog_ms) {
      watchdog_fired = true;
      ++counters.watchdog_stops;
      sendLine(WatchdogLine{boardMs(board_s)});
    }
    const bool stopped = estop || watchdog_fired;
    simulator.command(MotorCommand{stopped ? 0.0 : drive.v_mmps * 1e-3, stopped ? 0.0 : drive.omega_mradps * 1e-3,
                                   head.pan_mrad * 1e-3, head.tilt_mrad * 1e-3});
    const std::uint32_t t = boardMs(board_s + kStepS);
    // A pair is taken at the step that reaches its time (a triggered camera), or at once when late.
    const bool render =
        camera >= 0 && !pairs_wanted.empty() && static_cast<std::int32_t>(t - pairs_wanted.front()) >= 0;
    const SensorFrame f = simulator.advance(kStepS, render);
    board_s += kStepS;
    sendLine(StateLine{t, f.encoders.left_ticks, f.encoders.right_ticks, milli(f.pan_rad), milli(f.tilt_rad), f.bumper,
                       7400 - static_cast<int>(board_s / 60.0)});
    if (f.compass) {
      const Eigen::Vector3d nt = f.compass->field_body * options.earth_field_nt;
      sendLine(ImuLine{t,
                       {static_cast<int>(std::lround(nt.x())), static_cast<int>(std::lround(nt.y())),
                        static_cast<int>(std::lround(nt.z()))},
                       gravityMg(f.compass->pitch_rad, f.compass->roll_rad)});
    }
    if (render && f.stereo) {
      pairs_wanted.pop_front();
      const std::string bytes = encodeCameraFrame(*f.stereo, t);
      if (::send(camera, bytes.data(), bytes.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(bytes.size())) {
        ++counters.pairs;
      } else {
        dropCamera();
      }
    }
  }

  void dropCamera() {
    if (camera >= 0) ::close(camera);
    camera = -1;
    pairs_wanted.clear();
    camera_in.clear();
  }

  void readHost() {
    char buffer[1024];
    for (;;) {
      const ssize_t n = ::read(master, buffer, sizeof buffer);
      if (n <= 0) return;
      splitter.feed(std::string_view(buffer, static_cast<std::size_t>(n)));
      while (const auto line = splitter.next()) onHostLine(*line);
    }
  }

  void readCamera() {
    char buffer[64];
    const ssize_t n = ::recv(camera, buffer, sizeof buffer, MSG_DONTWAIT);
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
      dropCamera();
      return;
    }
    // Requests: `F` and the board time to take the pair at (uint32, little-endian ms).
    camera_in.append(buffer, static_cast<std::size_t>(std::max<ssize_t>(n, 0)));
    while (camera_in.size() >= 5) {
      if (camera_in[0] != 'F' || pairs_wanted.size() >= 8) {
        dropCamera();  // not our host, or one that asks faster than pairs are made
        return;
      }
      std::uint32_t at = 0;
      std::memcpy(&at, camera_in.data() + 1, 4);
      pairs_wanted.push_back(at);
      camera_in.erase(0, 5);
    }
  }
};

BoardEmulator::BoardEmulator(const sim::World& world, const sim::SimulationOptions& simulation,
                             const BoardEmulatorOptions& options) {
  options.validate();
  impl_ = std::make_unique<Impl>(world, simulation, options);
  Impl& m = *impl_;
  m.master = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (m.master < 0 || ::grantpt(m.master) != 0 || ::unlockpt(m.master) != 0) {
    throw Error(fmt::format("board emulator: no pseudo-terminal: {}", std::strerror(errno)));
  }
  char name[128];
  if (::ptsname_r(m.master, name, sizeof name) != 0) throw Error("board emulator: the pseudo-terminal has no name");
  m.device = name;
  // Held open so that the pty lives while no host has it open; raw, so nothing is echoed back.
  m.holder = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
  termios tio{};
  if (m.holder < 0 || ::tcgetattr(m.holder, &tio) != 0)
    throw Error(fmt::format("board emulator: cannot open {}", name));
  ::cfmakeraw(&tio);
  ::tcsetattr(m.holder, TCSANOW, &tio);
  ::fcntl(m.master, F_SETFL, ::fcntl(m.master, F_GETFL) | O_NONBLOCK);
  if (!options.camera_socket.empty()) {
    sockaddr_un addr{};
    if (options.camera_socket.size() >= sizeof addr.sun_path) {
      throw Error(fmt::format("--camera-socket {}: the path is too long for a Unix socket", options.camera_socket));
    }
    addr.sun_family = AF_UNIX;
    std::memcpy(addr.sun_path, options.camera_socket.c_str(), options.camera_socket.size());
    m.listener = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (m.listener < 0 || ::bind(m.listener, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 ||
        ::listen(m.listener, 1) != 0) {
      throw Error(fmt::format("--camera-socket {}: cannot listen there ({}; remove a stale socket file)",
                              options.camera_socket, std::strerror(errno)));
    }
    m.socket_path = options.camera_socket;
  }
}

BoardEmulator::~BoardEmulator() {
  Impl& m = *impl_;
  m.dropCamera();
  if (m.listener >= 0) {
    ::close(m.listener);
    ::unlink(m.socket_path.c_str());
  }
  if (m.holder >= 0) ::close(m.holder);
  if (m.master >= 0) ::close(m.master);
}

const std::string& BoardEmulator::devicePath() const { return impl_->device; }
const std::string& BoardEmulator::cameraSocket() const { return impl_->socket_path; }
const sim::SimulatedRobotIO& BoardEmulator::simulator() const { return impl_->simulator; }
const EmulatorCounters& BoardEmulator::counters() const { return impl_->counters; }

void BoardEmulator::run(const std::atomic<bool>& stop) {
  Impl& m = *impl_;
  while (!stop.load()) {
    // Physics and S lines up to the wall clock (several steps after a slow render).
    if (m.linked) {
      const double wall_s = std::chrono::duration<double>(Clock::now() - m.link_start).count();
      while (m.board_s + kStepS <= wall_s * m.options.speed + 1e-9 && !stop.load()) m.step();
    }
    pollfd fds[3];
    nfds_t n = 0;
    fds[n++] = {m.master, POLLIN, 0};
    if (m.listener >= 0) fds[n++] = {m.listener, POLLIN, 0};
    if (m.camera >= 0) fds[n++] = {m.camera, POLLIN, 0};
    int wait_ms = 20;
    if (m.linked) {
      const double next_wall_s = (m.board_s + kStepS) / m.options.speed;
      const double now_s = std::chrono::duration<double>(Clock::now() - m.link_start).count();
      wait_ms = std::clamp(static_cast<int>(std::ceil((next_wall_s - now_s) * 1000.0)), 0, 20);
    }
    if (::poll(fds, n, wait_ms) <= 0) continue;
    for (nfds_t i = 0; i < n; ++i) {
      if (fds[i].revents == 0) continue;
      if (fds[i].fd == m.master) {
        m.readHost();
      } else if (fds[i].fd == m.listener) {
        const int c = ::accept4(m.listener, nullptr, nullptr, SOCK_CLOEXEC);
        if (c >= 0 && m.camera >= 0) {
          ::close(c);  // one host at a time: the first, until it goes
        } else if (c >= 0) {
          m.camera = c;
          timeval tv{1, 0};  // a host that stops reading does not stall the board for long
          ::setsockopt(c, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
        }
      } else if (fds[i].fd == m.camera) {
        m.readCamera();
      }
    }
  }
}

}  // namespace stereonav::robot
