// The sensor/motor board's line protocol (docs/protocol.md), both directions. The parsers return an
// error code rather than throw, so any exception at all is a finding.
#include "fuzz_support.hpp"
#include "stereonav/robot/board_protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view line = stereonav::fuzz::asText(data, size);
  (void)stereonav::robot::parseBoardLine(line);
  (void)stereonav::robot::parseHostLine(line);
  return 0;
}
