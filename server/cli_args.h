#pragma once
// Minimal argument parsing for the subcommands: positionals, `--flag value` and `--flag=value`.
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace specula::cli {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  // valueFlags take a value; switches do not. Anything else is a UsageError.
  Args(int argc, char** argv, int first, const std::vector<std::string>& valueFlags,
       const std::vector<std::string>& switches);
  const std::vector<std::string>& positional() const { return positional_; }
  std::optional<std::string> value(const std::string& flag) const;
  bool has(const std::string& flag) const;
  std::optional<long long> integer(const std::string& flag, long long lo, long long hi) const;

 private:
  std::vector<std::string> positional_;
  std::map<std::string, std::string> values_;
};

}  // namespace specula::cli
