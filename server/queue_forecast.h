#pragma once
// When a queued job will start: the jobs ahead of it are handed to the workers in queue order,
// each to the worker that is free first (as JobQueue does), from the running jobs' time left.
#include <optional>
#include <vector>

namespace specula::server {

// workers: the pool size; runningLeftS: seconds left of each running job (at most `workers`);
// aheadS: the expected duration of each job waiting ahead, in queue order. nullopt (unknown) when
// any time it depends on is unknown.
std::optional<double> queueStartEta(int workers, const std::vector<std::optional<double>>& runningLeftS,
                                    const std::vector<std::optional<double>>& aheadS);

}  // namespace specula::server
