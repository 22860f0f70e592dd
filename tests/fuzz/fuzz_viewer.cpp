// The live view's request handling (docs/viewer.md), whole: each input is sent as raw bytes over a
// loopback connection to a LiveView serving in this process (cpp-httplib's parser, then our routes,
// the body checks of /api/goal and /api/seek, the size and chunking rules). A crash, a hang or an
// answer of 5xx (an exception in a handler; 503, too many streams, is a refusal) is a finding.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cstdlib>
#include <memory>

#include "fuzz_support.hpp"
#include "stereonav/viewer/live_view.hpp"

namespace {

int viewerPort() {
  static stereonav::behavior::MissionControl control(/*pixel_goals=*/true);
  static const std::unique_ptr<stereonav::viewer::LiveView> view = [] {
    stereonav::viewer::LiveViewOptions o;
    o.address = {"127.0.0.1", 0};
    o.check_goal = [](const Eigen::Vector2d& g) { return g.norm() > 100 ? std::string("outside the world") : std::string(); };
    return std::make_unique<stereonav::viewer::LiveView>(control, std::move(o));
  }();
  return view->port();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const int port = viewerPort();
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return 0;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval timeout{1, 0};  // an event stream never ends: its first second is enough
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    close(fd);
    return 0;
  }
  std::size_t sent = 0;
  while (sent < size) {
    const ssize_t n = send(fd, data + sent, size - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  shutdown(fd, SHUT_WR);  // the request ends here: the server must not wait for more
  std::string answer;
  char buffer[4096];
  for (;;) {
    const ssize_t n = recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0 || answer.size() > (1u << 20)) break;
    answer.append(buffer, static_cast<std::size_t>(n));
  }
  close(fd);
  // Every answer of every request on the connection: no server error.
  for (std::size_t at = answer.find("HTTP/1.1 "); at != std::string::npos; at = answer.find("HTTP/1.1 ", at + 9)) {
    const int status = std::atoi(answer.c_str() + at + 9);
    if (status >= 500 && status != 503) {
      std::printf("the viewer answered %d:\n%s\n", status, answer.substr(at, 400).c_str());  // run.sh discards stderr
      std::fflush(stdout);
      std::abort();
    }
  }
  return 0;
}
