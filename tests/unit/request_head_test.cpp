// scanRequestHead against heads written out by hand: where each ends, and which bound refuses it.
#include "server/request_head.h"

#include <string>

#include <gtest/gtest.h>

namespace specula::server {
namespace {

using State = HeadScan::State;

TEST(RequestHead, FindsTheEndOfACompleteHeadAndLeavesTheRest) {
  const std::string head = "GET /livez HTTP/1.1\r\nHost: x\r\nAccept: */*\r\n\r\n";
  const HeadScan scan = scanRequestHead(head + "GET /next HTTP/1.1\r\n");
  EXPECT_EQ(scan.state, State::complete);
  EXPECT_EQ(scan.length, head.size());
  EXPECT_EQ(scanRequestHead("GET / HTTP/1.1\r\n\r\n").length, 18u);  // no fields at all
}

TEST(RequestHead, IsIncompleteUntilTheEmptyLine) {
  const std::string head = "GET /livez HTTP/1.1\r\nHost: x\r\n\r\n";
  for (size_t n = 0; n < head.size(); ++n)
    EXPECT_EQ(scanRequestHead(head.substr(0, n)).state, State::incomplete) << n << " bytes";
}

TEST(RequestHead, RefusesARequestLineOverTheBoundEvenBeforeItEnds) {
  const std::string atBound = "GET /" + std::string(kMaxRequestLine - 16, 'a') + " HTTP/1.1\r\n";
  ASSERT_EQ(atBound.size(), kMaxRequestLine);
  EXPECT_EQ(scanRequestHead(atBound + "\r\n").state, State::complete);
  EXPECT_EQ(scanRequestHead("GET /a" + atBound + "\r\n").state, State::requestLineLong);
  EXPECT_EQ(scanRequestHead(std::string(kMaxRequestLine + 1, 'a')).state, State::requestLineLong);
  EXPECT_EQ(scanRequestHead(std::string(kMaxRequestLine, 'a')).state, State::incomplete);
}

TEST(RequestHead, RefusesAFieldLineTooManyFieldsOrTooManyBytes) {
  const std::string line = "GET / HTTP/1.1\r\n";
  const std::string longField = "X: " + std::string(kMaxHeaderLine - 5, 'v') + "\r\n";  // exactly the bound
  ASSERT_EQ(longField.size(), kMaxHeaderLine);
  EXPECT_EQ(scanRequestHead(line + longField + "\r\n").state, State::complete);
  EXPECT_EQ(scanRequestHead(line + "X: v" + longField + "\r\n").state, State::headTooLarge);
  EXPECT_EQ(scanRequestHead(line + "X: " + std::string(kMaxHeaderLine, 'v')).state, State::headTooLarge);  // unended

  std::string fields;
  for (size_t i = 0; i < kMaxHeaderFields; ++i) fields += "X-" + std::to_string(i) + ": v\r\n";
  EXPECT_EQ(scanRequestHead(line + fields + "\r\n").state, State::complete);
  EXPECT_EQ(scanRequestHead(line + fields + "X-more: v\r\n\r\n").state, State::headTooLarge);

  std::string bytes;  // few fields, many bytes
  while (bytes.size() + longField.size() <= kMaxHeaderBytes) bytes += longField;
  EXPECT_EQ(scanRequestHead(line + bytes + "\r\n").state, State::complete);
  EXPECT_EQ(scanRequestHead(line + bytes + longField).state, State::headTooLarge);
}

TEST(RequestHead, RefusesBareLineFeeds) {
  EXPECT_EQ(scanRequestHead("GET / HTTP/1.1\n\n").state, State::bareLineFeed);
  EXPECT_EQ(scanRequestHead("GET / HTTP/1.1\r\nHost: x\n\r\n").state, State::bareLineFeed);
  EXPECT_EQ(scanRequestHead("GET / HTTP/1.1\r\nHost: x\r\n\n").state, State::bareLineFeed);
}

}  // namespace
}  // namespace specula::server
