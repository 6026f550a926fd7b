#pragma once
// A Prometheus histogram: counts of observations at or below each upper bound (`le`), their sum
// and their count. Not synchronised: its owner (Metrics) holds the lock.
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace specula::server {

class Histogram {
 public:
  explicit Histogram(std::vector<double> upperBounds);  // finite, strictly ascending; +Inf is implied

  void observe(double value);

  const std::vector<double>& upperBounds() const { return bounds_; }
  // Per bound, then +Inf: observations <= it (cumulative, as exposed); the last equals count().
  std::vector<uint64_t> cumulativeCounts() const;
  uint64_t count() const { return count_; }
  double sum() const { return sum_; }

  // NAME_bucket{LABELS,le="..."} per bound and +Inf, NAME_sum{LABELS}, NAME_count{LABELS}.
  // `labels` is the inside of the braces (`route="/v1/jobs",method="GET"`), or empty.
  void write(std::ostream& o, const std::string& name, const std::string& labels) const;

 private:
  std::vector<double> bounds_;
  std::vector<uint64_t> counts_;  // per bucket, not cumulative; the last is above every bound
  uint64_t count_ = 0;
  double sum_ = 0;
};

// The `le` label of a bound as Prometheus's client libraries write it: 0.005, 1, 2.5, 60.
std::string formatBound(double bound);

}  // namespace specula::server
