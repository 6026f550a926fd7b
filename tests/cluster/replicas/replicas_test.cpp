// Cluster mode end to end: replicas of `specula serve --cluster` on one PostgreSQL, against the
// known answer of `specula render` on one machine (byte for byte), through kill -9, SIGSTOP,
// cancels on another replica, Idempotency-Keys sent to two replicas, the queue bound, a hundred
// jobs spread over three replicas, and a restart of the database.
#include <signal.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <iterator>
#include <set>
#include <thread>

#include "api/base64.h"
#include "cluster/replicas/replica_cluster.h"
#include "server/api_helpers.h"

namespace specula::test {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using std::chrono::seconds;

std::string render(ServerProcess& r, const std::string& scene, const std::string& accept = "image/png") {
  const auto res = r.client(seconds(120))->Post("/v1/render", {{"Accept", accept}}, scene, "application/json");
  if (!res) return "no answer";
  if (res->status != 200) return "status " + std::to_string(res->status) + ": " + res->body;
  return res->body;
}

std::string imageOf(ServerProcess& r, const std::string& id) {
  const auto res = r.client()->Get("/v1/jobs/" + id + "/image");
  return res && res->status == 200 ? res->body : "no image";
}

// A soft-shadow frame of several seconds' work on one thread, in many pieces.
std::string longScene(int spp = 48) {
  nlohmann::ordered_json doc = nlohmann::ordered_json::parse(bundledScene("soft_shadows.json", spp));
  doc["image"]["width"] = 320;
  doc["image"]["height"] = 240;
  return doc.dump();
}

// Waits until `pred()` or `limit`; whether it held.
bool eventually(const std::function<bool()>& pred, milliseconds limit) {
  const auto end = Clock::now() + limit;
  while (Clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(milliseconds(50));
  }
  return pred();
}

// The owner of some running render piece of the job, or "".
std::string runningOwner(cluster::PgConnection& db, const std::string& id, const std::string& notOwner = "") {
  const cluster::PgResult r = db.exec(
      "SELECT owner FROM specula_pieces WHERE job_id = $1 AND kind = 'render' AND state = 'running' AND owner <> $2 LIMIT 1",
      {id, notOwner});
  return r.rows() ? r.text(0, 0) : "";
}

ServerProcess* byPid(std::vector<std::unique_ptr<ServerProcess>>& rs, pid_t pid) {
  for (auto& r : rs)
    if (r->pid() == pid) return r.get();
  return nullptr;
}

// Stops `replica` (SIGSTOP) while it holds a running piece of job `id` as `owner`: a statement it
// had sent (a commit) still completes, so the piece is looked up once those have; stopped between
// two pieces, it is woken and stopped again. The piece's index and epoch, or idx -1 if it never
// was inside one in ten tries (the replica is left running then).
struct HeldPiece {
  int64_t idx = -1, epoch = -1;
};
HeldPiece stopInsideAPiece(cluster::PgConnection& db, ServerProcess& replica, const std::string& id,
                           const std::string& owner) {
  for (int attempt = 0; attempt < 10; ++attempt) {
    replica.signal(SIGSTOP);
    std::this_thread::sleep_for(milliseconds(300));
    const cluster::PgResult claim = db.exec(
        "SELECT idx, epoch FROM specula_pieces WHERE job_id = $1 AND owner = $2 AND state = 'running' LIMIT 1",
        {id, owner});
    if (claim.rows() == 1) return {claim.int64(0, 0), claim.int64(0, 1)};
    replica.signal(SIGCONT);
    std::this_thread::sleep_for(milliseconds(200));
  }
  return {};
}

class Cluster : public ReplicaCluster {};

// Three replicas cutting frames into pieces of 4096, 30000 and (one piece) 10^9 pixels: every
// bundled scene, submitted to each, gives the one-node image byte for byte, PNG and EXR.
TEST_F(Cluster, BundledScenesEqualTheOneNodeRenderAtEveryPieceSize) {
  std::vector<std::unique_ptr<ServerProcess>> rs;
  for (const char* pixels : {"4096", "30000", "1000000000"}) rs.push_back(replica({"--piece-pixels", pixels}));
  const std::pair<const char*, int> scenes[] = {{"soft_shadows.json", 4}, {"normal_maps.json", 2}, {"meshes.json", 2},
                                                {"magnifying_glass.json", 2}, {"two_mirrors.json", 1}};
  for (const auto& [name, spp] : scenes) {
    const std::string scene = bundledScene(name, spp);
    const std::string expected = oneNodeRender(scene);
    for (size_t i = 0; i < rs.size(); ++i) EXPECT_TRUE(render(*rs[i], scene) == expected) << name << " via replica " << i;
  }
  const std::string exr = bundledScene("soft_shadows.json", 2, "exr");
  const std::string expected = oneNodeRender(exr, "exr");
  for (size_t i = 0; i < rs.size(); ++i) EXPECT_TRUE(render(*rs[i], exr, "image/x-exr") == expected) << "EXR via replica " << i;
  double pieces = 0;
  for (auto& r : rs) pieces += metric(*r, "specula_cluster_pieces_committed_total");
  EXPECT_GT(pieces, 3.0 * 5 * 2) << "pieces committed over all replicas";
}

// Only the first replica has the scene's files; the other renders its pieces from the database.
// The same texture used by several jobs, whether named as a file or sent as a data URI, is stored
// once.
TEST_F(Cluster, FilesTravelThroughTheDatabaseAndAreStoredOnce) {
  const TempDir empty("no-assets");
  auto a = replica({"--piece-pixels", "4096"});
  auto b = replica({"--piece-pixels", "4096", "--assets-dir", empty.path().string()});
  const std::string byFile = bundledScene("normal_maps.json", 4);
  // The same scene with the brick texture inline: the file's bytes as a data URI.
  nlohmann::ordered_json doc = nlohmann::ordered_json::parse(byFile);
  std::ifstream png(std::string(SPECULA_SOURCE_DIR) + "/scenes/assets/bricks.png", std::ios::binary);
  const std::vector<unsigned char> bricks((std::istreambuf_iterator<char>(png)), std::istreambuf_iterator<char>());
  ASSERT_GT(bricks.size(), 1024u);
  doc["textures"]["bricks"] = {{"type", "image"}, {"data", "data:image/png;base64," + api::encodeBase64(bricks)}};
  const std::string byData = doc.dump();
  const std::string expected = oneNodeRender(byFile);
  EXPECT_TRUE(oneNodeRender(byData) == expected) << "the inline texture renders as the file does";
  EXPECT_TRUE(render(*a, byFile) == expected);
  EXPECT_TRUE(render(*a, byData) == expected);
  EXPECT_TRUE(render(*a, byData) == expected);
  EXPECT_GT(metric(*b, "specula_cluster_pieces_committed_total"), 0) << "the replica without the files rendered nothing";
  // b cannot accept the scene that names files: they are not in its asset folder.
  const auto refused = b->client()->Post("/v1/render", byFile, "application/json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 400);

  // Blobs: the three files, the data URI and the one image all three jobs made; each job links
  // its two normal maps, its bricks (file or data) and its image.
  cluster::PgConnection conn = db();
  EXPECT_EQ(conn.exec("SELECT count(*) FROM specula_jobs WHERE state = 'succeeded'").int64(0, 0), 3);
  EXPECT_EQ(conn.exec("SELECT count(*) FROM specula_blobs").int64(0, 0), 5);
  EXPECT_EQ(conn.exec("SELECT count(*) FROM specula_job_blobs").int64(0, 0), 12);
  EXPECT_EQ(conn.exec("SELECT count(*) FROM specula_jobs WHERE length(scene) > 1000000").int64(0, 0), 0)
      << "the data URI stays out of the stored scene text";
}

// kill -9 of a replica while it renders a piece: the job still succeeds, with the same bytes, and
// some piece was claimed again.
TEST_F(Cluster, KillNineOfTheReplicaHoldingAPiece) {
  auto rs = replicas(3, {"--piece-pixels", "4096"});
  const std::string scene = longScene();
  const nlohmann::json job = postJob(*rs[0]->client(), scene);
  const std::string id = job["id"];
  cluster::PgConnection conn = db();
  std::string owner;
  ASSERT_TRUE(eventually([&] { return !(owner = runningOwner(conn, id)).empty(); }, seconds(30)));
  ServerProcess* victim = byPid(rs, replicaPid(owner));
  ASSERT_NE(victim, nullptr) << owner;
  // Killed while it holds a piece (stopped first, so that it cannot commit its last one between
  // the look-up and the kill).
  ASSERT_GE(stopInsideAPiece(conn, *victim, id, owner).idx, 0) << "never stopped inside a piece";
  victim->kill9();
  ServerProcess* survivor = victim == rs[0].get() ? rs[1].get() : rs[0].get();
  const nlohmann::json done = waitForState(*survivor->client(), id, "succeeded", seconds(120));
  ASSERT_EQ(done["state"], "succeeded") << done.dump();
  EXPECT_EQ(done["progress"]["eta_s"], 0.0) << "a finished job's ETA is 0, as on a single server";
  EXPECT_EQ(done["progress"]["fraction"], 1.0);
  EXPECT_TRUE(imageOf(*survivor, id) == oneNodeRender(scene));
  const cluster::PgResult attempts = conn.exec("SELECT max(attempts) FROM specula_pieces WHERE job_id = $1", {id});
  EXPECT_GE(attempts.int64(0, 0), 2);
}

// A piece claimed more than --max-attempts times fails its job with a reason that says so.
TEST_F(Cluster, APieceClaimedTooOftenFailsItsJobSayingWhy) {
  auto rs = replicas(2, {"--piece-pixels", "4096", "--max-attempts", "1"});
  const std::string id = postJob(*rs[0]->client(), longScene())["id"];
  cluster::PgConnection conn = db();
  std::string owner;
  ASSERT_TRUE(eventually([&] { return !(owner = runningOwner(conn, id)).empty(); }, seconds(30)));
  ServerProcess* victim = byPid(rs, replicaPid(owner));
  ASSERT_NE(victim, nullptr);
  ASSERT_GE(stopInsideAPiece(conn, *victim, id, owner).idx, 0) << "never stopped inside a piece";
  victim->kill9();
  ServerProcess* survivor = victim == rs[0].get() ? rs[1].get() : rs[0].get();
  const nlohmann::json done = waitFor(*survivor->client(), id, isFinished, seconds(60));
  ASSERT_EQ(done["state"], "failed") << done.dump();
  EXPECT_EQ(done["error"]["reason"], "piece_failed");
  EXPECT_NE(done["error"]["message"].get<std::string>().find("claimed 1 times without being committed"), std::string::npos)
      << done.dump();
}

// While a frame is in pieces, status has progress and an ETA from any replica, and ?partial=1
// shows the committed pieces.
TEST_F(Cluster, ProgressEtaAndPartialPreviewFromAnyReplica) {
  auto rs = replicas(2, {"--piece-pixels", "4096"});
  const std::string id = postJob(*rs[0]->client(), longScene(96))["id"];
  cluster::PgConnection conn = db();
  const auto committed = [&](const char* which) {
    return conn.exec(std::string("SELECT state = 'committed' FROM specula_pieces WHERE job_id = $1 AND kind = 'render'"
                                 " ORDER BY idx ") + which + " LIMIT 1", {id}).boolean(0, 0);
  };
  ASSERT_TRUE(eventually([&] { return committed("ASC"); }, seconds(60))) << "the first piece";
  const nlohmann::json s = getStatus(*rs[1]->client(), id);
  EXPECT_EQ(s["state"], "running");
  EXPECT_GT(s["progress"]["fraction"].get<double>(), 0.0);
  EXPECT_LT(s["progress"]["fraction"].get<double>(), 1.0);
  EXPECT_TRUE(s["progress"]["eta_s"].is_number()) << s.dump();
  const auto partial = rs[1]->client()->Get("/v1/jobs/" + id + "/image?partial=1");
  ASSERT_TRUE(partial);
  ASSERT_EQ(partial->status, 200) << partial->body;
  EXPECT_EQ(partial->get_header_value("X-Specula-Partial"), "true");
  const bool lastDone = committed("DESC");
  const FloatImage preview = decodeBody(partial->body);
  EXPECT_EQ(preview.width, 320);
  EXPECT_GT(pixel8(preview, 160, 5), 0) << "the first rows (the first pieces) are rendered";
  if (!lastDone) {
    EXPECT_EQ(pixel8(preview, 160, 235), 0) << "the last rows are not yet";
  }
  rs[0]->client()->Post("/v1/jobs/" + id + "/cancel");
}

// A job whose stopping rule reads the whole image (render.target_error, render.time_limit_s) is one
// piece, still claimed and merged like the others; the adaptive one equals the one-node render.
TEST_F(Cluster, AdaptiveAndTimeLimitedJobsAreOnePiece) {
  auto rs = replicas(2, {"--piece-pixels", "4096"});
  nlohmann::ordered_json adaptive = nlohmann::ordered_json::parse(longScene(64));
  adaptive["render"]["target_error"] = 0.05;
  EXPECT_TRUE(render(*rs[0], adaptive.dump()) == oneNodeRender(adaptive.dump()));
  nlohmann::ordered_json limited = nlohmann::ordered_json::parse(longScene(4096));
  limited["render"]["time_limit_s"] = 1;
  const std::string id = postJob(*rs[1]->client(), limited.dump())["id"];
  const nlohmann::json done = waitForState(*rs[0]->client(), id, "succeeded", seconds(60));
  EXPECT_EQ(done["result"]["render_status"], "time_limit") << done.dump();
  cluster::PgConnection conn = db();
  const cluster::PgResult pieces = conn.exec("SELECT count(*) FROM specula_pieces WHERE kind = 'render' GROUP BY job_id");
  ASSERT_EQ(pieces.rows(), 2);
  EXPECT_EQ(pieces.int64(0, 0), 1);
  EXPECT_EQ(pieces.int64(1, 0), 1);
}

// kill -9 of the replica that accepted the job (and answered 202): the others complete it.
TEST_F(Cluster, KillNineOfTheAcceptingReplica) {
  auto rs = replicas(2, {"--piece-pixels", "4096"});
  const std::string scene = longScene(16);
  const std::string id = postJob(*rs[0]->client(), scene)["id"];
  rs[0]->kill9();
  const nlohmann::json done = waitForState(*rs[1]->client(), id, "succeeded", seconds(120));
  ASSERT_EQ(done["state"], "succeeded") << done.dump();
  EXPECT_TRUE(imageOf(*rs[1], id) == oneNodeRender(scene));
}

// SIGSTOP of a replica holding a piece, past its lease: another replica takes the piece over;
// after SIGCONT the paused one's work is refused (its heartbeat finds the claim gone, or the
// database refuses its commit by the epoch), and the image is the one-node image.
TEST_F(Cluster, APausedReplicasLateWorkIsRefused) {
  auto rs = replicas(2, {"--piece-pixels", "4096"});
  const std::string scene = longScene(32);
  const std::string id = postJob(*rs[0]->client(), scene)["id"];
  cluster::PgConnection conn = db();
  std::string owner;
  ASSERT_TRUE(eventually([&] { return !(owner = runningOwner(conn, id)).empty(); }, seconds(30)));
  ServerProcess* paused = byPid(rs, replicaPid(owner));
  ASSERT_NE(paused, nullptr);
  ServerProcess* other = paused == rs[0].get() ? rs[1].get() : rs[0].get();
  const HeldPiece held = stopInsideAPiece(conn, *paused, id, owner);
  const int64_t idx = held.idx, epoch = held.epoch;
  ASSERT_GE(idx, 0) << "never paused inside a piece";
  // Taken over once the lease has run out.
  EXPECT_TRUE(eventually(
      [&] {
        return conn.exec("SELECT epoch FROM specula_pieces WHERE job_id = $1 AND idx = $2", {id, idx}).int64(0, 0) > epoch;
      },
      seconds(int(kLeaseS) * 5)));
  const nlohmann::json done = waitForState(*other->client(), id, "succeeded", seconds(120));
  paused->signal(SIGCONT);
  ASSERT_EQ(done["state"], "succeeded") << done.dump();
  const std::string image = imageOf(*other, id);
  EXPECT_TRUE(image == oneNodeRender(scene));
  EXPECT_TRUE(eventually([&] { return metric(*paused, "specula_jobs_running") == 0; }, seconds(10)));
  EXPECT_TRUE(imageOf(*paused, id) == image) << "the image changed after the paused replica woke";
  EXPECT_GE(metric(*other, "specula_cluster_lease_expiries_total"), 1);
  EXPECT_EQ(conn.exec("SELECT count(*) FROM specula_pieces WHERE job_id = $1 AND state <> 'committed'", {id}).int64(0, 0), 0);
}

// A cancel sent to a replica that renders nothing of the job stops every piece within a
// heartbeat and a tile's work; nothing is committed after it.
TEST_F(Cluster, CancelThroughAnotherReplicaStopsEveryPiece) {
  auto rs = replicas(2, {"--piece-pixels", "4096"});
  auto bystander = replica({"--workers", "0"});  // serves the API, renders nothing
  const std::string id = postJob(*rs[0]->client(), longScene(512))["id"];
  cluster::PgConnection conn = db();
  ASSERT_TRUE(eventually(
      [&] {
        return conn.exec("SELECT count(DISTINCT owner) FROM specula_pieces WHERE job_id = $1 AND state = 'running'", {id})
                   .int64(0, 0) == 2;
      },
      seconds(30)));
  const auto t = Clock::now();
  const auto res = bystander->client()->Post("/v1/jobs/" + id + "/cancel");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 202) << res->body;
  const int64_t committed =
      conn.exec("SELECT count(*) FROM specula_pieces WHERE job_id = $1 AND state = 'committed'", {id}).int64(0, 0);
  EXPECT_TRUE(eventually(
      [&] { return metric(*rs[0], "specula_jobs_running") == 0 && metric(*rs[1], "specula_jobs_running") == 0; },
      seconds(5)));
  const double stoppedS = std::chrono::duration<double>(Clock::now() - t).count();
  EXPECT_LT(stoppedS, kLeaseS / 5 + 1.5) << "pieces stopped " << stoppedS << " s after the cancel";
  std::this_thread::sleep_for(milliseconds(500));
  EXPECT_EQ(conn.exec("SELECT count(*) FROM specula_pieces WHERE job_id = $1 AND state = 'committed'", {id}).int64(0, 0),
            committed);
  EXPECT_EQ(getStatus(*rs[1]->client(), id)["state"], "canceled");
  std::printf("[ cluster  ] cancel through a third replica: pieces stopped within %.2f s\n", stoppedS);
}

// One Idempotency-Key sent to two replicas at once: one job, the same id from both.
TEST_F(Cluster, OneIdempotencyKeyOnTwoReplicasMakesOneJob) {
  auto rs = replicas(2);
  const std::string scene = backgroundScene(32, 32, 0.25, 4);
  std::string ids[2];
  int codes[2] = {0, 0};
  auto submit = [&](int i) {
    const auto res = rs[i]->client()->Post("/v1/jobs", {{"Idempotency-Key", "same-key"}}, scene, "application/json");
    if (!res) return;
    codes[i] = res->status;
    ids[i] = nlohmann::json::parse(res->body).value("id", "");
  };
  std::thread other(submit, 1);
  submit(0);
  other.join();
  EXPECT_EQ(std::set<int>({codes[0], codes[1]}), std::set<int>({200, 202})) << "one accepted, one replayed";
  EXPECT_EQ(ids[0], ids[1]);
  cluster::PgConnection conn = db();
  EXPECT_EQ(conn.exec("SELECT count(*) FROM specula_jobs").int64(0, 0), 1);
  // The key with another body is refused by either replica.
  const auto reused = rs[1]->client()->Post("/v1/jobs", {{"Idempotency-Key", "same-key"}},
                                            backgroundScene(32, 32, 0.75, 4), "application/json");
  ASSERT_TRUE(reused);
  EXPECT_EQ(reused->status, 422) << reused->body;
}

// --queue is the cluster's: with every worker busy, a submission beyond it gets 429 from any replica.
TEST_F(Cluster, TheQueueBoundHoldsAcrossTheCluster) {
  auto rs = replicas(2, {"--queue", "2", "--piece-pixels", "4096"});
  const std::string busy = postJob(*rs[0]->client(), longScene(512))["id"];
  cluster::PgConnection conn = db();
  ASSERT_TRUE(eventually([&] { return !runningOwner(conn, busy).empty(); }, seconds(30)));
  postJob(*rs[0]->client(), backgroundScene(16, 16), 202);
  postJob(*rs[1]->client(), backgroundScene(16, 16), 202);
  const auto full = rs[1]->client()->Post("/v1/jobs", backgroundScene(16, 16), "application/json");
  ASSERT_TRUE(full);
  EXPECT_EQ(full->status, 429) << full->body;
  EXPECT_TRUE(full->has_header("Retry-After"));
  const auto full0 = rs[0]->client()->Post("/v1/jobs", backgroundScene(16, 16), "application/json");
  ASSERT_TRUE(full0);
  EXPECT_EQ(full0->status, 429);
  rs[1]->client()->Post("/v1/jobs/" + busy + "/cancel");
}

// 100 jobs submitted round-robin to three replicas: every one succeeds once, with its own image.
TEST_F(Cluster, HundredJobsRoundRobinNoneLostNoneTwice) {
  auto rs = replicas(3, {"--queue", "200"});
  std::vector<std::pair<std::string, double>> jobs;
  for (int i = 0; i < 100; ++i) {
    const double bg = (i % 50) / 50.0;
    jobs.emplace_back(postJob(*rs[i % 3]->client(), backgroundScene(24, 16, bg, 2))["id"], bg);
  }
  std::set<std::string> ids;
  for (size_t i = 0; i < jobs.size(); ++i) {
    const auto& [id, bg] = jobs[i];
    ids.insert(id);
    const nlohmann::json s = waitForState(*rs[(i + 1) % 3]->client(), id, "succeeded", seconds(120));
    ASSERT_EQ(s["state"], "succeeded") << s.dump();
    const FloatImage img = decodeBody(imageOf(*rs[(i + 2) % 3], id));
    EXPECT_EQ(pixel8(img, 5, 5), srgb8(bg)) << "job " << i;
  }
  EXPECT_EQ(ids.size(), 100u);
  double merges = 0;
  for (auto& r : rs) merges += metric(*r, "specula_cluster_merges_total");
  EXPECT_EQ(merges, 100) << "every job merged exactly once";
  cluster::PgConnection conn = db();
  EXPECT_EQ(conn.exec("SELECT count(*) FROM specula_jobs WHERE state = 'succeeded'").int64(0, 0), 100);
  EXPECT_EQ(conn.exec("SELECT count(*) FROM specula_pieces WHERE kind = 'merge' AND attempts <> 1").int64(0, 0), 0);
}

// PostgreSQL restarted mid-frame: the replicas say not ready, then recover by themselves, and
// the job completes with the one-node bytes.
TEST_F(Cluster, DatabaseRestartMidFrame) {
  auto rs = replicas(2, {"--piece-pixels", "4096"});
  const std::string scene = longScene(32);
  const std::string id = postJob(*rs[0]->client(), scene)["id"];
  {
    cluster::PgConnection conn = db();
    ASSERT_TRUE(eventually([&] { return !runningOwner(conn, id).empty(); }, seconds(30)));
  }
  // A client following the job's events on each replica while the database goes away: the
  // stream ends, the replica lives on.
  std::vector<std::thread> followers;
  std::atomic<int> streamsEnded{0};
  for (auto& r : rs)
    followers.emplace_back([&, c = std::shared_ptr<httplib::Client>(r->client(seconds(60)))] {
      c->Get("/v1/jobs/" + id + "/events", [](const char*, size_t) { return true; });
      ++streamsEnded;
    });
  std::this_thread::sleep_for(milliseconds(300));
  server().stop();
  const auto notReady = [&](ServerProcess& r) {
    const auto res = r.client()->Get("/readyz");
    return res && res->status == 503;
  };
  EXPECT_TRUE(eventually([&] { return notReady(*rs[0]) && notReady(*rs[1]); }, seconds(5)));
  const auto during = rs[1]->client()->Get("/v1/jobs/" + id);
  ASSERT_TRUE(during);
  EXPECT_EQ(during->status, 503) << during->body;
  std::this_thread::sleep_for(seconds(1));
  server().restart();
  EXPECT_TRUE(eventually([&] { return !notReady(*rs[0]) && !notReady(*rs[1]); }, seconds(10)));
  const nlohmann::json done = waitForState(*rs[1]->client(), id, "succeeded", seconds(120));
  for (auto& f : followers) f.join();
  EXPECT_EQ(streamsEnded, 2);
  ASSERT_EQ(done["state"], "succeeded") << done.dump();
  EXPECT_TRUE(imageOf(*rs[0], id) == oneNodeRender(scene));
  for (auto& r : rs) EXPECT_EQ(r->client()->Get("/livez")->status, 200) << "a replica died with the database away";
}

// SIGTERM: the replica stops claiming, hands its pieces back and exits 0; the job completes.
TEST_F(Cluster, SigtermHandsPiecesBackAndExitsZero) {
  auto rs = replicas(2, {"--piece-pixels", "4096", "--grace-seconds", "0"});
  const std::string scene = longScene(32);
  const std::string id = postJob(*rs[0]->client(), scene)["id"];
  cluster::PgConnection conn = db();
  ASSERT_TRUE(eventually([&] { return !runningOwner(conn, id).empty(); }, seconds(30)));
  EXPECT_EQ(rs[0]->stop(), 0);
  const nlohmann::json done = waitForState(*rs[1]->client(), id, "succeeded", seconds(120));
  ASSERT_EQ(done["state"], "succeeded") << done.dump();
  EXPECT_TRUE(imageOf(*rs[1], id) == oneNodeRender(scene));
  EXPECT_EQ(conn.exec("SELECT max(attempts) FROM specula_pieces WHERE job_id = $1", {id}).int64(0, 0), 1)
      << "a piece handed back is not counted as an attempt";
}

}  // namespace
}  // namespace specula::test
