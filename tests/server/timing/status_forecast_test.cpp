// What a job's status promises about time, against the clock: the ETA of a steady render at 25,
// 50 and 75% against the time that really was left; an adaptive job's fraction measuring the way
// to its target; a queued job's expected start against when it started. The renders are sized
// from a calibration run, so each lasts a few seconds on any machine and under any sanitizer.
// These tests run alone (RUN_SERIAL): another test's load would change the rate mid-render. The
// 30% bound is the normal build's; sanitizer builds check the same with 50%.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "api/job_status.h"
#include "server/api_helpers.h"
#include "server/server_process.h"
#include "support/sanitized_build.h"

namespace specula::test {
namespace {

using nlohmann::json;
using std::chrono::milliseconds;

double wallNow() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }

// The stated bound is for the normal build; under a sanitizer (which slows threads, allocation and
// system calls unevenly, so a render's rate drifts more) the tests check the same things looser.
const double kTolerance = kSanitizedBuild ? 0.5 : 0.3;

const ServerOptions kOneWorker{{"--workers", "1", "--threads", "2", "--max-spp", "65536"}};

struct Poll {
  double at;  // client wall time (same clock as the server's timestamps)
  json status;
};

// Polls every 40 ms until the job finishes; every status seen, in order.
std::vector<Poll> follow(httplib::Client& c, const std::string& id, double limitS = 120) {
  std::vector<Poll> polls;
  const double end = wallNow() + limitS;
  while (wallNow() < end) {
    const double at = wallNow();
    json s = getStatus(c, id);
    polls.push_back({at, s});
    if (isFinished(s)) break;
    std::this_thread::sleep_for(milliseconds(40));
  }
  return polls;
}

double finishedAt(const json& s) { return *api::parseTimestamp(s["finished_at"].get<std::string>()); }

// The spp at which heavyScene(64, 64) renders for about `seconds` here.
int calibratedSpp(httplib::Client& c, double seconds) {
  const std::string id = postJob(c, heavyScene(64, 64, 16))["id"];
  const json s = waitForState(c, id, "succeeded");
  const double perSpp = std::max(1e-4, s["result"]["render_seconds"].get<double>() / 16.0);
  return std::clamp(int(seconds / perSpp), 16, 65536);
}

TEST(StatusForecast, EtaOfASteadyRenderIsWithinThirtyPercentOfTheTimeLeft) {
  ServerProcess server{kOneWorker};
  auto c = server.client();
  const int spp = calibratedSpp(*c, 5.0);
  const std::string id = postJob(*c, heavyScene(64, 64, spp))["id"];
  const std::vector<Poll> polls = follow(*c, id);
  const json& last = polls.back().status;
  ASSERT_EQ(last["state"], "succeeded") << last.dump();
  const double end = finishedAt(last);
  EXPECT_EQ(last["progress"]["eta_s"], 0.0);
  for (double mark : {0.25, 0.5, 0.75}) {
    const auto at = std::find_if(polls.begin(), polls.end(), [&](const Poll& p) {
      return p.status["state"] == "running" && p.status["progress"]["fraction"].get<double>() >= mark;
    });
    ASSERT_NE(at, polls.end()) << "never saw " << mark;
    const json& eta = at->status["progress"]["eta_s"];
    ASSERT_TRUE(eta.is_number()) << at->status.dump();
    const double left = end - at->at;
    SCOPED_TRACE("at " + std::to_string(mark) + ": eta " + std::to_string(eta.get<double>()) + " s, left " +
                 std::to_string(left) + " s");
    std::printf("steady render at %.0f%%: eta_s %.2f, time left %.2f\n", 100 * mark, eta.get<double>(), left);
    EXPECT_NEAR(eta.get<double>(), left, kTolerance * left);
  }
  // Never claimed before anything was timed, and only counting down towards the end.
  for (const Poll& p : polls)
    if (p.status["state"] == "running" && p.status["progress"]["samples_done"] == 0) {
      EXPECT_TRUE(p.status["progress"]["eta_s"].is_null()) << p.status.dump();
    }
}

TEST(StatusForecast, AdaptiveJobsFractionMeasuresTheWayToTheTarget) {
  ServerProcess server{kOneWorker};
  auto c = server.client();
  // A soft shadow: most pixels converge early, the penumbra goes on. spp is the cap only. 320x240:
  // at 160x120 the render took 0.49 s on the CI machine once samples got cheaper, too short to judge.
  json scene = json::parse(heavyScene(320, 240, 4096));
  scene["render"]["target_error"] = 0.02;
  scene["render"]["light_samples"] = 1;
  scene["render"]["light_sampling"] = "area";
  scene["objects"].push_back({{"type", "plane"}, {"point", {0, -1.2, 0}}, {"normal", {0, 1, 0}}, {"material", {{"color", 0.6}}}});
  scene["camera"] = {{"position", {0, 3, 6}}, {"look_at", {0, -0.5, 0}}, {"fov_deg", 45}};
  const std::string id = postJob(*c, scene.dump())["id"];
  const std::vector<Poll> polls = follow(*c, id);
  const json& last = polls.back().status;
  ASSERT_EQ(last["state"], "succeeded") << last.dump();
  EXPECT_EQ(last["progress"]["fraction"], 1.0);
  const int64_t planned = int64_t(320) * 240 * 4096;
  EXPECT_LT(last["result"]["samples"].get<int64_t>(), planned / 4) << "the target, not spp, ends this render";
  double previous = 0;
  for (const Poll& p : polls) {
    const double f = p.status["progress"]["fraction"].get<double>();
    EXPECT_GE(f, previous);
    previous = f;
    // 1 once the render has stopped (the image may still be encoding), not before.
    if (p.status["state"] == "running" && p.status["progress"]["samples_done"] != p.status["progress"]["samples_planned"]) {
      EXPECT_LT(f, 1.0) << p.status.dump();
    }
  }
  // Halfway through in time, the fraction says so (it would be under 25% if it counted spp).
  const double start = polls.front().at, end = finishedAt(last);
  ASSERT_GT(end - start, 0.5) << "too short a render to judge";
  const auto mid = std::find_if(polls.begin(), polls.end(), [&](const Poll& p) { return p.at >= 0.5 * (start + end); });
  ASSERT_NE(mid, polls.end());
  const double f = mid->status["progress"]["fraction"].get<double>();
  std::printf("adaptive job at half its duration (%.2f s): fraction %.3f, %lld of %lld samples\n", 0.5 * (end - start), f,
              static_cast<long long>(last["result"]["samples"].get<int64_t>()), static_cast<long long>(planned));
  EXPECT_GT(f, 0.25) << mid->status.dump();
  EXPECT_LT(f, 0.9) << mid->status.dump();
  EXPECT_TRUE(mid->status["progress"]["eta_s"].is_number()) << mid->status.dump();
}

TEST(StatusForecast, QueuedJobSaysWhenItWillStart) {
  ServerProcess server{kOneWorker};
  auto c = server.client();
  const int spp = calibratedSpp(*c, 3.0);
  // One job of the same size first: the server learns its cost per sample from finished jobs, and
  // a small job's is higher (the first passes are short and each starts its threads anew).
  waitForState(*c, postJob(*c, heavyScene(64, 64, spp))["id"], "succeeded", std::chrono::seconds(120));
  const std::string first = postJob(*c, heavyScene(64, 64, spp))["id"];
  const std::string second = postJob(*c, heavyScene(64, 64, spp))["id"];
  const std::string third = postJob(*c, backgroundScene(8, 8))["id"];
  waitForState(*c, first, "running");
  // Ask the queued ones once the running job is a quarter done (its ETA is checked from there on
  // by the steady-render test; the very first estimates, before the passes grow, run long).
  waitFor(*c, first, [](const json& s) {
    return (s["progress"]["eta_s"].is_number() && s["progress"]["fraction"].get<double>() >= 0.25) || isFinished(s);
  });
  const double asked = wallNow();
  const json s2 = getStatus(*c, second), s3 = getStatus(*c, third);
  ASSERT_EQ(s2["state"], "queued");
  EXPECT_EQ(s2["queue_position"], 1);
  EXPECT_EQ(s3["queue_position"], 2);
  ASSERT_TRUE(s2["queue_eta_s"].is_number()) << s2.dump();
  ASSERT_TRUE(s3["queue_eta_s"].is_number()) << s3.dump();
  EXPECT_TRUE(s2["progress"]["eta_s"].is_null());
  const json done2 = waitForState(*c, second, "succeeded", std::chrono::seconds(120));
  const json done3 = waitForState(*c, third, "succeeded", std::chrono::seconds(120));
  const double started2 = *api::parseTimestamp(done2["started_at"].get<std::string>()) - asked;
  const double started3 = *api::parseTimestamp(done3["started_at"].get<std::string>()) - asked;
  std::printf("queued: queue_eta_s %.2f / %.2f, started after %.2f / %.2f s\n", s2["queue_eta_s"].get<double>(),
              s3["queue_eta_s"].get<double>(), started2, started3);
  EXPECT_NEAR(s2["queue_eta_s"].get<double>(), started2, kTolerance * started2);
  EXPECT_NEAR(s3["queue_eta_s"].get<double>(), started3, kTolerance * started3);
}

}  // namespace
}  // namespace specula::test
