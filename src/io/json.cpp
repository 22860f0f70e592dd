#include "stereonav/io/json.hpp"

#include <fmt/format.h>

namespace stereonav::io {

std::string jsonString(std::string_view text) {
  std::string out = "\"";
  for (const char ch : text) {
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(ch) < 0x20) out += fmt::format("\\u{:04x}", static_cast<unsigned>(ch));
        else out += ch;
    }
  }
  return out + "\"";
}

std::string jsonStringOrNull(std::string_view text) { return text.empty() ? "null" : jsonString(text); }

}  // namespace stereonav::io
