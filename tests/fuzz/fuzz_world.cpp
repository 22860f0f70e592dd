// World files (YAML, docs/worlds.md): parsed, then drawn from above as run and sim show do.
#include "fuzz_support.hpp"
#include "stereonav/sim/top_view.hpp"
#include "stereonav/sim/world.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  stereonav::fuzz::expectParsedOrRefused([&] {
    const stereonav::sim::World w = stereonav::sim::parseWorld(stereonav::fuzz::asText(data, size), "fuzz.yaml");
    stereonav::sim::drawTopView(w, 10.0);  // the picture's size comes from the bounds
  });
  return 0;
}
