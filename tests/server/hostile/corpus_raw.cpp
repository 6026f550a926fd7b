// Malformed HTTP that httplib's client would never send, written to a raw socket.
#include "server/hostile/hostile_case.h"

namespace specula::test::hostile {

namespace {

HostileCase raw(std::string name, std::string bytes, int status, std::string slug, int withinMs = 10'000) {
  HostileCase c;
  c.name = std::move(name);
  c.category = "malformed-http";
  c.raw = [bytes = std::move(bytes)](const CaseContext&) { return bytes; };
  c.status = status;
  c.slug = std::move(slug);
  c.withinMs = withinMs;
  return c;
}

// Answered from the head alone, without waiting for a body that is not coming (the read timeout is 5 s).
constexpr int kAtOnce = 2000;

std::string post(const std::string& framing, const std::string& body) {
  return "POST /v1/validate HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + std::string(kToken) +
         "\r\nContent-Type: application/json\r\nConnection: close\r\n" + framing + "\r\n" + body;
}

}  // namespace

std::vector<HostileCase> rawCases() {
  const std::string scene = validScene().dump();
  const std::string close = "Connection: close\r\n";
  std::vector<HostileCase> c;
  c.push_back(raw("GarbageRequestLine", "GARBAGE\r\n\r\n", 400, "invalid-parameter"));
  c.push_back(raw("BinaryRequestLine", std::string("\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03", 11) + "\r\n\r\n", 400,
                  "invalid-parameter"));
  c.push_back(raw("NoHttpVersion", "GET /healthz\r\n" + close + "\r\n", 400, "invalid-parameter"));
  c.push_back(raw("Http2Preface", "PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n", 400, "invalid-parameter"));
  c.push_back(raw("UnknownHttpVersion", "GET /healthz HTTP/9.9\r\n" + close + "\r\n", 400, "invalid-parameter"));
  c.push_back(raw("LowercaseMethodSpaces", "get  /healthz  HTTP/1.1\r\n" + close + "\r\n", 400, "invalid-parameter"));
  c.push_back(raw("NulInRequestTarget", std::string("GET /healthz\0x HTTP/1.1\r\n", 25) + close + "\r\n", 400,
                  "invalid-parameter"));
  c.push_back(raw("BareLineFeeds", "GET /healthz HTTP/1.1\nConnection: close\n\n", 400, "invalid-parameter"));
  c.push_back(raw("UriOf20kChars", "GET /" + std::string(20'000, 'a') + " HTTP/1.1\r\n" + close + "\r\n", 414, "uri-too-long"));
  c.push_back(raw("HeaderOf20kChars", "GET /healthz HTTP/1.1\r\nX-Big: " + std::string(20'000, 'a') + "\r\n" + close + "\r\n",
                  431, "headers-too-large"));
  c.push_back(raw("ControlCharsInAValue", "GET /healthz HTTP/1.1\r\nX-Odd: \x01\x02\r\n" + close + "\r\n", 400,
                  "invalid-parameter"));
  {
    std::string many = "GET /healthz HTTP/1.1\r\n";
    for (int i = 0; i < 10'000; ++i) many += "X-H" + std::to_string(i) + ": v\r\n";
    c.push_back(raw("TenThousandHeaders", many + close + "\r\n", 431, "headers-too-large"));
  }
  c.push_back(raw("ChunkSizeNotHex", post("Transfer-Encoding: chunked\r\n", "ZZZ\r\nabc\r\n0\r\n\r\n"), 400,
                  "invalid-parameter"));
  c.push_back(raw("ChunkSizeOverflow", post("Transfer-Encoding: chunked\r\n", "FFFFFFFFFFFFFFFFFF\r\nabc\r\n0\r\n\r\n"), 400,
                  "invalid-parameter"));
  // httplib ends a chunked body at a missing CRLF instead of failing; what it read is no JSON.
  c.push_back(raw("ChunkWithoutCrlf", post("Transfer-Encoding: chunked\r\n", "5\r\nabcdeXX0\r\n\r\n"), 400, ""));
  c.push_back(raw("ContentLengthNegative", post("Content-Length: -5\r\n", scene), 400, "invalid-parameter", kAtOnce));
  c.push_back(raw("ContentLengthNotANumber", post("Content-Length: abc\r\n", scene), 400, "invalid-parameter", kAtOnce));
  c.push_back(raw("ContentLengthOverflow", post("Content-Length: 99999999999999999999\r\n", scene), 413,
                  "payload-too-large", kAtOnce));
  // Declared far over the limit: refused before the body is read, however slowly it would come.
  c.push_back(raw("ContentLengthOneTerabyte", post("Content-Length: 1000000000000\r\n", scene), 413,
                  "payload-too-large", kAtOnce));
  c.push_back(raw("ContentLengthTwoValues",
                  post("Content-Length: 5\r\nContent-Length: " + std::to_string(scene.size()) + "\r\n", scene), 400,
                  "invalid-parameter", kAtOnce));
  c.push_back(raw("TransferEncodingAndContentLength",
                  post("Content-Length: 5\r\nTransfer-Encoding: chunked\r\n", "0\r\n\r\n"), 400, "invalid-parameter", kAtOnce));
  c.push_back(raw("TransferEncodingTwice",
                  post("Transfer-Encoding: chunked\r\nTransfer-Encoding: chunked\r\n", "0\r\n\r\n"), 400,
                  "invalid-parameter", kAtOnce));
  c.push_back(raw("MultipartBody",
                  "POST /v1/jobs HTTP/1.1\r\nAuthorization: Bearer " + std::string(kToken) +
                      "\r\nContent-Type: multipart/form-data; boundary=b\r\nContent-Length: 4\r\n" + close + "\r\n{}{}",
                  415, "unsupported-media-type"));
  {
    // A request hidden in the body of a GET must not be served as a request of its own.
    const std::string inner = "GET /v1/jobs HTTP/1.1\r\nAuthorization: Bearer " + std::string(kToken) + "\r\n\r\n";
    c.push_back(raw("RequestSmuggledInGetBody",
                    "GET /healthz HTTP/1.1\r\nContent-Length: " + std::to_string(inner.size()) + "\r\n\r\n" + inner, 400,
                    "invalid-parameter", kAtOnce));
  }
  c.push_back(raw("UnknownTransferEncoding", post("Transfer-Encoding: gzip\r\n", scene), 400, "invalid-parameter", kAtOnce));
  return c;
}

}  // namespace specula::test::hostile
