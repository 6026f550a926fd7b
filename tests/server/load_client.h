#pragma once
// A bounded load run against a real `specula serve` on loopback: `connections` client threads,
// each with its own keep-alive connection, submit small jobs (a few distinct scenes whose images
// are known), poll them, cancel a fraction and fetch every finished image, while the server's
// memory is sampled from /proc. What it checks is in LoadReport::violations: every broken
// guarantee, one line each. Used by the server test (a short run) and tests/bench/load_test
// (any length).
#include <cstddef>
#include <string>
#include <vector>

namespace specula::test {

struct LoadSettings {
  int connections = 16;
  double seconds = 20;       // submitting stops after this; outstanding jobs are then finished
  int workers = 2;           // --workers
  int queue = 6;             // --queue
  int inFlightPerConnection = 2;  // jobs a connection keeps outstanding
  double cancelFraction = 0.1;
  int size = 32;             // width = height
  int spp = 4;
  double rssLimitMb = 0;     // > 0: a peak RSS (VmHWM) above this is a violation
};

struct LoadReport {
  int accepted = 0, succeeded = 0, canceled = 0, failed = 0;
  int rejected429 = 0;
  int cancelRequests = 0;
  double seconds = 0;        // first submit to last job finished
  double jobsPerS = 0;       // finished jobs per second
  double submitP50Ms = 0, submitP99Ms = 0;  // POST /v1/jobs round trip (202s)
  double endToEndP50Ms = 0, endToEndP99Ms = 0;  // POST sent -> succeeded seen -> image fetched
  double startRssMb = 0, peakRssMb = 0, endRssMb = 0;  // server VmRSS at start, VmHWM, VmRSS at end
  std::vector<std::string> violations;

  std::string summary() const;
};

// Starts the server (its log goes into a violation if it dies), runs, stops it.
LoadReport runLoad(const LoadSettings& settings);

}  // namespace specula::test
