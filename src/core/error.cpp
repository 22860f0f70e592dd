#include "stereonav/core/error.hpp"

#include <fmt/format.h>

namespace stereonav {
namespace {

std::string oneLine(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      out += fmt::format("\\x{:02x}", c);
    } else {
      out += ch;
    }
  }
  return out;
}

}  // namespace

Error::Error(const std::string& message) : std::runtime_error(oneLine(message)) {}

}  // namespace stereonav

namespace stereonav::detail {

void failCheck(const char* condition, const char* file, int line, const std::string& what) {
  throw InternalError(fmt::format("internal check failed: {} ({}) at {}:{}", what, condition, file, line));
}

}  // namespace stereonav::detail
