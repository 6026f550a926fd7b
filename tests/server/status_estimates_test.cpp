// The error estimate a job reports, against the true error of a scene with a closed-form answer:
// a diffuse plane under a rectangular light, whose radiance is Lambert's polygon irradiance times
// rho / pi, sampled by area (random sampler: independent samples, so the estimate is honest).
// Also: which jobs have no estimate, and that SSE events carry the ETA and the estimate.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/render/camera.h"
#include "server/api_helpers.h"
#include "server/server_process.h"
#include "support/closed_forms.h"

namespace specula::test {
namespace {

using nlohmann::json;

constexpr int kW = 64, kH = 48;
constexpr double kRho = 0.5, kRadiance = 4.0;
const Vec3 kCorner{-0.5f, 1.0f, -0.4f}, kEdgeU{1.0f, 0, 0}, kEdgeV{0, 0, 0.8f};

json planeUnderAreaLight(int spp, const char* sampler) {
  return {{"image", {{"width", kW}, {"height", kH}, {"format", "exr"}}},
          {"render", {{"spp", spp}, {"sampler", sampler}, {"light_sampling", "area"}, {"seed", 5}}},
          {"camera", {{"position", {0, 2.5, 0.001}}, {"look_at", {0, 0, 0}}, {"up", {0, 0, -1}}, {"fov_deg", 60}}},
          {"objects", {{{"type", "plane"}, {"point", {0, 0, 0}}, {"normal", {0, 1, 0}}, {"material", {{"color", kRho}}}}}},
          {"lights",
           {{{"type", "area"},
             {"corner", {kCorner.x, kCorner.y, kCorner.z}},
             {"edge_u", {kEdgeU.x, kEdgeU.y, kEdgeU.z}},
             {"edge_v", {kEdgeV.x, kEdgeV.y, kEdgeV.z}},
             {"radiance", kRadiance},
             {"visible", false}}}}};
}

// The exact mean radiance of each pixel (the closed form averaged over an 8x8 grid in the pixel,
// as the box filter averages it), and the relative RMSE of `image` against it (luminance; grey here).
double trueRelativeRmse(const FloatImage& image) {
  CameraDesc cd;
  cd.position = {0, 2.5f, 0.001f};
  cd.lookAt = {0, 0, 0};
  cd.up = {0, 0, -1};
  cd.fovDeg = 60;
  const Camera cam(cd, kW, kH);
  const std::vector<Vec3> light = {kCorner, kCorner + kEdgeU, kCorner + kEdgeU + kEdgeV, kCorner + kEdgeV};
  double se = 0, sum = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      double exact = 0;
      for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 8; ++i) {
          Vec3 p;
          EXPECT_TRUE(planeHitAt(cam, x + (i + 0.5f) / 8, y + (j + 0.5f) / 8, p));
          exact += kRho / M_PI * polygonIrradiance(light, p, {0, 1, 0}, kRadiance) / 64;
        }
      const size_t k = (size_t(y) * kW + x) * 3;
      const double got = luminance(Color(image.rgb[k], image.rgb[k + 1], image.rgb[k + 2]));
      se += (got - exact) * (got - exact);
      sum += exact;
    }
  const double n = double(kW) * kH;
  return std::sqrt(se / n) / (sum / n);
}

TEST(StatusEstimates, ErrorEstimateMatchesTheTrueErrorOfAClosedFormScene) {
  ServerProcess server;
  auto c = server.client();
  for (int spp : {4, 16, 64}) {
    const json scene = planeUnderAreaLight(spp, "random");
    const std::string id = postJob(*c, scene.dump())["id"];
    const json s = waitForState(*c, id, "succeeded");
    ASSERT_EQ(s["state"], "succeeded") << s.dump();
    const auto image = c->Get("/v1/jobs/" + id + "/image");
    ASSERT_EQ(image->status, 200);
    const double truth = trueRelativeRmse(decodeBody(image->body));
    const double reported = s["result"]["error_estimate"].get<double>();
    SCOPED_TRACE("spp " + std::to_string(spp) + ": reported " + std::to_string(reported) + ", true " +
                 std::to_string(truth));
    std::printf("spp %d: error estimate %.4f, true relative RMSE %.4f\n", spp, reported, truth);
    EXPECT_GT(truth, 0.005) << "the scene must be noisy for the comparison to mean anything";
    EXPECT_GT(reported, 0.9 * truth);
    EXPECT_LT(reported, 1.1 * truth);
    EXPECT_EQ(s["progress"]["error_estimate"], s["result"]["error_estimate"]);
  }
}

TEST(StatusEstimates, NoEstimateWhereTheSamplerCannotGiveAnHonestOne) {
  ServerProcess server;
  auto c = server.client();
  // Halves of one stratified pattern are not independent: no estimate, rather than a wrong one.
  const std::string id = postJob(*c, planeUnderAreaLight(16, "stratified").dump())["id"];
  const json s = waitForState(*c, id, "succeeded");
  EXPECT_TRUE(s["result"]["error_estimate"].is_null()) << s.dump();
  EXPECT_TRUE(s["progress"]["error_estimate"].is_null()) << s.dump();
  // With a target the stratified sampler runs two independent replicates: an estimate, below it.
  json adaptive = planeUnderAreaLight(256, "stratified");
  adaptive["render"]["target_error"] = 0.05;
  const json a = waitForState(*c, postJob(*c, adaptive.dump())["id"], "succeeded");
  ASSERT_TRUE(a["result"]["error_estimate"].is_number()) << a.dump();
  EXPECT_LT(a["result"]["error_estimate"].get<double>(), 0.05);
}

TEST(StatusEstimates, EventsCarryTheEtaAndTheEstimate) {
  ServerProcess server{ServerOptions{{"--max-spp", "65536"}}};
  auto c = server.client();
  const std::string id = postJob(*c, planeUnderAreaLight(4096, "random").dump())["id"];
  std::string stream;
  c->Get("/v1/jobs/" + id + "/events", [&](const char* data, size_t n) {
    stream.append(data, n);
    return true;
  });
  // Every status event is a whole JobStatus with both keys; the last (done) has eta 0.
  size_t events = 0, withEta = 0;
  json done;
  for (size_t at = stream.find("data: "); at != std::string::npos; at = stream.find("data: ", at + 1)) {
    const json s = json::parse(stream.substr(at + 6, stream.find('\n', at) - at - 6));
    ASSERT_TRUE(s["progress"].contains("eta_s") && s["progress"].contains("error_estimate")) << s.dump();
    ++events;
    if (s["progress"]["eta_s"].is_number()) ++withEta;
    done = s;
  }
  EXPECT_GE(events, 2u);
  EXPECT_GE(withEta, 1u);
  EXPECT_EQ(done["state"], "succeeded");
  EXPECT_EQ(done["progress"]["eta_s"], 0.0);
  EXPECT_TRUE(done["progress"]["error_estimate"].is_number());
}

}  // namespace
}  // namespace specula::test
