#pragma once
// Suggestions for misspelt names: keys, type names, material and texture names.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace specula::api {

// Edit distance (insert, delete, substitute, swap of neighbours), case-insensitive.
int editDistance(std::string_view a, std::string_view b);

// A candidate the word is a prefix of (or that is a prefix of the word), else the closest one
// within a small distance (<= 2, and less than the word's length), if any.
std::optional<std::string> closestMatch(std::string_view word, const std::vector<std::string>& candidates);

// "a, b, c"
std::string joinNames(const std::vector<std::string>& names);

// ` (did you mean "x"?)` or ` (expected one of: a, b, c)`; an empty list gives `noneText` in brackets.
std::string suggestionSuffix(std::string_view word, const std::vector<std::string>& candidates,
                             std::string_view listIntro = "expected one of",
                             std::string_view noneText = "none are defined");

}  // namespace specula::api
