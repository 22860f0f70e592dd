// The fault spec (--faults FILE and --fault KIND:..., docs/faults.md): the file's text, and each of
// its lines as a flag.
#include "fuzz_support.hpp"
#include "stereonav/robot/faults.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = stereonav::fuzz::asText(data, size);
  stereonav::fuzz::expectParsedOrRefused([&] {
    const stereonav::robot::FaultSpec spec = stereonav::robot::parseFaultSpec(text, "fuzz.yaml");
    // What is taken describes itself in the flags' words, which read back as the same faults.
    stereonav::robot::FaultSpec again;
    again.seed = spec.seed;
    for (const auto& f : spec.faults) {
      std::string one = stereonav::robot::describeFaults(stereonav::robot::FaultSpec{.faults = {f}, .seed = std::nullopt});
      again.faults.push_back(stereonav::robot::parseFaultFlag(one));
    }
    if (stereonav::robot::describeFaults(again) != stereonav::robot::describeFaults(spec)) std::abort();
  });
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::string line(text.substr(start, end - start));
    stereonav::fuzz::expectParsedOrRefused([&] { stereonav::robot::parseFaultFlag(line); });
    start = end + 1;
  }
  return 0;
}
