#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "stereonav/sim/world.hpp"

namespace stereonav::sim {
namespace detail {
extern const std::pair<std::string_view, std::string_view> kBuiltinWorlds[];
extern const int kBuiltinWorldCount;
}  // namespace detail

std::vector<std::string> builtinWorldNames() {
  std::vector<std::string> names;
  for (int i = 0; i < detail::kBuiltinWorldCount; ++i) names.emplace_back(detail::kBuiltinWorlds[i].first);
  return names;
}

std::optional<std::string_view> builtinWorldText(std::string_view name) {
  for (int i = 0; i < detail::kBuiltinWorldCount; ++i)
    if (detail::kBuiltinWorlds[i].first == name) return detail::kBuiltinWorlds[i].second;
  return std::nullopt;
}

}  // namespace stereonav::sim
