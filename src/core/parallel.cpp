#include "stereonav/core/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <thread>

#include <fmt/format.h>

#include "stereonav/core/error.hpp"

namespace stereonav {

int resolveJobs(int jobs) {
  if (jobs < 0 || jobs > 256) throw Error(fmt::format("--jobs {}: must be in [0, 256] (0 = one per core)", jobs));
  return jobs > 0 ? jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

std::vector<std::string> runInParallel(std::size_t count, int jobs, const std::function<void(std::size_t)>& body) {
  std::vector<std::string> errors(count);
  std::atomic<std::size_t> next{0};
  const auto worker = [&] {
    for (std::size_t i; (i = next++) < count;) {
      try {
        body(i);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    }
  };
  std::vector<std::thread> threads;
  const int n = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(std::max(1, jobs)), std::max<std::size_t>(1, count)));
  for (int t = 0; t < n; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  return errors;
}

}  // namespace stereonav
