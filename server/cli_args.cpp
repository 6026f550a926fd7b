#include "server/cli_args.h"

#include <algorithm>

namespace specula::cli {

Args::Args(int argc, char** argv, int first, const std::vector<std::string>& valueFlags,
           const std::vector<std::string>& switches) {
  auto contains = [](const std::vector<std::string>& v, const std::string& s) {
    return std::find(v.begin(), v.end(), s) != v.end();
  };
  for (int i = first; i < argc; ++i) {
    std::string a = argv[i];
    if (a.size() < 2 || a[0] != '-') {
      positional_.push_back(a);
      continue;
    }
    std::string name = a, val;
    bool hasVal = false;
    if (const auto eq = a.find('='); eq != std::string::npos) {
      name = a.substr(0, eq);
      val = a.substr(eq + 1);
      hasVal = true;
    }
    if (contains(switches, name) && !hasVal) {
      values_[name] = "";
    } else if (contains(valueFlags, name)) {
      if (!hasVal) {
        if (i + 1 >= argc) throw UsageError(name + " needs a value");
        val = argv[++i];
      }
      values_[name] = val;
    } else {
      throw UsageError("unknown option " + name);
    }
  }
}

std::optional<std::string> Args::value(const std::string& flag) const {
  const auto it = values_.find(flag);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

bool Args::has(const std::string& flag) const { return values_.count(flag) > 0; }

std::optional<long long> Args::integer(const std::string& flag, long long lo, long long hi) const {
  const auto v = value(flag);
  if (!v) return std::nullopt;
  size_t used = 0;
  long long n = 0;
  try {
    n = std::stoll(*v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v->size() || v->empty())
    throw UsageError(flag + " must be an integer, got \"" + *v + "\"");
  if (n < lo || n > hi)
    throw UsageError(flag + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + *v);
  return n;
}

}  // namespace specula::cli
