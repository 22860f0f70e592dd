#include "stereonav/core/process.hpp"

#include <fstream>
#include <string>

namespace stereonav {

long processStatusKilobytes(std::string_view field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field, 0) == 0) {
      try {
        return std::stol(line.substr(field.size()));
      } catch (const std::exception&) {
        return -1;
      }
    }
  }
  return -1;
}

}  // namespace stereonav
