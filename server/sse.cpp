#include "server/sse.h"

#include <chrono>
#include <string>

namespace specula::server {
namespace {

constexpr auto kPoll = std::chrono::milliseconds(200);
constexpr auto kKeepAlive = std::chrono::seconds(15);

struct StreamState {
  bool started = false;
  uint64_t eventId = 0;
  std::string last;
  std::chrono::steady_clock::time_point lastWrite;
};

bool send(httplib::DataSink& sink, StreamState& st, const char* event, const std::string& data) {
  const std::string text =
      std::string("event: ") + event + "\nid: " + std::to_string(++st.eventId) + "\ndata: " + data + "\n\n";
  st.lastWrite = std::chrono::steady_clock::now();
  return sink.write(text.data(), text.size());
}

}  // namespace

void streamJobEvents(httplib::Response& res, std::string id, const JobBackend& jobs) {
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Accel-Buffering", "no");  // tell proxies not to hold events back
  auto st = std::make_shared<StreamState>();
  res.set_chunked_content_provider(
      "text/event-stream", [id = std::move(id), &jobs, st](size_t, httplib::DataSink& sink) {
        // At most one status event per poll; the final one as soon as the job ends. The provider
        // runs outside the route's exception handling: a backend that cannot answer now (the
        // cluster's database restarting) ends the stream, and the client reconnects.
        std::optional<api::JobStatus> status;
        try {
          if (st->started) jobs.waitFinished(id, kPoll);
          st->started = true;
          status = jobs.status(id);
        } catch (const std::exception&) {
          return false;
        }
        if (!status) {  // removed meanwhile: the stream ends
          sink.done();
          return true;
        }
        const api::JobStatus& s = *status;
        std::string text = api::toJson(s).dump();
        if (api::isTerminal(s.state)) {
          if (!send(sink, *st, "done", text)) return false;
          sink.done();
          return true;
        }
        if (text != st->last) {
          st->last = std::move(text);
          return send(sink, *st, "status", st->last);
        }
        if (std::chrono::steady_clock::now() - st->lastWrite > kKeepAlive) {
          st->lastWrite = std::chrono::steady_clock::now();
          static const std::string ping = ": keep-alive\n\n";
          return sink.write(ping.data(), ping.size());
        }
        return sink.is_writable();  // a client that left ends the stream within one poll
      });
}

}  // namespace specula::server
