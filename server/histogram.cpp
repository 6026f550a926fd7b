#include "server/histogram.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace specula::server {

Histogram::Histogram(std::vector<double> upperBounds) : bounds_(std::move(upperBounds)), counts_(bounds_.size() + 1, 0) {
  for (size_t i = 0; i < bounds_.size(); ++i)
    if (!std::isfinite(bounds_[i]) || (i > 0 && bounds_[i] <= bounds_[i - 1]))
      throw std::invalid_argument("histogram bounds must be finite and strictly ascending");
}

void Histogram::observe(double value) {
  // The first bound >= value: `le` is inclusive.
  const size_t i = size_t(std::lower_bound(bounds_.begin(), bounds_.end(), value) - bounds_.begin());
  ++counts_[i];
  ++count_;
  sum_ += value;
}

std::vector<uint64_t> Histogram::cumulativeCounts() const {
  std::vector<uint64_t> out(counts_.size());
  uint64_t running = 0;
  for (size_t i = 0; i < counts_.size(); ++i) out[i] = running += counts_[i];
  return out;
}

std::string formatBound(double bound) {
  std::ostringstream o;
  o.precision(15);
  o << bound;
  return o.str();
}

void Histogram::write(std::ostream& o, const std::string& name, const std::string& labels) const {
  const std::string prefix = labels.empty() ? "" : labels + ",";
  const std::vector<uint64_t> cumulative = cumulativeCounts();
  for (size_t i = 0; i < bounds_.size(); ++i)
    o << name << "_bucket{" << prefix << "le=\"" << formatBound(bounds_[i]) << "\"} " << cumulative[i] << '\n';
  o << name << "_bucket{" << prefix << "le=\"+Inf\"} " << cumulative.back() << '\n';
  const std::string braces = labels.empty() ? "" : "{" + labels + "}";
  o << name << "_sum" << braces << ' ' << formatBound(sum_) << '\n';
  o << name << "_count" << braces << ' ' << count_ << '\n';
}

}  // namespace specula::server
