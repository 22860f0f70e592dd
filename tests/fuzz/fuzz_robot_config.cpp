// The robot config (robot.yaml, docs/formats.md).
#include "fuzz_support.hpp"
#include "stereonav/config/robot_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  stereonav::fuzz::expectParsedOrRefused(
      [&] { stereonav::config::parseRobotConfig(stereonav::fuzz::asText(data, size), "fuzz.yaml", {}); });
  return 0;
}
