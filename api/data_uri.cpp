#include "api/data_uri.h"

#include <algorithm>
#include <cctype>

#include "api/base64.h"
#include "api/did_you_mean.h"

namespace specula::api {
namespace {

std::string lowered(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = char(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

const std::vector<std::string>& acceptedImageMediaTypes() {
  // What core/image decodes from memory (it detects the format from the bytes themselves).
  static const std::vector<std::string> types = {"image/png",  "image/jpeg", "image/x-exr",
                                                 "image/vnd.radiance", "image/tiff", "image/bmp",
                                                 "image/gif",  "image/webp"};
  return types;
}

std::optional<DataUri> parseImageDataUri(std::string_view uri, std::string& error) {
  constexpr std::string_view kScheme = "data:";
  if (uri.size() < kScheme.size() || lowered(uri.substr(0, kScheme.size())) != kScheme) {
    error = "must be a data URI (\"data:image/png;base64,...\")";
    return std::nullopt;
  }
  const size_t comma = uri.find(',');
  if (comma == std::string_view::npos) {
    error = "invalid data URI: no ',' before the data";
    return std::nullopt;
  }
  const std::string header = lowered(uri.substr(kScheme.size(), comma - kScheme.size()));
  constexpr std::string_view kBase64 = ";base64";
  if (header.size() < kBase64.size() ||
      header.compare(header.size() - kBase64.size(), kBase64.size(), kBase64) != 0) {
    error = "invalid data URI: only base64 data is accepted (\"data:image/png;base64,...\")";
    return std::nullopt;
  }
  DataUri out;
  out.mediaType = header.substr(0, header.size() - kBase64.size());
  const auto& accepted = acceptedImageMediaTypes();
  if (std::find(accepted.begin(), accepted.end(), out.mediaType) == accepted.end()) {
    const std::string shown = out.mediaType.size() > 40 ? out.mediaType.substr(0, 40) + "..." : out.mediaType;
    error = "unsupported media type \"" + shown + "\" (expected one of: " +
            joinNames(accepted) + ")";
    return std::nullopt;
  }
  std::string base64Error;
  auto bytes = decodeBase64(uri.substr(comma + 1), base64Error);
  if (!bytes) {
    error = base64Error + " (in the data after the ',')";
    return std::nullopt;
  }
  out.bytes = std::move(*bytes);
  return out;
}

}  // namespace specula::api
