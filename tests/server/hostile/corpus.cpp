#include "server/hostile/hostile_case.h"

namespace specula::test::hostile {

using nlohmann::json;

json validScene() {
  return {{"image", {{"width", 8}, {"height", 8}}},
          {"render", {{"spp", 1}}},
          {"camera", {{"position", {0, 0, 5}}, {"look_at", {0, 0, 0}}}},
          {"background", 0.2},
          {"objects", {{{"type", "sphere"}, {"center", {0, 0, 0}}, {"radius", 1}, {"material", {{"color", 0.5}}}}}},
          {"lights", {{{"type", "point"}, {"position", {3, 5, 4}}, {"intensity", 40}}}}};
}

namespace {

// The three endpoints that read a scene, taken in turn so that each sees every family.
std::string nextSceneEndpoint() {
  static const char* const kEndpoints[] = {"/v1/validate", "/v1/jobs", "/v1/render"};
  static size_t next = 0;
  return kEndpoints[next++ % 3];
}

}  // namespace

HostileCase sceneCase(std::string name, std::string category, Mutation mutate, std::string pointer, int status,
                      std::string slug) {
  HostileCase c;
  c.name = std::move(name);
  c.category = std::move(category);
  c.path = nextSceneEndpoint();
  c.body = [mutate = std::move(mutate)](const CaseContext& ctx) {
    json s = validScene();
    mutate(s, ctx);
    return s.dump();
  };
  c.status = status;
  c.slug = std::move(slug);
  c.pointer = std::move(pointer);
  return c;
}

HostileCase textCase(std::string name, std::string category, std::function<std::string(const CaseContext&)> body,
                     int status, std::string slug, std::string pointer) {
  HostileCase c;
  c.name = std::move(name);
  c.category = std::move(category);
  c.path = nextSceneEndpoint();
  c.body = std::move(body);
  c.status = status;
  c.slug = std::move(slug);
  c.pointer = std::move(pointer);
  return c;
}

std::vector<HostileCase> allCases() {
  std::vector<HostileCase> all;
  for (auto family : {jsonCases, sceneCases, assetCases, httpCases, rawCases})
    for (HostileCase& c : family()) all.push_back(std::move(c));
  return all;
}

}  // namespace specula::test::hostile
