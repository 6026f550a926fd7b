#include "api/did_you_mean.h"

#include <algorithm>
#include <cctype>

namespace specula::api {

int editDistance(std::string_view a, std::string_view b) {
  // Optimal string alignment distance: Levenshtein plus transposition of adjacent characters,
  // the commonest typo ("refelct").
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1));
  for (size_t i = 0; i <= n; ++i) d[i][0] = int(i);
  for (size_t j = 0; j <= m; ++j) d[0][j] = int(j);
  auto lower = [](char c) { return char(std::tolower(static_cast<unsigned char>(c))); };
  for (size_t i = 1; i <= n; ++i) {
    for (size_t j = 1; j <= m; ++j) {
      const int cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) && lower(a[i - 2]) == lower(b[j - 1]))
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

std::optional<std::string> closestMatch(std::string_view word, const std::vector<std::string>& candidates) {
  // Long words (a pasted base64 blob as a key) are not worth an O(n*m) table.
  if (word.size() > 64) return std::nullopt;
  std::optional<std::string> best;
  int bestDistance = 3;  // accept at most 2 edits
  // A shortened or lengthened name ("rotate" for "rotate_deg") is a match too.
  if (word.size() >= 3) {
    for (const std::string& c : candidates) {
      const bool prefix = c.size() > word.size() ? c.compare(0, word.size(), word) == 0
                                                 : word.compare(0, c.size(), c) == 0 && c.size() >= 3;
      if (prefix && c != word) return c;
    }
  }
  for (const std::string& c : candidates) {
    if (c.size() > 64) continue;
    const int dist = editDistance(word, c);
    // A one-letter word is one edit away from everything: require fewer edits than letters.
    if (dist < bestDistance && dist < int(std::max(word.size(), size_t(1))) && dist < int(c.size())) {
      bestDistance = dist;
      best = c;
    }
  }
  return best;
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i) out += ", ";
    out += names[i];
  }
  return out;
}

std::string suggestionSuffix(std::string_view word, const std::vector<std::string>& candidates,
                             std::string_view listIntro, std::string_view noneText) {
  if (auto match = closestMatch(word, candidates)) return " (did you mean \"" + *match + "\"?)";
  if (candidates.empty()) return " (" + std::string(noneText) + ")";
  constexpr size_t kMaxListed = 20;
  std::vector<std::string> shown(candidates.begin(),
                                 candidates.begin() + std::min(candidates.size(), kMaxListed));
  std::string list = joinNames(shown);
  if (candidates.size() > kMaxListed) list += ", ...";
  return " (" + std::string(listIntro) + ": " + list + ")";
}

}  // namespace specula::api
