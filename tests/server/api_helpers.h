#pragma once
// Scenes and client steps the server tests share: tiny scenes with a known answer, a heavy scene
// that runs for minutes unless canceled, and polling with deadlines (never a fixed sleep).
#include <chrono>
#include <functional>
#include <string>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "core/image/float_image.h"

namespace specula::test {

// Nothing but a uniform background of `background` (linear): every pixel is that radiance.
std::string backgroundScene(int width, int height, double background = 0.5, int spp = 1);
// A lit sphere under an area light with many light samples on `background`: minutes of work at
// the default spp; the corners of the image see only the background.
std::string heavyScene(int width = 64, int height = 64, int spp = 65536, double background = 0.5);

// The exact sRGB encoding of a linear value in [0, 1], in 8 bits (the known answer: 0.5 -> 188).
int srgb8(double linear);

nlohmann::json postJob(httplib::Client& c, const std::string& scene, int expectStatus = 202,
                       const httplib::Headers& headers = {});
nlohmann::json getStatus(httplib::Client& c, const std::string& id);
// Polls the job every `interval` until `done` holds for its status (or `limit` passes); returns the
// last status.
nlohmann::json waitFor(httplib::Client& c, const std::string& id, const std::function<bool(const nlohmann::json&)>& done,
                       std::chrono::seconds limit = std::chrono::seconds(60),
                       std::chrono::milliseconds interval = std::chrono::milliseconds(20));
nlohmann::json waitForState(httplib::Client& c, const std::string& id, const std::string& state,
                            std::chrono::seconds limit = std::chrono::seconds(60));
bool isFinished(const nlohmann::json& status);

// A TCP connection to 127.0.0.1:port; -1 if it cannot be made. For raw-socket tests.
int connectLoopback(int port);
// All the peer writes on `fd` until it closes, or until `limit` passes without a byte.
std::string readUntilClosed(int fd, std::chrono::seconds limit);

// Sends `request` as is over a fresh connection and returns all the server wrote until it closed
// (or `limit` passed): for requests httplib's client would not send.
std::string rawExchange(int port, const std::string& request, std::chrono::seconds limit = std::chrono::seconds(10));

FloatImage decodeBody(const std::string& body);
// The 8-bit value of channel `ch` of pixel (x, y) of a decoded PNG.
int pixel8(const FloatImage& image, int x, int y, int ch = 0);

}  // namespace specula::test
