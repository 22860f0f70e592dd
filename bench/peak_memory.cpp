#include "peak_memory.hpp"

#include <malloc.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <string>

#include "stereonav/core/process.hpp"

namespace stereonav::bench {

double peakMegabytes(const std::function<void()>& work) {
  int fds[2];
  if (pipe(fds) != 0) return -1;
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    close(fds[0]);
    malloc_trim(0);
    long kb = -1;
    if (std::ofstream("/proc/self/clear_refs") << "5") {
      const long before = processStatusKilobytes("VmRSS:");
      work();
      const long peak = processStatusKilobytes("VmHWM:");
      if (before >= 0 && peak >= 0) kb = peak - before;
    }
    [[maybe_unused]] const auto n = write(fds[1], &kb, sizeof kb);
    _exit(0);
  }
  close(fds[1]);
  long kb = -1;
  if (read(fds[0], &kb, sizeof kb) != static_cast<ssize_t>(sizeof kb)) kb = -1;
  close(fds[0]);
  waitpid(pid, nullptr, 0);
  return kb < 0 ? -1.0 : static_cast<double>(kb) / 1024.0;
}

}  // namespace stereonav::bench
