#include "web_assets.hpp"

namespace stereonav::viewer {
namespace detail {
extern const stereonav::EmbeddedText kWebAssets[];
extern const int kWebAssets_count;
}  // namespace detail

std::span<const EmbeddedText> webAssets() {
  return {detail::kWebAssets, static_cast<std::size_t>(detail::kWebAssets_count)};
}

}  // namespace stereonav::viewer
