#pragma once
// RFC 2397 data URIs for embedded images: `data:image/png;base64,....` Only base64 payloads of
// image media types the decoder reads are accepted.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace specula::api {

struct DataUri {
  std::string mediaType;            // lower case, e.g. "image/png"
  std::vector<unsigned char> bytes;  // decoded payload
};

// The accepted media types, for messages.
const std::vector<std::string>& acceptedImageMediaTypes();

// The decoded URI, or nullopt with `error` set to what is wrong.
std::optional<DataUri> parseImageDataUri(std::string_view uri, std::string& error);

}  // namespace specula::api
