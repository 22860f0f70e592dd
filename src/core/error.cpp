#include "stereonav/core/error.hpp"

#include <fmt/format.h>

namespace stereonav::detail {

void failCheck(const char* condition, const char* file, int line, const std::string& what) {
  throw InternalError(fmt::format("internal check failed: {} ({}) at {}:{}", what, condition, file, line));
}

}  // namespace stereonav::detail
