// Operations: liveness, readiness, Prometheus metrics, the OpenAPI document and the scene JSON
// Schema.
#include "server/http_routes.h"
#include "server/http_util.h"
#include "specula_openapi_yaml.h"        // generated from api/openapi.yaml at configure time
#include "specula_scene_schema_json.h"  // generated from api/scene.schema.json at configure time

namespace specula::server {

std::vector<Route> opsRoutes(RouteContext& ctx) {
  std::vector<Route> routes;
  // Liveness: /livez (the Kubernetes name) and /healthz answer the same.
  for (const char* path : {"/livez", "/healthz"})
    routes.push_back({"GET", path, path,
                      [](const httplib::Request&, httplib::Response& res) {
                        http::sendJson(res, 200, {{"status", "ok"}});
                      },
                      true});
  routes.push_back({"GET", "/readyz", "/readyz",
                    [&ctx](const httplib::Request&, httplib::Response& res) {
                      if (!ctx.jobs.accepting()) return http::sendProblem(res, api::problems::shuttingDown());
                      std::string why;
                      if (!ctx.jobs.ready(why)) return http::sendProblem(res, api::problems::backendUnavailable(why));
                      http::sendJson(res, 200, {{"status", "ready"}});
                    },
                    true});
  routes.push_back({"GET", "/metrics", "/metrics",
                    [&ctx](const httplib::Request&, httplib::Response& res) {
                      res.set_content(ctx.metrics.exposition(ctx.jobs.gauges()), "text/plain; version=0.0.4; charset=utf-8");
                    },
                    true});
  routes.push_back({"GET", "/v1/openapi\\.yaml", "/v1/openapi.yaml",
                    [](const httplib::Request&, httplib::Response& res) {
                      res.set_content(kSpeculaOpenApiYaml, "application/yaml");
                    },
                    true});
  routes.push_back({"GET", "/v1/scene\\.schema\\.json", "/v1/scene.schema.json",
                    [](const httplib::Request&, httplib::Response& res) {
                      res.set_content(kSpeculaSceneSchemaJson, "application/schema+json");
                    },
                    true});
  return routes;
}

}  // namespace specula::server
