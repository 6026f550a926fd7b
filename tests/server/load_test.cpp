// Load: 16 connections submit, poll, cancel and fetch small jobs for 20 s against a server with a
// small queue (2 workers + 6 waiting). No job is lost or duplicated, every image is the reference's
// bytes, every 429 carries Retry-After and comes only when the queue is full, memory stays bounded.
// tests/bench/load_test runs the same for longer and prints the figures.
#include <gtest/gtest.h>

#include <iostream>

#include "server/load_client.h"
#include "support/sanitized_build.h"

namespace specula::test {
namespace {

// Sanitizers keep shadow memory and (ASan) a 256 MiB quarantine of freed blocks, and run the
// server several times slower: there the bound is on growth-free operation at their footprint,
// and the run is shorter.
constexpr bool kSanitized = kSanitizedBuild;

TEST(ServerLoad, ManyConnectionsLoseNoJobAndHonourTheQueueBound) {
  LoadSettings s;
  s.seconds = kSanitized ? 12 : 20;
  s.rssLimitMb = kSanitized ? 2048 : 256;
  const LoadReport r = runLoad(s);
  std::cout << "load: " << r.summary() << "\n";
  for (const std::string& v : r.violations) ADD_FAILURE() << v;
  EXPECT_GT(r.succeeded, kSanitized ? 10 : 100);  // the run did real work
  EXPECT_GT(r.rejected429, 0);  // and pushed the queue to its bound
  EXPECT_GT(r.cancelRequests, 0);
  EXPECT_EQ(r.failed, 0);
}

}  // namespace
}  // namespace specula::test
