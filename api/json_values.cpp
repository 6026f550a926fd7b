#include "api/json_values.h"

#include <cfloat>
#include <cmath>

#include "api/did_you_mean.h"

namespace specula::api {
namespace {

// Finite number, or nullopt after `must be a (finite) number`.
std::optional<double> finiteNumber(const JsonNode& node) {
  const auto& v = node.value();
  if (!v.is_number()) {
    node.expected("a number");
    return std::nullopt;
  }
  const double d = v.get<double>();
  if (!std::isfinite(d)) {
    node.expected("a finite number");
    return std::nullopt;
  }
  return d;
}

std::optional<double> checkRule(const JsonNode& node, double d, const NumberRule& rule) {
  if (rule.accepts(d)) return d;
  node.expected(rule.describe());
  return std::nullopt;
}

}  // namespace

bool NumberRule::accepts(double v) const {
  const bool loOk = loOpen ? v > lo : v >= lo;
  const bool hiOk = hiOpen ? v < hi : v <= hi;
  return loOk && hiOk;
}

std::string NumberRule::describe() const {
  const bool hasLo = std::isfinite(lo), hasHi = std::isfinite(hi);
  if (hasLo && hasHi)
    return std::string("in ") + (loOpen ? "(" : "[") + formatNumber(lo) + ", " + formatNumber(hi) +
           (hiOpen ? ")" : "]");
  if (hasLo) return std::string(loOpen ? "> " : ">= ") + formatNumber(lo);
  if (hasHi) return std::string(hiOpen ? "< " : "<= ") + formatNumber(hi);
  return "a number";
}

std::optional<double> readNumber(const JsonNode& node, NumberRule rule) {
  auto d = finiteNumber(node);
  return d ? checkRule(node, *d, rule) : std::nullopt;
}

std::optional<float> readFloat(const JsonNode& node, NumberRule rule) {
  auto d = finiteNumber(node);
  if (!d) return std::nullopt;
  if (std::fabs(*d) > double(FLT_MAX)) {
    node.expected("within single-precision range (|x| <= 3.4e38)");
    return std::nullopt;
  }
  if (!checkRule(node, *d, rule)) return std::nullopt;
  // 1e-50 is > 0 but rounds to 0.0f: the rule must hold for the value actually stored.
  const float f = float(*d);
  if (!rule.accepts(double(f))) {
    node.fail("must be " + rule.describe() + " in single precision, got " + describeJson(node.value()));
    return std::nullopt;
  }
  return f;
}

std::optional<long long> readInteger(const JsonNode& node, long long lo, long long hi, const char* hiNote) {
  const auto& v = node.value();
  if (!v.is_number()) {
    node.expected("an integer");
    return std::nullopt;
  }
  // nlohmann stores non-negative integers as uint64, negative ones as int64, the rest as double.
  bool tooHigh = false, tooLow = false;
  long long value = 0;
  if (v.is_number_unsigned()) {
    const uint64_t u = v.get<uint64_t>();
    if (hi < 0 || u > uint64_t(hi)) tooHigh = true;
    else value = (long long)u;
  } else if (v.is_number_integer()) {
    value = v.get<long long>();
  } else {
    const double d = v.get<double>();
    if (!std::isfinite(d) || d != std::floor(d)) {
      node.expected("an integer");
      return std::nullopt;
    }
    if (d >= 9.2233720368547758e18) tooHigh = true;
    else if (d < -9.2233720368547758e18) tooLow = true;
    else value = (long long)d;
  }
  if (!tooHigh && !tooLow) {
    tooHigh = value > hi;
    tooLow = value < lo;
  }
  if (tooLow) {
    node.expected(">= " + std::to_string(lo));
    return std::nullopt;
  }
  if (tooHigh) {
    node.fail("must be <= " + std::to_string(hi) + (hiNote ? std::string(" (") + hiNote + ")" : "") +
              ", got " + describeJson(v));
    return std::nullopt;
  }
  return value;
}

std::optional<uint64_t> readSeed(const JsonNode& node) {
  const auto& v = node.value();
  if (v.is_number_unsigned()) return v.get<uint64_t>();
  if (v.is_number_integer()) return uint64_t(v.get<int64_t>());
  if (v.is_number_float()) {
    const double d = v.get<double>();
    // A literal beyond the 64-bit range parses as a double: -2^63 - 1 rounds to -2^63, so a
    // double at -2^63 or 2^64 may stand for an integer out of range and is refused.
    if (std::isfinite(d) && d == std::floor(d) && d > -9.2233720368547758e18 && d < 1.8446744073709552e19)
      return d < 0 ? uint64_t(int64_t(d)) : uint64_t(d);
  }
  node.expected("an integer (64-bit, signed or unsigned)");
  return std::nullopt;
}

std::optional<std::string> readString(const JsonNode& node) {
  if (node.value().is_string()) return node.value().get<std::string>();
  node.expected("a string");
  return std::nullopt;
}

std::optional<bool> readBool(const JsonNode& node) {
  if (node.value().is_boolean()) return node.value().get<bool>();
  node.expected("a boolean (true or false)");
  return std::nullopt;
}

std::optional<Vec3> readVec3(const JsonNode& node) {
  const auto& v = node.value();
  if (!v.is_array() || v.size() != 3) {
    node.expected("an array of 3 numbers");
    return std::nullopt;
  }
  Vec3 out;
  bool ok = true;
  for (int i = 0; i < 3; ++i) {
    if (auto f = readFloat(node.element(size_t(i)))) out[i] = *f;
    else ok = false;
  }
  return ok ? std::optional<Vec3>(out) : std::nullopt;
}

std::optional<DVec3> readDVec3(const JsonNode& node) {
  const auto& v = node.value();
  if (!v.is_array() || v.size() != 3) {
    node.expected("an array of 3 numbers");
    return std::nullopt;
  }
  DVec3 out;
  bool ok = true;
  double* slots[3] = {&out.x, &out.y, &out.z};
  for (int i = 0; i < 3; ++i) {
    if (auto d = readNumber(node.element(size_t(i)))) *slots[i] = *d;
    else ok = false;
  }
  return ok ? std::optional<DVec3>(out) : std::nullopt;
}

std::optional<Vec3> readNonzeroVec3(const JsonNode& node) {
  auto v = readVec3(node);
  if (v && v->x == 0 && v->y == 0 && v->z == 0) {
    node.expected("a nonzero vector");
    return std::nullopt;
  }
  return v;
}

std::optional<Vec2> readVec2(const JsonNode& node) {
  const auto& v = node.value();
  if (!v.is_array() || v.size() != 2) {
    node.expected("an array of 2 numbers");
    return std::nullopt;
  }
  auto a = readFloat(node.element(0));
  auto b = readFloat(node.element(1));
  if (!a || !b) return std::nullopt;
  return Vec2(*a, *b);
}

std::optional<Color> readColor(const JsonNode& node) {
  // Radiance, intensity, irradiance and albedo above 1e30 overflow float when the renderer sums
  // them over lights, bounces and up to 2^16 samples per pixel (a 3e38 background rendered Inf at
  // 16 spp: tests/robustness/finite_pixels_test), so they are rejected here.
  constexpr float kMaxColor = 1e30f;  // compared as stored: the float nearest 1e30 is accepted
  auto component = [&](const JsonNode& n) -> std::optional<float> {
    auto x = readFloat(n, NumberRule::nonNegative());
    if (x && *x > kMaxColor) {
      n.fail("must be <= 1e30 (brighter values overflow single-precision radiance sums), got " +
             describeJson(n.value()));
      return std::nullopt;
    }
    return x;
  };
  const auto& v = node.value();
  if (v.is_number()) {
    auto x = component(node);
    return x ? std::optional<Color>(Color(*x)) : std::nullopt;
  }
  if (!v.is_array() || v.size() != 3) {
    node.expected("a colour ([r, g, b] or a single number)");
    return std::nullopt;
  }
  Color out;
  bool ok = true;
  for (int i = 0; i < 3; ++i) {
    if (auto f = component(node.element(size_t(i)))) out[i] = *f;
    else ok = false;
  }
  return ok ? std::optional<Color>(out) : std::nullopt;
}

std::optional<Vec2> readPositiveScale2(const JsonNode& node) {
  const auto& v = node.value();
  if (v.is_number()) {
    auto s = readFloat(node, NumberRule::positive());
    return s ? std::optional<Vec2>(Vec2(*s, *s)) : std::nullopt;
  }
  if (!v.is_array() || v.size() != 2) {
    node.expected("a number or an array of 2 numbers");
    return std::nullopt;
  }
  auto a = readFloat(node.element(0), NumberRule::positive());
  auto b = readFloat(node.element(1), NumberRule::positive());
  if (!a || !b) return std::nullopt;
  return Vec2(*a, *b);
}

std::optional<size_t> readChoice(const JsonNode& node, const std::vector<std::string>& names) {
  std::string list;
  for (size_t i = 0; i < names.size(); ++i) list += (i ? ", \"" : "\"") + names[i] + "\"";
  const auto& v = node.value();
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    for (size_t i = 0; i < names.size(); ++i)
      if (names[i] == s) return i;
    std::string hint;
    if (auto m = closestMatch(s, names)) hint = " (did you mean \"" + *m + "\"?)";
    node.fail("must be one of " + list + ", got " + describeJson(v) + hint);
    return std::nullopt;
  }
  node.fail("must be one of " + list + ", got " + describeJson(v));
  return std::nullopt;
}

}  // namespace specula::api
