// Every problem the factories make has a type of the catalogue (api/problem_types.h), with the
// catalogue's status and title: the catalogue is what api/openapi.yaml's enum of types lists.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <set>
#include <stdexcept>

#include "api/problem.h"
#include "api/problem_types.h"

using namespace specula::api;

namespace {

std::vector<Problem> everyFactory() {
  const SceneError error(std::vector<SceneIssue>{{"/image/width", "must be positive"}});
  return {problems::invalidJson(error),
          problems::invalidScene(error),
          problems::invalidParameter("x"),
          problems::unauthorized(),
          problems::notFound("x"),
          problems::methodNotAllowed("PUT", "GET"),
          problems::methodNotAllowed("PUT", ""),
          problems::notAcceptable("x"),
          problems::imageNotReady("j", "running"),
          problems::noImage("j", "failed"),
          problems::jobFinished("j", "succeeded"),
          problems::payloadTooLarge(16),
          problems::imageTooLarge(100, 10),
          problems::unsupportedMediaType("text/plain"),
          problems::headersTooLarge(100, 8192, 65536),
          problems::uriTooLong(8192),
          problems::requestTimeout(10, 60),
          problems::tooManyConnections(512),
          problems::backendUnavailable("the cluster database is unavailable: x"),
          problems::rangeNotSatisfiable(),
          problems::idempotencyKeyReused("j"),
          problems::queueFull(3),
          problems::renderFailed("j", "memory_limit", "x"),
          problems::renderFailed("j", "timeout", "x"),
          problems::internalError("x"),
          problems::shuttingDown(),
          problems::storageUnavailable("x"),
          problems::serviceUnavailable(),
          problems::otherError(418),
          problems::otherError(502)};
}

TEST(ProblemCatalogue, ListsTheDocumentedTypesOnce) {
  // The known answer: the types api/openapi.yaml documents, plus the ones added with the catalogue.
  const std::vector<std::string> expected = {
      "invalid-json",  "invalid-scene",      "invalid-parameter", "bad-request",
      "unauthorized",  "not-found",          "method-not-allowed", "not-acceptable",
      "request-timeout", "image-not-ready", "no-image",         "job-finished",      "payload-too-large",
      "image-too-large", "scene-too-large",  "uri-too-long",      "unsupported-media-type",
      "range-not-satisfiable", "idempotency-key-reused", "queue-full", "headers-too-large",
      "render-failed", "internal",           "shutting-down",     "storage-unavailable",
      "service-unavailable"};
  EXPECT_EQ(problemSlugs(), expected);
  EXPECT_EQ(std::set<std::string>(expected.begin(), expected.end()).size(), expected.size());
  EXPECT_THROW(problemType("http-405"), std::logic_error);
  EXPECT_EQ(problemType("range-not-satisfiable").status, 416);
}

TEST(ProblemCatalogue, EveryFactoryMakesACatalogueType) {
  std::set<std::string> made;
  for (const Problem& p : everyFactory()) {
    const nlohmann::json j = p.toJson();
    const std::string type = j["type"];
    ASSERT_EQ(type.rfind(kProblemTypeBase, 0), 0u) << type;
    const std::string slug = type.substr(std::string(kProblemTypeBase).size());
    const ProblemType& entry = problemType(slug);  // throws when not in the catalogue
    EXPECT_EQ(j["title"], entry.title) << slug;
    if (slug != "bad-request" && slug != "internal") {
      EXPECT_EQ(p.status, entry.status) << slug;
    }
    made.insert(slug);
  }
  // ... and every catalogue type is made by some factory (none is documented but unused).
  for (const std::string& slug : problemSlugs()) EXPECT_EQ(made.count(slug), 1u) << slug;
}

TEST(ProblemCatalogue, OtherStatusesKeepTheirStatusUnderACatchAllType) {
  const Problem teapot = problems::otherError(418);
  EXPECT_EQ(teapot.slug, "bad-request");
  EXPECT_EQ(teapot.status, 418);
  EXPECT_EQ(teapot.toJson()["status"], 418);
  const Problem gateway = problems::otherError(502);
  EXPECT_EQ(gateway.slug, "internal");
  EXPECT_EQ(gateway.status, 502);
  // A 405 whose allowed methods are unknown names none (no Allow header follows from it).
  EXPECT_FALSE(problems::methodNotAllowed("PUT", "").extensions.contains("allow"));
  EXPECT_EQ(problems::methodNotAllowed("PUT", "GET").extensions["allow"], "GET");
}

}  // namespace

// api/openapi.yaml's enum of problem types is the catalogue, no more and no less: every URI the
// document names under problems/ is a catalogue type, and every catalogue type is in it.
TEST(ProblemCatalogueTest, OpenApiEnumIsTheCatalogue) {
  std::ifstream in(std::string(SPECULA_SOURCE_DIR) + "/api/openapi.yaml");
  ASSERT_TRUE(in) << "cannot read api/openapi.yaml";
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string base = "- https://specula.dev/problems/";  // the enum's items
  std::set<std::string> listed;
  for (size_t at = text.find(base); at != std::string::npos; at = text.find(base, at + 1)) {
    const size_t from = at + base.size();
    listed.insert(text.substr(from, text.find_first_of("\n \"", from) - from));
  }
  const std::vector<std::string> slugs = problemSlugs();
  EXPECT_EQ(listed, std::set<std::string>(slugs.begin(), slugs.end()));
}
