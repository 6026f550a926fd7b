// The request around the body: content types, methods, routes, tokens, body sizes, parameters.
#include "server/hostile/hostile_case.h"

namespace specula::test::hostile {

using nlohmann::json;

namespace {

std::string validBody(const CaseContext&) { return validScene().dump(); }

HostileCase request(std::string name, std::string category, std::string method, std::string path, int status,
                    std::string slug) {
  HostileCase c;
  c.name = std::move(name);
  c.category = std::move(category);
  c.method = std::move(method);
  c.path = std::move(path);
  c.status = status;
  c.slug = std::move(slug);
  return c;
}

HostileCase contentType(std::string name, std::string path, std::string type) {
  HostileCase c = request(std::move(name), "content-types", "POST", std::move(path), 415, "unsupported-media-type");
  c.contentType = std::move(type);
  c.body = validBody;
  return c;
}

HostileCase token(std::string name, std::string method, std::string path, std::optional<std::string> authorization) {
  HostileCase c = request(std::move(name), "tokens", std::move(method), std::move(path), 401, "unauthorized");
  c.authorization = std::move(authorization);
  if (c.method == "POST") c.body = validBody;
  return c;
}

}  // namespace

std::vector<HostileCase> httpCases() {
  std::vector<HostileCase> c;
  const char* kR = "routes-and-methods";
  const char* kB = "oversized-bodies";
  const char* kP = "parameters";

  c.push_back(contentType("TextPlain", "/v1/jobs", "text/plain"));
  c.push_back(contentType("NoContentType", "/v1/render", ""));
  c.push_back(contentType("FormUrlEncoded", "/v1/validate", "application/x-www-form-urlencoded"));
  c.push_back(contentType("Multipart", "/v1/jobs", "multipart/form-data; boundary=xyz"));
  c.push_back(contentType("ApplicationXml", "/v1/render", "application/xml"));
  c.push_back(contentType("JsonLookalike", "/v1/validate", "application/jsonp"));
  c.push_back(contentType("JsonSuffix", "/v1/jobs", "application/vnd.api+json"));
  c.push_back(contentType("ImagePng", "/v1/render", "image/png"));
  c.push_back(contentType("GarbageType", "/v1/validate", "not/a type;;="));

  c.push_back(request("PutJobs", kR, "PUT", "/v1/jobs", 405, "method-not-allowed"));
  c.push_back(request("PatchRender", kR, "PATCH", "/v1/render", 405, "method-not-allowed"));
  c.push_back(request("DeleteRender", kR, "DELETE", "/v1/render", 405, "method-not-allowed"));
  c.push_back(request("GetRender", kR, "GET", "/v1/render", 405, "method-not-allowed"));
  c.push_back(request("GetValidate", kR, "GET", "/v1/validate", 405, "method-not-allowed"));
  c.push_back(request("PostHealthz", kR, "POST", "/healthz", 405, "method-not-allowed"));
  c.push_back(request("PutJob", kR, "PUT", "/v1/jobs/{job}", 405, "method-not-allowed"));
  c.push_back(request("UnknownVersion", kR, "GET", "/v2/jobs", 404, "not-found"));
  c.push_back(request("EtcPasswdRoute", kR, "GET", "/etc/passwd", 404, "not-found"));
  c.push_back(request("DotDotInJobPath", kR, "GET", "/v1/jobs/../../etc/passwd", 404, "not-found"));
  c.push_back(request("EncodedDotDotInJobId", kR, "GET", "/v1/jobs/%2e%2e%2f%2e%2e%2fetc%2fpasswd", 404, "not-found"));
  c.push_back(request("EncodedNulInJobId", kR, "GET", "/v1/jobs/%00", 404, "not-found"));
  c.push_back(request("InvalidPercentEncoding", kR, "GET", "/v1/jobs/%zz%f", 404, "not-found"));
  c.push_back(request("JobIdOf4kChars", kR, "GET", "/v1/jobs/" + std::string(4000, 'f'), 404, "not-found"));
  c.push_back(request("UnknownJobImage", kR, "GET", "/v1/jobs/0123456789abcdef0123456789abcdef/image", 404, "not-found"));
  c.push_back(request("UnknownJobCancel", kR, "POST", "/v1/jobs/0123456789abcdef0123456789abcdef/cancel", 404,
                      "not-found"));
  c.push_back(request("UnknownJobDelete", kR, "DELETE", "/v1/jobs/ffffffffffffffffffffffffffffffff", 404, "not-found"));
  c.push_back(request("CancelFinishedJob", kR, "POST", "/v1/jobs/{job}/cancel", 409, "job-finished"));

  c.push_back(token("NoToken", "POST", "/v1/jobs", std::nullopt));
  c.push_back(token("WrongToken", "GET", "/v1/jobs", "Bearer wrong-token"));
  c.push_back(token("TokenPrefix", "POST", "/v1/render", std::string("Bearer ") + std::string(kToken).substr(0, 8)));
  c.push_back(token("TokenWithSuffix", "GET", "/v1/jobs/{job}", std::string("Bearer ") + kToken + "x"));
  c.push_back(token("EmptyBearer", "POST", "/v1/validate", "Bearer "));
  c.push_back(token("SchemeOnly", "GET", "/v1/jobs", "Bearer"));
  c.push_back(token("BasicAuth", "GET", "/v1/jobs/{job}/image", "Basic aG9zdGlsZTp0b2tlbg=="));
  c.push_back(token("TokenWithoutScheme", "DELETE", "/v1/jobs/{job}", std::string(kToken)));
  c.push_back(token("DoubleSpace", "GET", "/v1/jobs", std::string("Bearer  ") + kToken));
  c.push_back(token("TokenOf4kChars", "GET", "/v1/jobs", "Bearer " + std::string(4000, 't')));
  c.push_back(token("NoTokenUnknownRoute", "GET", "/v1/secret", std::nullopt));
  HostileCase inQuery = token("TokenInQuery", "GET", std::string("/v1/jobs?access_token=") + kToken, std::nullopt);
  c.push_back(inQuery);

  HostileCase big = request("BodyOver16MiB", kB, "POST", "/v1/jobs", 413, "payload-too-large");
  big.body = [](const CaseContext& ctx) { return std::string((16u << 20) + 1, ' ') + validBody(ctx); };
  c.push_back(big);
  HostileCase bigRender = request("BodyOver16MiBRender", kB, "POST", "/v1/render", 413, "payload-too-large");
  bigRender.body = [](const CaseContext& ctx) { return validBody(ctx) + std::string(17u << 20, '\n'); };
  c.push_back(bigRender);
  HostileCase getBody = request("BodyOnGet", kB, "GET", "/v1/jobs", 400, "invalid-parameter");
  getBody.body = [](const CaseContext&) { return std::string(1000, 'x'); };
  c.push_back(getBody);

  c.push_back(request("StateFilterUnknown", kP, "GET", "/v1/jobs?state=exploded", 400, "invalid-parameter"));
  c.push_back(request("PartialFlagGarbage", kP, "GET", "/v1/jobs/{job}/image?partial=maybe", 400, "invalid-parameter"));
  HostileCase accept = request("AcceptHtmlOnly", kP, "GET", "/v1/jobs/{job}/image", 406, "not-acceptable");
  accept.headers = {{"Accept", "text/html"}};
  c.push_back(accept);
  HostileCase acceptRender = request("AcceptNothingForRender", kP, "POST", "/v1/render", 406, "not-acceptable");
  acceptRender.headers = {{"Accept", "image/png;q=0, image/x-exr;q=0"}};
  acceptRender.body = validBody;
  c.push_back(acceptRender);
  HostileCase hugeKey = request("IdempotencyKeyOf4k", kP, "POST", "/v1/jobs", 400, "invalid-parameter");
  hugeKey.headers = {{"Idempotency-Key", std::string(4000, 'k')}};
  hugeKey.body = validBody;
  c.push_back(hugeKey);
  HostileCase longKey = request("IdempotencyKeyOf256", kP, "POST", "/v1/jobs", 400, "invalid-parameter");
  longKey.headers = {{"Idempotency-Key", std::string(256, 'k')}};
  longKey.body = validBody;
  c.push_back(longKey);
  HostileCase reused = request("IdempotencyKeyReused", kP, "POST", "/v1/jobs", 422, "idempotency-key-reused");
  reused.headers = {{"Idempotency-Key", kReusedKey}};
  reused.body = validBody;  // not the body the key was first used with
  c.push_back(reused);
  return c;
}

}  // namespace specula::test::hostile
