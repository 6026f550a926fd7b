#pragma once
// Strict RFC 4648 base64 (standard alphabet, '=' padding, no whitespace, zero padding bits):
// image data embedded in scenes must decode one way or be rejected with a reason.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace specula::api {

std::string encodeBase64(const std::vector<unsigned char>& bytes);

// The decoded bytes, or nullopt with `error` set to a reason naming the offending offset.
std::optional<std::vector<unsigned char>> decodeBase64(std::string_view text, std::string& error);

}  // namespace specula::api
