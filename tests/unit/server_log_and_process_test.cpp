// The server's JSON log lines (server/log_line.h, server/access_log.h) and the parse of
// /proc/<pid>/stat behind the process_* metrics (server/process_stats.h), on hand-made input.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <ctime>

#include <nlohmann/json.hpp>

#include "server/access_log.h"
#include "server/log_line.h"
#include "server/process_stats.h"

using namespace specula::server;

namespace {

std::chrono::system_clock::time_point atMs(long long ms) {
  return std::chrono::system_clock::time_point(std::chrono::milliseconds(ms));
}

TEST(LogLine, TimestampsAreRfc3339UtcWithMilliseconds) {
  EXPECT_EQ(rfc3339Utc(atMs(0)), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(rfc3339Utc(atMs(1700000000123)), "2023-11-14T22:13:20.123Z");
  EXPECT_EQ(rfc3339Utc(atMs(951782400007)), "2000-02-29T00:00:00.007Z");  // a leap day
  EXPECT_EQ(rfc3339Utc(atMs(-1)), "1969-12-31T23:59:59.999Z");
}

TEST(LogLine, IsOneJsonObjectWithTsAndMsgFirst) {
  EXPECT_EQ(logLine(atMs(1700000000123), "stopped", nullptr), R"({"ts":"2023-11-14T22:13:20.123Z","msg":"stopped"})");
  EXPECT_EQ(logLine(atMs(0), "listening", {{"port", 8080}, {"host", "a\"b\nc"}}),
            R"({"ts":"1970-01-01T00:00:00.000Z","msg":"listening","port":8080,"host":"a\"b\nc"})");
}

TEST(AccessLog, LineHasTheDocumentedMembers) {
  AccessRecord r;
  r.time = atMs(1700000000123);
  r.requestId = "req-1";
  r.method = "GET";
  r.path = "/v1/jobs/ab\xff";  // a client's bytes, not UTF-8: replaced, never thrown on
  r.route = "/v1/jobs/{id}";
  r.status = 404;
  r.bytes = 140;
  r.ms = 1.23456;
  r.remote = "127.0.0.1";
  r.jobId = "ab";
  EXPECT_EQ(accessLine(r),
            "{\"ts\":\"2023-11-14T22:13:20.123Z\",\"msg\":\"access\",\"request_id\":\"req-1\",\"method\":\"GET\","
            "\"path\":\"/v1/jobs/ab\xef\xbf\xbd\",\"route\":\"/v1/jobs/{id}\",\"status\":404,\"bytes\":140,"
            "\"ms\":1.235,\"remote\":\"127.0.0.1\",\"job_id\":\"ab\"}");
  r.jobId.clear();
  EXPECT_FALSE(nlohmann::json::parse(accessLine(r)).contains("job_id"));
}

TEST(ProcessStats, ParsesProcStat) {
  // Fields 3.. of proc(5) after a comm with spaces and parentheses; utime 250, stime 150,
  // starttime 12345 ticks, vsize 104857600 bytes, rss 2560 pages.
  const std::string stat =
      "4242 (spec ula) (x)) S 1 4242 4242 0 -1 4194560 100 0 0 0 250 150 0 0 20 0 3 0 12345 104857600 2560 "
      "18446744073709551615 1 1 0 0 0 0 0 0 0 0 0 0 17 1 0 0 0 0 0\n";
  ProcessStats s;
  ASSERT_TRUE(parseProcStat(stat, 100, 4096, 1700000000, s));
  EXPECT_DOUBLE_EQ(s.cpuSeconds, 4.0);
  EXPECT_DOUBLE_EQ(s.startTimeSeconds, 1700000123.45);
  EXPECT_DOUBLE_EQ(s.virtualBytes, 104857600);
  EXPECT_DOUBLE_EQ(s.residentBytes, 2560.0 * 4096);
  EXPECT_FALSE(parseProcStat("4242 (x) S 1 2 3", 100, 4096, 0, s));
  EXPECT_FALSE(parseProcStat("garbage", 100, 4096, 0, s));
}

TEST(ProcessStats, CountsThisProcesssOpenDescriptors) {
  const auto before = readProcessStats();
  ASSERT_TRUE(before);
  const int a = open("/dev/null", O_RDONLY), b = open("/dev/null", O_RDONLY);
  const auto during = readProcessStats();
  close(a);
  close(b);
  ASSERT_TRUE(during);
  EXPECT_EQ(during->openFds, before->openFds + 2);
  EXPECT_GE(before->maxFds, before->openFds);
  EXPECT_GT(before->residentBytes, 0);
  EXPECT_GE(before->virtualBytes, before->residentBytes);
  EXPECT_LE(before->startTimeSeconds, double(std::time(nullptr)) + 1);
  EXPECT_GT(before->startTimeSeconds, double(std::time(nullptr)) - 3600);
}

}  // namespace
