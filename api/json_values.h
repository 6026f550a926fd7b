#pragma once
// Typed reads of JSON values with range rules. Each returns nullopt after reporting an issue at
// the value's pointer, in the contract's words: `must be > 0, got -1`.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "api/json_reader.h"
#include "core/math/dvec.h"
#include "core/math/vec.h"

namespace specula::api {

// An interval of accepted numbers; open ends exclude the bound.
struct NumberRule {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool loOpen = false, hiOpen = false;

  static NumberRule any() { return {}; }
  static NumberRule positive() { return {0, std::numeric_limits<double>::infinity(), true, false}; }
  static NumberRule nonNegative() { return {0, std::numeric_limits<double>::infinity(), false, false}; }
  static NumberRule unit() { return {0, 1, false, false}; }
  static NumberRule open(double a, double b) { return {a, b, true, true}; }
  bool accepts(double v) const;
  std::string describe() const;  // "> 0", ">= 0", "in [0, 1]", "in (0, 180)"
};

std::optional<double> readNumber(const JsonNode& node, NumberRule rule = {});
std::optional<float> readFloat(const JsonNode& node, NumberRule rule = {});  // also within float range
// Integral value in [lo, hi]; 3.0 is accepted as 3, 2.5 is not. `hiNote` explains the upper bound.
std::optional<long long> readInteger(const JsonNode& node, long long lo, long long hi,
                                     const char* hiNote = nullptr);
// Any integer that fits int64 or uint64; negatives are stored two's complement.
std::optional<uint64_t> readSeed(const JsonNode& node);
std::optional<std::string> readString(const JsonNode& node);
std::optional<bool> readBool(const JsonNode& node);

std::optional<Vec3> readVec3(const JsonNode& node);         // exactly 3 finite numbers
std::optional<Vec3> readNonzeroVec3(const JsonNode& node);  // ... not all zero
std::optional<DVec3> readDVec3(const JsonNode& node);       // exactly 3 finite numbers, kept in double
std::optional<Vec2> readVec2(const JsonNode& node);         // exactly 2 finite numbers
// [r, g, b] of finite numbers >= 0, or one number x meaning [x, x, x].
std::optional<Color> readColor(const JsonNode& node);
// s or [su, sv], every entry > 0.
std::optional<Vec2> readPositiveScale2(const JsonNode& node);

// One of the listed names: `must be one of "png", "exr", got "jpg"` (+ did-you-mean).
template <class E>
std::optional<E> readEnum(const JsonNode& node, const std::vector<std::pair<std::string, E>>& table);

// Non-template core of readEnum: the index of the name in `names`, or nullopt after reporting.
std::optional<size_t> readChoice(const JsonNode& node, const std::vector<std::string>& names);

template <class E>
std::optional<E> readEnum(const JsonNode& node, const std::vector<std::pair<std::string, E>>& table) {
  std::vector<std::string> names;
  for (const auto& entry : table) names.push_back(entry.first);
  if (auto i = readChoice(node, names)) return table[*i].second;
  return std::nullopt;
}

}  // namespace specula::api
