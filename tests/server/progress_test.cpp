// Long jobs while they run: cancel (running and queued), the partial preview, the event stream,
// the hard time limit, and a synchronous render whose client hangs up.
#include <gtest/gtest.h>

#include <sstream>

#include "server/api_helpers.h"
#include "server/server_process.h"

namespace specula::test {
namespace {

using nlohmann::json;
using std::chrono::seconds;

const std::vector<std::string> kBigSpp = {"--max-spp", "65536"};

TEST(ServerProgress, CancelStopsARunningJobQuickly) {
  ServerProcess server{ServerOptions{kBigSpp}};
  auto c = server.client();
  const std::string id = postJob(*c, heavyScene())["id"];
  ASSERT_EQ(waitFor(*c, id, [](const json& s) { return s["progress"]["samples_done"] > 0 || isFinished(s); })["state"],
            "running");

  const auto cancel = c->Post("/v1/jobs/" + id + "/cancel");
  ASSERT_TRUE(cancel);
  EXPECT_EQ(cancel->status, 202) << cancel->body;
  // Uncanceled this job runs for minutes; canceled it stops within one tile of work.
  const json s = waitForState(*c, id, "canceled", seconds(15));
  ASSERT_EQ(s["state"], "canceled") << s.dump();
  EXPECT_EQ(s["error"]["reason"], "canceled");
  EXPECT_LT(s["progress"]["fraction"].get<double>(), 0.5);

  const auto image = c->Get("/v1/jobs/" + id + "/image");
  EXPECT_EQ(image->status, 409);
  EXPECT_EQ(json::parse(image->body)["type"], "https://specula.dev/problems/no-image");
  const auto again = c->Post("/v1/jobs/" + id + "/cancel");
  EXPECT_EQ(again->status, 409);
  EXPECT_EQ(json::parse(again->body)["type"], "https://specula.dev/problems/job-finished");
}

TEST(ServerProgress, CancelOfAQueuedJobIsImmediateAndTheQueueMovesOn) {
  ServerProcess server{ServerOptions{kBigSpp}};
  auto c = server.client();
  const std::string running = postJob(*c, heavyScene())["id"];
  const json queued = postJob(*c, backgroundScene(8, 8));
  const std::string waiting = queued["id"];
  waitForState(*c, running, "running");
  EXPECT_EQ(getStatus(*c, waiting)["queue_position"], 1);

  const auto cancel = c->Post("/v1/jobs/" + waiting + "/cancel");
  ASSERT_EQ(cancel->status, 202);
  EXPECT_EQ(json::parse(cancel->body)["state"], "canceled");  // never started: nothing to wait for

  const std::string next = postJob(*c, backgroundScene(8, 8))["id"];
  c->Post("/v1/jobs/" + running + "/cancel");
  EXPECT_EQ(waitForState(*c, next, "succeeded")["state"], "succeeded");
  EXPECT_EQ(getStatus(*c, running)["state"], "canceled");
}

TEST(ServerProgress, PartialPreviewWhileRunning) {
  ServerProcess server{ServerOptions{kBigSpp}};
  auto c = server.client();
  const std::string id = postJob(*c, heavyScene(48, 32))["id"];
  // Once the first pass is in, every pixel has a sample.
  const json s = waitFor(*c, id, [](const json& st) {
    return st["progress"]["samples_done"].get<long long>() >= 48 * 32 || isFinished(st);
  });
  ASSERT_EQ(s["state"], "running");

  const auto notReady = c->Get("/v1/jobs/" + id + "/image");
  ASSERT_EQ(notReady->status, 409);
  EXPECT_EQ(json::parse(notReady->body)["type"], "https://specula.dev/problems/image-not-ready");

  const auto preview = c->Get("/v1/jobs/" + id + "/image?partial=1");
  ASSERT_TRUE(preview);
  ASSERT_EQ(preview->status, 200) << preview->body;
  EXPECT_EQ(preview->get_header_value("X-Specula-Partial"), "true");
  const FloatImage img = decodeBody(preview->body);
  ASSERT_EQ(img.width, 48);
  ASSERT_EQ(img.height, 32);
  EXPECT_EQ(pixel8(img, 0, 0), 188);      // a corner: background 0.5
  EXPECT_GT(pixel8(img, 24, 10), 0);      // the lit top of the sphere

  const auto exr = c->Get("/v1/jobs/" + id + "/image?partial=1", {{"Accept", "image/x-exr"}});
  ASSERT_EQ(exr->status, 200);
  EXPECT_FLOAT_EQ(decodeBody(exr->body).at(0, 0).x, 0.5f);
  EXPECT_EQ(c->Get("/v1/jobs/" + id + "/image?partial=maybe")->status, 400);
  c->Post("/v1/jobs/" + id + "/cancel");
}

struct Event {
  std::string name;
  json data;
};

std::vector<Event> parseEvents(const std::string& stream) {
  std::vector<Event> events;
  std::istringstream in(stream);
  std::string line;
  Event current;
  while (std::getline(in, line)) {
    if (line.empty()) {
      if (!current.name.empty()) events.push_back(current);
      current = {};
    } else if (line.rfind("event: ", 0) == 0) {
      current.name = line.substr(7);
    } else if (line.rfind("data: ", 0) == 0) {
      current.data = json::parse(line.substr(6));
    }
  }
  return events;
}

TEST(ServerProgress, EventStreamReportsMonotoneProgressAndEnds) {
  ServerProcess server;
  auto c = server.client();
  const std::string id = postJob(*c, heavyScene(32, 32, 1024))["id"];  // a second or two of work
  std::string stream;
  const auto res = c->Get("/v1/jobs/" + id + "/events", [&](const char* data, size_t n) {
    stream.append(data, n);
    return true;
  });
  ASSERT_TRUE(res) << httplib::to_string(res.error());  // returns only because the server ended the stream
  EXPECT_EQ(res->get_header_value("Content-Type"), "text/event-stream");
  const std::vector<Event> events = parseEvents(stream);
  ASSERT_GE(events.size(), 2u) << stream;
  EXPECT_EQ(events.back().name, "done");
  EXPECT_EQ(events.back().data["state"], "succeeded");
  double last = 0;
  for (const Event& e : events) {
    EXPECT_EQ(e.data["id"], id);
    const double f = e.data["progress"]["fraction"];
    EXPECT_GE(f, last) << stream;
    last = f;
  }
  EXPECT_EQ(last, 1.0);
  for (size_t i = 0; i + 1 < events.size(); ++i) EXPECT_EQ(events[i].name, "status");
}

TEST(ServerProgress, HardTimeLimitFailsTheJob) {
  ServerProcess server({{"--max-spp", "65536", "--job-time-limit", "0.5"}});
  auto c = server.client();
  const std::string id = postJob(*c, heavyScene())["id"];
  const json s = waitFor(*c, id, isFinished, seconds(20));
  EXPECT_EQ(s["state"], "failed") << s.dump();
  EXPECT_EQ(s["error"]["reason"], "time_limit");
  EXPECT_NE(s["error"]["message"].get<std::string>().find("time limit exceeded"), std::string::npos);
}

TEST(ServerProgress, SyncRenderIsCanceledWhenTheClientHangsUp) {
  ServerProcess server{ServerOptions{kBigSpp}};
  {
    auto impatient = server.client(seconds(1));
    const auto res = impatient->Post("/v1/render", heavyScene(), "application/json");
    EXPECT_FALSE(res);  // gave up after a second; the client closes its socket
  }
  auto c = server.client();
  const json jobs = json::parse(c->Get("/v1/jobs")->body)["jobs"];
  ASSERT_EQ(jobs.size(), 1u);
  const json s = waitFor(*c, jobs[0]["id"], isFinished, seconds(15));
  EXPECT_EQ(s["state"], "canceled") << s.dump();
  EXPECT_EQ(s["error"]["reason"], "client_disconnected");
}

}  // namespace
}  // namespace specula::test
