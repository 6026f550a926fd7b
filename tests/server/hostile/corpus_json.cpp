// Broken and truncated JSON, deep nesting, huge arrays, non-finite numbers.
#include "api/json_text.h"
#include "server/hostile/hostile_case.h"

namespace specula::test::hostile {

using nlohmann::json;

namespace {

std::function<std::string(const CaseContext&)> literal(std::string text) {
  return [text = std::move(text)](const CaseContext&) { return text; };
}

// The valid scene's text with `from` replaced by `to` (for what json cannot express: NaN, 1e999).
std::function<std::string(const CaseContext&)> edited(std::string from, std::string to) {
  return [from = std::move(from), to = std::move(to)](const CaseContext&) {
    std::string text = validScene().dump();
    const size_t at = text.find(from);
    if (at == std::string::npos) throw std::logic_error("no \"" + from + "\" in the scene");
    return text.replace(at, from.size(), to);
  };
}

std::string nested(size_t depth, const std::string& open, const std::string& close) {
  std::string s;
  s.reserve(depth * (open.size() + close.size()) + 1);
  for (size_t i = 0; i < depth; ++i) s += open;
  s += "1";
  for (size_t i = 0; i < depth; ++i) s += close;
  return s;
}

// Where the depth limit stops: the parser refuses to open a container inside kMaxJsonDepth open
// ones, and names the innermost open one: `prefix` (one token per container) padded with `filler`.
std::string depthLimitPointer(const std::string& prefix, int prefixTokens, const std::string& filler) {
  std::string p = prefix;
  for (int t = prefixTokens; t < api::kMaxJsonDepth; ++t) p += filler;
  return p;
}

}  // namespace

std::vector<HostileCase> jsonCases() {
  const char* kJ = "broken-json";
  const char* kN = "nesting-and-size";
  const std::string scene = validScene().dump();
  std::vector<HostileCase> c;
  c.push_back(textCase("EmptyBody", kJ, literal(""), 400, "invalid-json"));
  c.push_back(textCase("OpenBrace", kJ, literal("{"), 400, "invalid-json"));
  c.push_back(textCase("TruncatedAtKey", kJ, literal("{\"image\": "), 400, "invalid-json"));
  c.push_back(textCase("TruncatedHalfScene", kJ, literal(scene.substr(0, scene.size() / 2)), 400, "invalid-json"));
  c.push_back(textCase("TruncatedLastByte", kJ, literal(scene.substr(0, scene.size() - 1)), 400, "invalid-json"));
  c.push_back(textCase("TrailingGarbage", kJ, literal(scene + "}}garbage"), 400, "invalid-json"));
  c.push_back(textCase("TwoDocuments", kJ, literal(scene + scene), 400, "invalid-json"));
  c.push_back(textCase("SingleQuotes", kJ, literal("{'image': {'width': 8}}"), 400, "invalid-json"));
  c.push_back(textCase("TrailingComma", kJ, literal("{\"image\": {\"width\": 8,}}"), 400, "invalid-json"));
  c.push_back(textCase("Comment", kJ, literal("// a scene\n" + scene), 400, "invalid-json"));
  c.push_back(textCase("UnquotedKey", kJ, literal("{image: 1}"), 400, "invalid-json"));
  c.push_back(textCase("InvalidUtf8InString", kJ, literal("{\"image\": \"\xff\xfe\xc3\"}"), 400, "invalid-json"));
  c.push_back(textCase("LoneSurrogateEscape", kJ, literal("{\"image\": \"\\ud800\"}"), 400, "invalid-json"));
  c.push_back(textCase("NulByteInDocument", kJ, literal(std::string("{\"image\"\0: 1}", 13)), 400, "invalid-json"));
  c.push_back(textCase("ControlCharInString", kJ, literal("{\"image\": \"a\x01z\"}"), 400, "invalid-json"));
  c.push_back(textCase("BinaryGarbage", kJ, literal(std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16)), 400, "invalid-json"));
  c.push_back(textCase("XmlBody", kJ, literal("<scene><image width=\"8\"/></scene>"), 400, "invalid-json"));
  c.push_back(textCase("NaNLiteral", kJ, edited("\"radius\":1", "\"radius\":NaN"), 400, "invalid-json"));
  c.push_back(textCase("InfinityLiteral", kJ, edited("\"radius\":1", "\"radius\":Infinity"), 400, "invalid-json"));
  c.push_back(textCase("MinusInfinityLiteral", kJ, edited("\"intensity\":40", "\"intensity\":-Infinity"), 400,
                       "invalid-json"));
  // A number beyond double range: nlohmann stops inside the value, so the pointer names it.
  c.push_back(textCase("NumberOverflow", kJ, edited("\"radius\":1", "\"radius\":1e999"), 400, "invalid-json",
                       "/objects/0/radius"));
  c.push_back(textCase("NegativeNumberOverflow", kJ, edited("\"spp\":1", "\"spp\":-1e400"), 400, "invalid-json",
                       "/render/spp"));
  c.push_back(textCase("HexNumber", kJ, edited("\"spp\":1", "\"spp\":0x10"), 400, "invalid-json"));
  c.push_back(textCase("LeadingZeros", kJ, edited("\"spp\":1", "\"spp\":007"), 400, "invalid-json"));
  // Valid JSON that is not a scene object.
  c.push_back(textCase("JsonNull", kJ, literal("null"), 400, "invalid-scene", ""));
  c.push_back(textCase("JsonArray", kJ, literal("[" + scene + "]"), 400, "invalid-scene", ""));
  c.push_back(textCase("JsonString", kJ, literal("\"scene\""), 400, "invalid-scene", ""));
  c.push_back(textCase("JsonNumber", kJ, literal("42"), 400, "invalid-scene", ""));

  // Nesting 100 000 levels deep must neither recurse that far nor be accepted.
  c.push_back(textCase("DeepArrays100k", kN, [](const CaseContext&) {
    return "{\"image\": " + nested(100'000, "[", "]") + "}";
  }, 400, "invalid-scene", depthLimitPointer("/image", 1, "/0")));
  c.push_back(textCase("DeepObjects100k", kN, [](const CaseContext&) {
    return nested(100'000, "{\"a\":", "}");
  }, 400, "invalid-scene", depthLimitPointer("", 0, "/a")));
  c.push_back(textCase("DeepUnterminated100k", kN, [](const CaseContext&) {
    return "{\"objects\": " + std::string(100'000, '[');
  }, 400, "invalid-json"));
  c.push_back(sceneCase("DeepInsideMaterial", kN, [](json& s, const CaseContext&) {
    s["objects"][0]["material"]["color"] = json::parse(nested(200, "[", "]"));
  }, depthLimitPointer("/objects/0/material/color", 4, "/0")));
  // Ten million array elements: 20 MB, over the 16 MiB body limit.
  c.push_back(textCase("Array10MElements", kN, [](const CaseContext&) {
    std::string s = "{\"objects\": [0";
    s.reserve(20'000'020);
    for (int i = 1; i < 10'000'000; ++i) s += ",0";
    return s + "]}";
  }, 413, "payload-too-large"));
  // One million elements fit in the body: every one is wrong, the error list stays bounded.
  c.push_back(textCase("Array1MObjects", kN, [](const CaseContext&) {
    json s = validScene();
    s.erase("objects");
    std::string text = s.dump();
    text.pop_back();  // the closing brace
    text += ",\"objects\":[0";
    for (int i = 1; i < 1'000'000; ++i) text += ",0";
    return text + "]}";
  }, 400, "invalid-scene", "/objects/0"));
  c.push_back(sceneCase("Vertices300kNonFinite", kN, [](json& s, const CaseContext&) {
    json vertices = json::array();
    for (int i = 0; i < 300'000; ++i) vertices.push_back({"nan", 0, 0});
    s["objects"].push_back({{"type", "mesh"}, {"vertices", vertices}, {"indices", {{0, 1, 2}}},
                            {"material", {{"color", 0.5}}}});
  }, "/objects/1/vertices/0/0"));
  c.push_back(sceneCase("KeyOf100kChars", kN, [](json& s, const CaseContext&) {
    s[std::string(100'000, 'k')] = 1;
  }, "/" + std::string(100'000, 'k')));
  c.push_back(sceneCase("StringOf4MB", kN, [](json& s, const CaseContext&) {
    s["objects"][0]["type"] = std::string(4 << 20, 's');
  }, "/objects/0/type"));
  c.push_back(sceneCase("ManyUnknownKeys", kN, [](json& s, const CaseContext&) {
    for (int i = 0; i < 100'000; ++i) s["render"]["k" + std::to_string(i)] = i;
  }, "/render/k0"));
  c.push_back(sceneCase("DuplicateKeys", kN, [](json&, const CaseContext&) {}, "/image/width"));
  c.back().body = [](const CaseContext&) {
    std::string text = validScene().dump();
    return text.replace(text.find("\"width\":8"), 9, "\"width\":8,\"width\":9");
  };
  return c;
}

}  // namespace specula::test::hostile
