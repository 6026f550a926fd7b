#include "server/api_helpers.h"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cmath>
#include <thread>

#include "core/image/image_io.h"

namespace specula::test {

using nlohmann::json;

std::string backgroundScene(int width, int height, double background, int spp) {
  return json{{"image", {{"width", width}, {"height", height}}},
              {"render", {{"spp", spp}}},
              {"camera", {{"position", {0, 0, 5}}, {"look_at", {0, 0, 0}}}},
              {"background", background},
              {"objects", json::array()}}
      .dump();
}

std::string heavyScene(int width, int height, int spp, double background) {
  return json{{"image", {{"width", width}, {"height", height}}},
              {"render", {{"spp", spp}, {"light_samples", 16}}},
              {"camera", {{"position", {0, 0, 5}}, {"look_at", {0, 0, 0}}, {"fov_deg", 40}}},
              {"background", background},
              {"objects", {{{"type", "sphere"}, {"center", {0, 0, 0}}, {"radius", 1.2}, {"material", {{"color", 0.8}}}}}},
              {"lights",
               {{{"type", "area"},
                 {"corner", {-1, 3, -1}},
                 {"edge_u", {2, 0, 0}},
                 {"edge_v", {0, 0, 2}},
                 {"radiance", 5},
                 {"visible", false}}}}}
      .dump();
}

int srgb8(double v) {
  const double s = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
  return int(std::lround(255.0 * s));
}

json postJob(httplib::Client& c, const std::string& scene, int expectStatus, const httplib::Headers& headers) {
  const auto res = c.Post("/v1/jobs", headers, scene, "application/json");
  if (!res) {
    ADD_FAILURE() << "POST /v1/jobs: " << httplib::to_string(res.error());
    return json::object();
  }
  EXPECT_EQ(res->status, expectStatus) << res->body;
  return json::parse(res->body, nullptr, false);
}

json getStatus(httplib::Client& c, const std::string& id) {
  const auto res = c.Get("/v1/jobs/" + id);
  if (!res || res->status != 200) return json::object();
  return json::parse(res->body, nullptr, false);
}

json waitFor(httplib::Client& c, const std::string& id, const std::function<bool(const json&)>& done,
             std::chrono::seconds limit, std::chrono::milliseconds interval) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  json status;
  while (true) {
    status = getStatus(c, id);
    if (!status.is_discarded() && status.contains("state") && done(status)) return status;
    if (std::chrono::steady_clock::now() > deadline) {
      ADD_FAILURE() << "job " << id << " did not get there in " << limit.count() << " s; last status " << status.dump();
      return status;
    }
    std::this_thread::sleep_for(interval);
  }
}

json waitForState(httplib::Client& c, const std::string& id, const std::string& state, std::chrono::seconds limit) {
  return waitFor(c, id, [&](const json& s) { return s["state"] == state || isFinished(s); }, limit);
}

bool isFinished(const json& s) {
  const std::string st = s.value("state", "");
  return st == "succeeded" || st == "failed" || st == "canceled";
}

int connectLoopback(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(uint16_t(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (fd >= 0 && ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) return fd;
  if (fd >= 0) ::close(fd);
  return -1;
}

std::string readUntilClosed(int fd, std::chrono::seconds limit) {
  timeval tv{limit.count(), 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  std::string reply;
  char buf[4096];
  ssize_t n;
  while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) reply.append(buf, size_t(n));
  return reply;
}

std::string rawExchange(int port, const std::string& request, std::chrono::seconds limit) {
  const int fd = connectLoopback(port);
  std::string reply;
  if (fd >= 0 &&
      ::send(fd, request.data(), request.size(), MSG_NOSIGNAL) == ssize_t(request.size()))
    reply = readUntilClosed(fd, limit);
  if (fd >= 0) ::close(fd);
  return reply;
}

FloatImage decodeBody(const std::string& body) {
  return decodeImageMemory(std::vector<unsigned char>(body.begin(), body.end()));
}

int pixel8(const FloatImage& image, int x, int y, int ch) {
  return int(std::lround(image.rgb[(size_t(y) * image.width + x) * 3 + ch] * 255.0f));
}

}  // namespace specula::test
