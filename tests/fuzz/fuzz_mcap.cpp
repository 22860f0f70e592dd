// MCAP logs (io/mcap.hpp), read front to back with every message visited.
#include "fuzz_support.hpp"
#include "stereonav/io/mcap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  stereonav::fuzz::expectParsedOrRefused([&] {
    std::size_t bytes = 0;
    stereonav::io::mcap::read(
        stereonav::fuzz::asFile(data, size, ".mcap"),
        [&](const stereonav::io::mcap::Channel&, const stereonav::io::mcap::Message& m) { bytes += m.data.size(); });
  });
  return 0;
}
