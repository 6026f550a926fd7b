#include "server/queue_forecast.h"

#include <algorithm>
#include <functional>
#include <queue>

namespace specula::server {

std::optional<double> queueStartEta(int workers, const std::vector<std::optional<double>>& runningLeftS,
                                    const std::vector<std::optional<double>>& aheadS) {
  if (workers < 1) return std::nullopt;
  std::priority_queue<double, std::vector<double>, std::greater<double>> freeAt;  // earliest first
  for (const auto& left : runningLeftS) {
    if (!left) return std::nullopt;
    freeAt.push(std::max(0.0, *left));
  }
  while (int(freeAt.size()) < workers) freeAt.push(0.0);
  for (const auto& d : aheadS) {
    if (!d) return std::nullopt;
    const double start = freeAt.top();
    freeAt.pop();
    freeAt.push(start + std::max(0.0, *d));
  }
  return freeAt.top();
}

}  // namespace specula::server
