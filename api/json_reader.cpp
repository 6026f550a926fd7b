#include "api/json_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "api/did_you_mean.h"

namespace specula::api {
namespace {

constexpr size_t kMaxShown = 60;

std::string shorten(std::string text) {
  if (text.size() <= kMaxShown) return text;
  // Do not cut a UTF-8 sequence in half.
  size_t cut = kMaxShown;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  return text.substr(0, cut) + "...";
}

std::string dumpSafe(const nlohmann::json& value) {
  return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace

void IssueList::add(std::string pointer, std::string message) {
  items_.push_back({std::move(pointer), std::move(message)});
  if (items_.size() >= kMax) throw IssueLimitReached{};
}

std::string escapePointerToken(std::string_view key) {
  std::string out;
  out.reserve(key.size());
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

namespace {

// Bounded in depth and breadth: a value nested a million levels deep must not recurse that far.
void describeInto(const nlohmann::json& value, int depth, std::string& out) {
  if (out.size() > kMaxShown) return;
  if (value.is_number_float() && !std::isfinite(value.get<double>())) {
    const double v = value.get<double>();
    out += std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");  // dump() would print null
  } else if (value.is_number_float()) {
    out += formatNumber(value.get<double>());  // -1.0 reads as -1, like the contract's examples
  } else if (value.is_array() || value.is_object()) {
    const bool isArray = value.is_array();
    out += isArray ? '[' : '{';
    if (depth >= 3 && !value.empty()) {
      out += "...";
    } else {
      size_t i = 0;
      for (const auto& item : value.items()) {
        if (i++) out += ',';
        if (out.size() > kMaxShown) break;
        if (!isArray) out += dumpSafe(nlohmann::json(item.key())) + ':';
        describeInto(item.value(), depth + 1, out);
      }
    }
    out += isArray ? ']' : '}';
  } else {
    out += dumpSafe(value);
  }
}

}  // namespace

std::string describeJson(const nlohmann::json& value) {
  std::string out;
  describeInto(value, 0, out);
  return shorten(std::move(out));
}

std::string formatNumber(double value) {
  if (!std::isfinite(value)) return std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
  if (value == std::floor(value) && std::fabs(value) < 1e15) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", value);
    return buf;
  }
  return dumpSafe(nlohmann::json(value));
}

std::string formatRounded(double value, int significantDigits) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", significantDigits, value);
  return buf;
}

std::string validUtf8(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  const auto byte = [&](size_t i) { return i < text.size() ? static_cast<unsigned char>(text[i]) : 0u; };
  const auto cont = [&](size_t i, unsigned lo = 0x80, unsigned hi = 0xBF) {
    const unsigned c = byte(i);
    return i < text.size() && c >= lo && c <= hi;
  };
  for (size_t i = 0; i < text.size();) {
    const unsigned c = byte(i);
    size_t n = 0;  // length of a well-formed sequence starting at i (RFC 3629, table 3-7 of Unicode)
    if (c < 0x80) n = 1;
    else if (c >= 0xC2 && c <= 0xDF) n = cont(i + 1) ? 2 : 0;
    else if (c == 0xE0) n = cont(i + 1, 0xA0) && cont(i + 2) ? 3 : 0;
    else if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF) n = cont(i + 1) && cont(i + 2) ? 3 : 0;
    else if (c == 0xED) n = cont(i + 1, 0x80, 0x9F) && cont(i + 2) ? 3 : 0;
    else if (c == 0xF0) n = cont(i + 1, 0x90) && cont(i + 2) && cont(i + 3) ? 4 : 0;
    else if (c >= 0xF1 && c <= 0xF3) n = cont(i + 1) && cont(i + 2) && cont(i + 3) ? 4 : 0;
    else if (c == 0xF4) n = cont(i + 1, 0x80, 0x8F) && cont(i + 2) && cont(i + 3) ? 4 : 0;
    if (n == 0) {
      out += "\xEF\xBF\xBD";  // U+FFFD REPLACEMENT CHARACTER, for this one byte
      ++i;
    } else {
      out.append(text.substr(i, n));
      i += n;
    }
  }
  return out;
}

std::string quote(std::string_view text) { return shorten(dumpSafe(nlohmann::json(std::string(text)))); }

JsonNode JsonNode::child(std::string_view key) const {
  return JsonNode(value_->find(std::string(key)).value(), childPointer(key), *issues_);
}

JsonNode JsonNode::element(size_t index) const {
  return JsonNode((*value_)[index], elementPointer(index), *issues_);
}

void JsonNode::expected(std::string_view what) const {
  fail("must be " + std::string(what) + ", got " + describeJson(*value_));
}

ObjectReader::ObjectReader(JsonNode node) : node_(std::move(node)), valid_(node_.value().is_object()) {
  if (!valid_) node_.expected("an object");
}

bool ObjectReader::has(std::string_view key) {
  allow(key);
  return valid_ && node_.value().contains(std::string(key));
}

std::optional<JsonNode> ObjectReader::get(std::string_view key) {
  if (!has(key)) return std::nullopt;
  return node_.child(key);
}

std::optional<JsonNode> ObjectReader::require(std::string_view key) {
  if (has(key)) return node_.child(key);
  if (valid_) node_.issues().add(node_.childPointer(key), "required");
  return std::nullopt;
}

void ObjectReader::allow(std::string_view key) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.emplace_back(key);
}

void ObjectReader::reportUnknownKeys() const {
  if (!valid_) return;
  for (const auto& item : node_.value().items()) {
    if (std::find(known_.begin(), known_.end(), item.key()) != known_.end()) continue;
    node_.issues().add(node_.childPointer(item.key()),
                       "unknown key" + suggestionSuffix(item.key(), known_, "expected one of", "no keys are allowed here"));
  }
}

}  // namespace specula::api
