#pragma once
// Base64 (RFC 4648, with padding): images inside JSON and data: URLs.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace stereonav::io {

std::string base64Encode(std::span<const std::uint8_t> bytes);
/// The bytes, or nothing when `text` is not padded base64.
std::optional<std::vector<std::uint8_t>> base64Decode(std::string_view text);

}  // namespace stereonav::io
