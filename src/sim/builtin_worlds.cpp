#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "stereonav/core/embedded_text.hpp"
#include "stereonav/sim/world.hpp"

namespace stereonav::sim {
namespace detail {
extern const stereonav::EmbeddedText kBuiltinWorlds[];
extern const int kBuiltinWorlds_count;
}  // namespace detail

std::vector<std::string> builtinWorldNames() {
  std::vector<std::string> names;
  for (int i = 0; i < detail::kBuiltinWorlds_count; ++i) names.emplace_back(detail::kBuiltinWorlds[i].name);
  return names;
}

std::optional<std::string_view> builtinWorldText(std::string_view name) {
  for (int i = 0; i < detail::kBuiltinWorlds_count; ++i)
    if (detail::kBuiltinWorlds[i].name == name) return detail::kBuiltinWorlds[i].text;
  return std::nullopt;
}

}  // namespace stereonav::sim
