#pragma once
// A cursor over a parsed JSON document that knows its JSON Pointer, collects issues instead of
// throwing at the first one, and reports keys nobody asked for (pbrt-v4's ReportUnused).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/scene_error.h"

namespace specula::api {

// Issues in the order they were found. Adding the kMax-th issue throws IssueLimitReached, which
// the loader catches: a document with thousands of bad values stops early.
class IssueList {
 public:
  static constexpr size_t kMax = 50;
  void add(std::string pointer, std::string message);
  bool empty() const { return items_.empty(); }
  size_t size() const { return items_.size(); }
  const std::vector<SceneIssue>& items() const { return items_; }
  std::vector<SceneIssue> take() { return std::move(items_); }

 private:
  std::vector<SceneIssue> items_;
};
struct IssueLimitReached {};

// RFC 6901: "~" -> "~0", "/" -> "~1".
std::string escapePointerToken(std::string_view key);
// A value as it reads in a message: `"abc"`, `true`, `-1`, `[1,2]`, shortened when long.
std::string describeJson(const nlohmann::json& value);
// A bound or a computed figure in a message: integers without a decimal point, else shortest form.
std::string formatNumber(double value);
// A computed figure rounded for reading ("%.*g"): 0.1 + 0.2 reads 0.3, a cosine 0.7071.
std::string formatRounded(double value, int significantDigits = 6);
// A string value quoted as JSON (control characters escaped), shortened when long.
std::string quote(std::string_view text);
// `text` with every byte that is not part of a well-formed UTF-8 sequence replaced by U+FFFD.
// Client bytes (the body around a syntax error, a header, a decoded path) reach messages, and a
// JSON document must be UTF-8: nlohmann's dump() throws on anything else.
std::string validUtf8(std::string_view text);

class JsonNode {
 public:
  JsonNode(const nlohmann::json& value, std::string pointer, IssueList& issues)
      : value_(&value), pointer_(std::move(pointer)), issues_(&issues) {}
  const nlohmann::json& value() const { return *value_; }
  const std::string& pointer() const { return pointer_; }
  IssueList& issues() const { return *issues_; }

  // Children must exist (callers look them up first).
  JsonNode child(std::string_view key) const;
  JsonNode element(size_t index) const;
  std::string childPointer(std::string_view key) const { return pointer_ + "/" + escapePointerToken(key); }
  std::string elementPointer(size_t index) const { return pointer_ + "/" + std::to_string(index); }

  void fail(std::string message) const { issues_->add(pointer_, std::move(message)); }
  // `must be <what>, got <value>`
  void expected(std::string_view what) const;

 private:
  const nlohmann::json* value_;
  std::string pointer_;
  IssueList* issues_;
};

// Reads one JSON object. Every key looked up (or allowed) is known; reportUnknownKeys() names the
// others with a did-you-mean suggestion.
class ObjectReader {
 public:
  // Reports `must be an object, got ...` when the node is not one; then valid() is false.
  explicit ObjectReader(JsonNode node);
  bool valid() const { return valid_; }
  const JsonNode& node() const { return node_; }
  const std::string& pointer() const { return node_.pointer(); }

  bool has(std::string_view key);                       // marks the key known
  std::optional<JsonNode> get(std::string_view key);      // optional key
  std::optional<JsonNode> require(std::string_view key);  // missing: `<pointer>/<key>: required`
  void allow(std::string_view key);                     // known without being read
  void reportUnknownKeys() const;

 private:
  JsonNode node_;
  bool valid_;
  std::vector<std::string> known_;
};

}  // namespace specula::api
