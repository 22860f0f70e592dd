#pragma once
// Base64 (RFC 4648, with padding): images inside JSON and data: URLs.
#include <cstdint>
#include <span>
#include <string>

namespace stereonav::io {

std::string base64Encode(std::span<const std::uint8_t> bytes);

}  // namespace stereonav::io
