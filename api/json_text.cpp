#include "api/json_text.h"

#include <set>
#include <string>

#include "api/json_reader.h"

namespace specula::api {
namespace {

using json = nlohmann::json;

struct TooDeep {};

// Where the parser is: one frame per open object or array, enough to name a JSON Pointer.
struct Frame {
  bool isArray = false;
  size_t index = 0;             // arrays: the element being read
  std::string key;              // objects: the member being read
  std::set<std::string> keys;   // objects: keys seen so far
};

std::string pointerOf(const std::vector<Frame>& stack) {
  std::string out;
  for (const Frame& f : stack) out += "/" + (f.isArray ? std::to_string(f.index) : escapePointerToken(f.key));
  return out;
}

// The message without nlohmann's "[json.exception.x.nnn] " prefix.
std::string detail(const json::exception& e) {
  const std::string what = validUtf8(e.what());
  const size_t end = what.find("] ");
  return end != std::string::npos ? what.substr(end + 2) : what;
}

std::string syntaxMessage(const json::parse_error& e) {
  // nlohmann: "[json.exception.parse_error.101] parse error at line 3, column 5: syntax error ...
  // last read: '<the bytes read>'", which may be any bytes of the text, not UTF-8.
  const std::string what = validUtf8(e.what());
  const size_t at = what.find(" at line ");
  if (at != std::string::npos) return "invalid JSON" + what.substr(at);
  const size_t colon = what.find(": ");
  return "invalid JSON: " + (colon != std::string::npos ? what.substr(colon + 2) : what);
}

}  // namespace

bool parseJsonText(std::string_view text, json& out, std::vector<SceneIssue>& issues) {
  std::vector<Frame> stack;
  auto callback = [&](int depth, json::parse_event_t event, json& parsed) -> bool {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        if (depth >= kMaxJsonDepth) throw TooDeep{};
        stack.push_back(Frame{event == json::parse_event_t::array_start, 0, {}, {}});
        break;
      case json::parse_event_t::key: {
        Frame& f = stack.back();
        f.key = parsed.get<std::string>();
        if (!f.keys.insert(f.key).second && issues.size() < IssueList::kMax)
          issues.push_back({pointerOf(stack), "duplicate key (each key may appear once in an object)"});
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        stack.pop_back();
        if (!stack.empty() && stack.back().isArray) ++stack.back().index;
        break;
      case json::parse_event_t::value:
        if (!stack.empty() && stack.back().isArray) ++stack.back().index;
        break;
    }
    return true;
  };
  try {
    out = json::parse(text.begin(), text.end(), callback);
    return true;
  } catch (const json::parse_error& e) {
    issues.assign(1, {"", syntaxMessage(e)});
  } catch (const json::out_of_range& e) {
    // A number beyond double range (1e999): nlohmann stops there, inside the value being read.
    issues.assign(1, {pointerOf(stack), "must be a finite number (" + detail(e) + ")"});
  } catch (const TooDeep&) {
    issues.assign(1, {pointerOf(stack), "nesting deeper than " + std::to_string(kMaxJsonDepth) +
                                            " levels (no scene needs that)"});
  } catch (const json::exception& e) {
    issues.assign(1, {pointerOf(stack), "invalid JSON: " + detail(e)});
  }
  return false;
}

}  // namespace specula::api
