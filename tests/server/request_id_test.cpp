// X-Request-Id: echoed when the client sends a sane one, made otherwise, on every response; the
// same id is in the problem document and in the request's access-log line.
#include <gtest/gtest.h>

#include <regex>
#include <sstream>

#include "server/api_helpers.h"
#include "server/server_process.h"

namespace specula::test {
namespace {

using nlohmann::json;

const std::regex kMadeId("[0-9a-f]{32}");  // 16 random bytes in hex

TEST(RequestId, EchoedWhenGiven) {
  ServerProcess server;
  auto c = server.client();
  const std::string given = "req-42_ABC.def:~!";
  const auto ok = c->Get("/healthz", {{"X-Request-Id", given}});
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->get_header_value("X-Request-Id"), given);
  const std::string longest(128, 'x');
  EXPECT_EQ(c->Get("/healthz", {{"X-Request-Id", longest}})->get_header_value("X-Request-Id"), longest);
}

TEST(RequestId, MadeWhenAbsentOrNotSane) {
  ServerProcess server;
  auto c = server.client();
  const std::string first = c->Get("/healthz")->get_header_value("X-Request-Id");
  const std::string second = c->Get("/v1/jobs")->get_header_value("X-Request-Id");
  EXPECT_TRUE(std::regex_match(first, kMadeId)) << first;
  EXPECT_TRUE(std::regex_match(second, kMadeId)) << second;
  EXPECT_NE(first, second);
  for (const std::string& bad : {std::string("has space"), std::string(129, 'x'), std::string("tab\there"),
                                std::string("caf\xc3\xa9")}) {
    const auto res = c->Get("/healthz", {{"X-Request-Id", bad}});
    ASSERT_TRUE(res) << bad;
    EXPECT_TRUE(std::regex_match(res->get_header_value("X-Request-Id"), kMadeId))
        << bad << " -> " << res->get_header_value("X-Request-Id");
  }
}

TEST(RequestId, InProblemDocumentsAndTheAccessLog) {
  ServerProcess server({{"--cors-origin", "*"}});
  auto c = server.client();
  const auto missing = c->Get("/v1/jobs/0123456789abcdef0123456789abcdef", {{"X-Request-Id", "trace-404"}});
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  EXPECT_EQ(missing->get_header_value("X-Request-Id"), "trace-404");
  const json problem = json::parse(missing->body);
  EXPECT_EQ(problem["request_id"], "trace-404");
  EXPECT_EQ(problem["type"], "https://specula.dev/problems/not-found");
  EXPECT_NE(missing->get_header_value("Access-Control-Expose-Headers").find("X-Request-Id"), std::string::npos);

  // A made id too, on the wrong method (405) and on a request httplib itself rejects (400).
  const auto wrongMethod = c->Put("/healthz", "", "text/plain");
  ASSERT_TRUE(wrongMethod);
  EXPECT_EQ(wrongMethod->status, 405);
  EXPECT_EQ(json::parse(wrongMethod->body)["request_id"], wrongMethod->get_header_value("X-Request-Id"));
  const std::string raw = rawExchange(server.port(), "GARBAGE\r\nConnection: close\r\n\r\n");
  std::smatch header;
  ASSERT_TRUE(std::regex_search(raw, header, std::regex("X-Request-Id: ([0-9a-f]{32})\r\n"))) << raw;
  const std::string body = raw.substr(raw.find("\r\n\r\n") + 4);
  EXPECT_EQ(json::parse(body)["request_id"], header[1].str()) << raw;

  ASSERT_EQ(server.stop(), 0);
  std::istringstream lines(server.log());
  int found = 0;
  for (std::string line; std::getline(lines, line);) {
    const json j = json::parse(line, nullptr, false);
    if (j.is_object() && j.value("msg", "") == "access" && j.value("request_id", "") == "trace-404") {
      ++found;
      EXPECT_EQ(j["status"], 404);
      EXPECT_EQ(j["path"], "/v1/jobs/0123456789abcdef0123456789abcdef");
    }
  }
  EXPECT_EQ(found, 1) << server.log();
}

}  // namespace
}  // namespace specula::test
