// CSV inputs: `sim drive --commands` (wheel commands) and the rows reader every CSV input uses
// (calibrate-odometry's --recorded).
#include "fuzz_support.hpp"
#include "stereonav/io/wheel_commands.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = stereonav::fuzz::asFile(data, size, ".csv").string();
  stereonav::fuzz::expectParsedOrRefused([&] { stereonav::io::readWheelCommands(path, "--commands"); });
  stereonav::fuzz::expectParsedOrRefused(
      [&] { stereonav::io::forEachCsvRow(path, "--recorded", "direction", [](const std::string&, int) {}); });
  return 0;
}
