// Faults: a client that hangs up frees its worker; kill -9 keeps every finished result byte for
// byte and reports the rest; the leftovers of a crash mid-write do not break a restart; a data
// dir that cannot exist, or writes that fail (RLIMIT_FSIZE: EFBIG), give clear errors and the
// server keeps serving; a scene whose Embree build exceeds --max-scene-memory-mb fails cleanly.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <thread>

#include "api/job_status.h"
#include "server/api_helpers.h"
#include "server/server_process.h"

namespace specula::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using std::chrono::seconds;
using Clock = std::chrono::steady_clock;

const std::vector<std::string> kBigSpp{"--max-spp", "65536"};

double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::vector<std::string> filesIn(const fs::path& dir, const std::string& extension) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == extension) out.push_back(e.path().filename().string());
  return out;
}

void writeFile(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// A flat n x n grid of 2 n^2 triangles, inline: 8 to 12 MiB of Embree memory at n = 200.
std::string gridMeshScene(int n) {
  json vertices = json::array(), indices = json::array();
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) vertices.push_back({double(i) / n - 0.5, double(j) / n - 0.5, 0.0});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      indices.push_back({a, b, d});
      indices.push_back({a, d, c});
    }
  return json{{"image", {{"width", 16}, {"height", 16}}},
              {"camera", {{"position", {0, 0, 2}}, {"look_at", {0, 0, 0}}}},
              {"objects", {{{"type", "mesh"}, {"vertices", vertices}, {"indices", indices}, {"material", {{"color", 0.5}}}}}},
              {"lights", {{{"type", "point"}, {"position", {0, 0, 3}}, {"intensity", 10}}}}}
      .dump();
}

int metric(httplib::Client& c, const std::string& line) {
  const std::string text = c.Get("/metrics")->body;
  const size_t at = text.find("\n" + line + " ");
  return at == std::string::npos ? -1 : std::stoi(text.substr(at + line.size() + 2));
}

TEST(ServerFaults, AHungUpSyncRenderFreesItsWorkerForTheNextJob) {
  ServerProcess server{ServerOptions{kBigSpp}};  // one worker
  auto c = server.client();
  {
    auto impatient = server.client(seconds(1));
    EXPECT_FALSE(impatient->Post("/v1/render", heavyScene(), "application/json"));  // hangs up after 1 s
  }
  const auto hungUp = Clock::now();
  const std::string next = postJob(*c, backgroundScene(8, 8))["id"];
  const json done = waitForState(*c, next, "succeeded", seconds(30));
  const double took = secondsSince(hungUp);
  EXPECT_EQ(done["state"], "succeeded") << done.dump();
  // The handler notices the hang-up within 100 ms and the render stops within a tile.
  EXPECT_LT(took, 5.0) << "the next job waited " << took << " s for the only worker";

  const json jobs = json::parse(c->Get("/v1/jobs")->body)["jobs"];
  ASSERT_EQ(jobs.size(), 2u);
  const json& abandoned = jobs[0];
  EXPECT_EQ(abandoned["state"], "canceled") << abandoned.dump();
  EXPECT_EQ(abandoned["error"]["reason"], "client_disconnected");
  // The same worker: the next job started only once the abandoned one had stopped.
  const auto finished = api::parseTimestamp(abandoned["finished_at"].get<std::string>());
  const auto started = api::parseTimestamp(done["started_at"].get<std::string>());
  ASSERT_TRUE(finished && started);
  EXPECT_GE(*started, *finished - 0.002);
  EXPECT_EQ(metric(*c, "specula_jobs_running"), 0);
  EXPECT_EQ(metric(*c, "specula_queue_depth"), 0);
}

TEST(ServerFaults, KillNineKeepsEveryFinishedImageByteForByteAndReportsTheRest) {
  const TempDir data("kill9");
  const fs::path jobsDir = data.path() / "jobs";
  std::vector<std::string> finished, images, lost;
  {
    ServerProcess server({{"--max-spp", "65536", "--workers", "2"}, {}, data.path()});
    auto c = server.client();
    for (int i = 0; i < 4; ++i) finished.push_back(postJob(*c, heavyScene(12 + i, 10, 2 + i, 0.1 * i))["id"]);
    for (const auto& id : finished) {
      ASSERT_EQ(waitForState(*c, id, "succeeded")["state"], "succeeded");
      images.push_back(c->Get("/v1/jobs/" + id + "/image")->body);
    }
    for (int i = 0; i < 3; ++i) lost.push_back(postJob(*c, heavyScene())["id"]);  // two run, one waits
    waitForState(*c, lost[0], "running");
    waitForState(*c, lost[1], "running");
    EXPECT_EQ(getStatus(*c, lost[2])["state"], "queued");
    server.kill9();
  }
  EXPECT_EQ(filesIn(jobsDir, ".submitted").size(), 3u);  // the markers of the lost jobs

  {
    ServerProcess again({{}, {}, data.path()});
    auto c = again.client();
    for (size_t i = 0; i < finished.size(); ++i) {
      EXPECT_EQ(getStatus(*c, finished[i])["state"], "succeeded");
      const auto image = c->Get("/v1/jobs/" + finished[i] + "/image");
      ASSERT_EQ(image->status, 200);
      EXPECT_EQ(image->body, images[i]) << "job " << finished[i];
    }
    for (const auto& id : lost) {
      const json s = getStatus(*c, id);
      EXPECT_EQ(s["state"], "failed") << s.dump();
      EXPECT_EQ(s["error"]["reason"], "interrupted") << s.dump();
    }
    EXPECT_EQ(json::parse(c->Get("/v1/jobs")->body)["jobs"].size(), 7u);
    EXPECT_TRUE(filesIn(jobsDir, ".submitted").empty());
    EXPECT_TRUE(filesIn(jobsDir, ".tmp").empty());
    // It takes new work, and persists it.
    const std::string fresh = postJob(*c, backgroundScene(8, 8))["id"];
    EXPECT_EQ(waitForState(*c, fresh, "succeeded")["state"], "succeeded");
    finished.push_back(fresh);
    images.push_back(c->Get("/v1/jobs/" + fresh + "/image")->body);
    ASSERT_EQ(again.stop(), 0);
  }
  // A second restart sees the same: the interrupted verdict was saved, not re-derived.
  ServerProcess third({{}, {}, data.path()});
  auto c = third.client();
  for (size_t i = 0; i < finished.size(); ++i) EXPECT_EQ(c->Get("/v1/jobs/" + finished[i] + "/image")->body, images[i]);
  for (const auto& id : lost) EXPECT_EQ(getStatus(*c, id)["error"]["reason"], "interrupted");
}

TEST(ServerFaults, LeftoversOfACrashMidWriteDoNotBreakARestart) {
  const TempDir data("leftovers");
  const fs::path jobsDir = data.path() / "jobs";
  std::string good, image;
  {
    ServerProcess server({{}, {}, data.path()});
    auto c = server.client();
    good = postJob(*c, backgroundScene(8, 6, 0.3))["id"];
    waitForState(*c, good, "succeeded");
    image = c->Get("/v1/jobs/" + good + "/image")->body;
    server.kill9();
  }
  // What a crash in the middle of writeAtomic, or a file system that lost data, can leave.
  const std::string torn = "0123456789abcdef0123456789abcdef", empty = "fedcba9876543210fedcba9876543210";
  writeFile(jobsDir / (torn + ".png.tmp"), "\x89PNG\r\n");
  writeFile(jobsDir / (torn + ".json.tmp"), "{\"version\": 1, \"sta");
  writeFile(jobsDir / (empty + ".json"), "");
  writeFile(jobsDir / (torn + ".submitted"), "not json");

  ServerProcess again({{}, {}, data.path()});
  auto c = again.client();
  EXPECT_EQ(c->Get("/v1/jobs/" + good + "/image")->body, image);
  EXPECT_TRUE(filesIn(jobsDir, ".tmp").empty());
  EXPECT_EQ(c->Get("/v1/jobs/" + empty)->status, 404);
  EXPECT_EQ(c->Get("/v1/jobs/" + torn)->status, 404);
  EXPECT_NE(again.log().find("skipping stored job " + empty), std::string::npos) << again.log();
  EXPECT_NE(again.log().find("skipping stored job " + torn), std::string::npos) << again.log();
  const std::string fresh = postJob(*c, backgroundScene(8, 8))["id"];
  EXPECT_EQ(waitForState(*c, fresh, "succeeded")["state"], "succeeded");
}

TEST(ServerFaults, ADataDirThatCannotBeAFolderIsAClearStartupError) {
  const TempDir scratch("datafile");
  const fs::path file = scratch.path() / "plain-file";
  writeFile(file, "x");
  for (const fs::path& dir : {file, file / "below"}) {
    const CommandResult r = runSpecula({"serve", "--port", "0", "--data-dir", dir.string()});
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("specula serve: --data-dir: cannot create " + (dir / "jobs").string() + ": Not a directory"),
              std::string::npos)
        << r.output;
  }
}

// We run as root, so permissions stop nothing; RLIMIT_FSIZE makes the kernel fail writes past a
// size with EFBIG (the server ignores SIGXFSZ), which is what a full disk looks like to write(2).
void limitFileSize(pid_t pid, rlim_t bytes) {
  const rlimit limit{bytes, bytes};
  ASSERT_EQ(::prlimit(pid, RLIMIT_FSIZE, &limit, nullptr), 0) << std::strerror(errno);
}

TEST(ServerFaults, WritesThatFailGiveClearErrorsAndTheServerKeepsServing) {
  const TempDir data("efbig");
  const fs::path jobsDir = data.path() / "jobs";
  // The big image's PNG is about 180 KiB (noisy soft shadows); status records, the small image and
  // the log (the same limit applies to it: every status poll adds an access line of ~600 bytes, so
  // this test polls slowly, whatever the build's speed) stay under.
  constexpr rlim_t kLimit = 96 << 10;
  const std::string big = heavyScene(1024, 1024, 1), small = backgroundScene(8, 8, 0.25);
  const auto waitSlowly = [](httplib::Client& c, const std::string& id) {
    return waitFor(c, id, isFinished, seconds(120), std::chrono::milliseconds(250));
  };
  std::string unsaved, saved, savedImage;
  {
    ServerProcess server({{}, {}, data.path()});
    auto c = server.client();
    limitFileSize(server.pid(), kLimit);

    unsaved = postJob(*c, big)["id"];
    const json s = waitSlowly(*c, unsaved);
    EXPECT_EQ(s["state"], "succeeded") << s.dump();
    ASSERT_TRUE(s.contains("storage_error")) << s.dump();
    EXPECT_NE(s["storage_error"].get<std::string>().find("File too large"), std::string::npos) << s.dump();
    const auto image = c->Get("/v1/jobs/" + unsaved + "/image");  // still served, from memory
    ASSERT_EQ(image->status, 200);
    EXPECT_GT(image->body.size(), size_t(kLimit));
    EXPECT_NE(server.log().find("cannot persist job " + unsaved), std::string::npos) << server.log();
    EXPECT_EQ(metric(*c, "specula_storage_errors_total"), 1);

    saved = postJob(*c, small)["id"];
    const json t = waitSlowly(*c, saved);
    EXPECT_EQ(t["state"], "succeeded") << t.dump();
    EXPECT_FALSE(t.contains("storage_error")) << t.dump();
    savedImage = c->Get("/v1/jobs/" + saved + "/image")->body;
    EXPECT_TRUE(fs::exists(jobsDir / (saved + ".png")));

    // Not even a status record fits: new jobs are refused with a clear 503, nothing is half-written.
    limitFileSize(server.pid(), 100);
    for (const char* path : {"/v1/jobs", "/v1/render"}) {
      const auto res = c->Post(path, small, "application/json");
      ASSERT_TRUE(res);
      EXPECT_EQ(res->status, 503) << res->body;
      EXPECT_FALSE(res->get_header_value("Retry-After").empty());
      const json p = json::parse(res->body);
      EXPECT_EQ(p["type"], "https://specula.dev/problems/storage-unavailable");
      EXPECT_NE(p["detail"].get<std::string>().find("File too large"), std::string::npos) << res->body;
    }
    EXPECT_EQ(c->Get("/healthz")->status, 200);
    EXPECT_EQ(c->Get("/v1/jobs/" + saved + "/image")->body, savedImage);
    EXPECT_TRUE(filesIn(jobsDir, ".tmp").empty());
    EXPECT_EQ(json::parse(c->Get("/v1/jobs")->body)["jobs"].size(), 2u);
    server.kill9();
  }
  // A restart without the limit: the unsaved job is reported, the saved one is intact.
  ServerProcess again({{}, {}, data.path()});
  auto c = again.client();
  const json s = getStatus(*c, unsaved);
  EXPECT_EQ(s["state"], "failed") << s.dump();
  EXPECT_EQ(s["error"]["reason"], "interrupted");
  EXPECT_EQ(c->Get("/v1/jobs/" + saved + "/image")->body, savedImage);
  EXPECT_EQ(json::parse(c->Get("/v1/jobs")->body)["jobs"].size(), 2u);
}

TEST(ServerFaults, ASceneOverTheMemoryCapFailsCleanlyAndTheNextJobWorks) {
  const std::string big = gridMeshScene(200);  // 80000 triangles, 2.8 MB of JSON
  ServerProcess server({{"--max-scene-memory-mb", "2"}});
  auto c = server.client();
  const std::string id = postJob(*c, big)["id"];
  const json s = waitFor(*c, id, isFinished);
  EXPECT_EQ(s["state"], "failed") << s.dump();
  EXPECT_EQ(s["error"]["reason"], "memory_limit") << s.dump();
  EXPECT_NE(s["error"]["message"].get<std::string>().find("the scene needs more than 2.0 MiB of memory to build"),
            std::string::npos)
      << s.dump();
  const auto sync = c->Post("/v1/render", big, "application/json");
  ASSERT_TRUE(sync);
  EXPECT_EQ(sync->status, 413);
  EXPECT_EQ(json::parse(sync->body)["type"], "https://specula.dev/problems/scene-too-large") << sync->body;
  EXPECT_EQ(json::parse(sync->body)["reason"], "memory_limit") << sync->body;

  EXPECT_EQ(c->Get("/healthz")->status, 200);
  const std::string next = postJob(*c, heavyScene(16, 16, 4))["id"];
  EXPECT_EQ(waitForState(*c, next, "succeeded")["state"], "succeeded");
  EXPECT_NE(server.log().find("scene memory 2 MiB"), std::string::npos);

  // The CLI: the same cap fails the same scene with exit code 1; a cap it fits under renders.
  const TempDir scratch("memcap");
  const fs::path scene = scratch.path() / "grid.json", out = scratch.path() / "grid.png";
  writeFile(scene, big);
  const CommandResult capped =
      runSpecula({"render", scene.string(), "-o", out.string(), "--quiet", "--max-scene-memory-mb", "2"});
  EXPECT_EQ(capped.code, 1) << capped.output;
  EXPECT_NE(capped.output.find("needs more than 2.0 MiB"), std::string::npos) << capped.output;
  const CommandResult roomy =
      runSpecula({"render", scene.string(), "-o", out.string(), "--quiet", "--max-scene-memory-mb", "64"});
  EXPECT_EQ(roomy.code, 0) << roomy.output;
}

}  // namespace
}  // namespace specula::test
