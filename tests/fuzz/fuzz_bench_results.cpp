// bench-nav's results.csv as bench-nav merge reads it back (docs/cluster.md): what is read, written
// and read again is written to the same text (a round trip loses nothing).
#include <unistd.h>

#include <iterator>

#include "fuzz_support.hpp"
#include "stereonav/mission/bench.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("stereonav_fuzz_bench_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "results.csv", std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  stereonav::fuzz::expectParsedOrRefused([&] {
    namespace m = stereonav::mission;
    const auto rewrite = [](const std::vector<m::BenchRow>& rows, const std::filesystem::path& to) {
      m::writeBenchReport(to, rows, m::summarizeBench(rows), m::BenchSetup{});
      std::ifstream in(to / "results.csv", std::ios::binary);
      return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    };
    const std::string once = rewrite(m::readBenchResults(dir), dir / "once");
    if (rewrite(m::readBenchResults(dir / "once"), dir / "twice") != once) std::abort();
  });
  return 0;
}
