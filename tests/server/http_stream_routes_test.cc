// Per-request event streams (HttpReply::stream): one server, two live sessions each behind its
// own HttpApi; an events request for one streams that session's messages only, and the
// sessions' message hooks are let go when the server stops while the sessions live on.
// clang-format off
#include "gairl/core/paths.h"
#include "gairl/server/http_api.h"
#include "gairl/server/http_server.h"
#include "gairl/server/live_session.h"
#include <httplib.h>
// clang-format on
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace gairl::test {
namespace {

using namespace std::chrono_literals;

const std::string kStreamRoutesToken = "fedcba9876543210fedcba9876543210";

LiveSessionConfig stream_routes_watch(const std::string& env) {
  LiveSessionConfig c;
  c.mode = "watch";
  c.env = env;
  return c;
}

// A live session and its routes, owned together (the routes refer to the session).
struct OwnedLiveRoutes {
  OwnedLiveRoutes(const std::string& env, const HttpServerConfig& hc)
      : session(stream_routes_watch(env)), api(session, hc) {}
  LiveSession session;
  HttpApi api;
};

// /a/… and /b/… go to session a's or b's routes (path prefix cut off); events streams carry
// the session they came from.
class TwoSessionRoutes : public HttpRoutesWithoutStream {
 public:
  explicit TwoSessionRoutes(const HttpServerConfig& hc)
      : a_(std::make_shared<OwnedLiveRoutes>("CartPole-v1", hc)),
        b_(std::make_shared<OwnedLiveRoutes>("MountainCar-v0", hc)) {}
  HttpReply handle(const HttpRequestView& r) const override {
    const bool is_a = r.target.substr(0, 3) == "/a/";
    if (!is_a && r.target.substr(0, 3) != "/b/") return http_error_reply(404, "a or b");
    const std::shared_ptr<OwnedLiveRoutes>& own = is_a ? a_ : b_;
    HttpRequestView v = r;
    v.target = r.target.substr(2);
    HttpReply reply = own->api.handle(v);
    if (reply.events) reply.stream = std::shared_ptr<const HttpRoutes>(own, &own->api);
    return reply;
  }
  void set_port(int port) override {
    a_->api.set_port(port);
    b_->api.set_port(port);
  }

  std::shared_ptr<OwnedLiveRoutes> a_, b_;
};

TEST(HttpStreamRoutes, EachStreamCarriesItsOwnSessionAndHooksAreLetGoAtStop) {
  HttpServerConfig hc;
  hc.port = 0;
  hc.token = kStreamRoutesToken;
  hc.web_dir = find_data("web/index.html").parent_path();
  hc.ping_s = 0.2;  // a closed stream is noticed at its next ping
  TwoSessionRoutes* routes = nullptr;
  auto server = std::make_unique<HttpServer>(
      [&routes](const HttpServerConfig& c) {
        auto r = std::make_unique<TwoSessionRoutes>(c);
        routes = r.get();
        return r;
      },
      hc);
  const int port = server->start();
  ASSERT_NE(routes, nullptr);
  const std::shared_ptr<OwnedLiveRoutes> a = routes->a_, b = routes->b_;

  std::mutex mu;
  std::string stream_a;
  std::atomic<bool> open{false};
  std::thread reader([&] {
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(10, 0);
    c.Get(("/a/api/events?token=" + kStreamRoutesToken).c_str(), [&](const char* d, size_t n) {
      std::lock_guard lk(mu);
      stream_a.append(d, n);
      open = true;
      return stream_a.find("line-a-2") == std::string::npos;
    });
  });
  for (int i = 0; i < 500 && !open; ++i) std::this_thread::sleep_for(10ms);
  ASSERT_TRUE(open);
  EXPECT_EQ(a->session.watchers.load(), 1);  // counted in its own session, not the server's
  EXPECT_EQ(b->session.watchers.load(), 0);
  // Published after the stream opened: the hook set at the open wakes it.
  b->session.log("line-b-1");
  a->session.log("line-a-1");
  a->session.log("line-a-2");
  reader.join();
  {
    std::lock_guard lk(mu);
    EXPECT_NE(stream_a.find("\"mode\":\"watch\""), std::string::npos) << stream_a;
    EXPECT_NE(stream_a.find("line-a-1"), std::string::npos) << stream_a;
    EXPECT_EQ(stream_a.find("line-b-1"), std::string::npos) << stream_a;
    EXPECT_EQ(stream_a.find("MountainCar"), std::string::npos);
  }
  // Each prefix answers its own session's state.
  httplib::Client c("127.0.0.1", port);
  const httplib::Headers auth = {{"Authorization", "Bearer " + kStreamRoutesToken}};
  EXPECT_NE(c.Get("/b/api/state", auth)->body.find("MountainCar-v0"), std::string::npos);
  EXPECT_NE(c.Get("/a/api/state", auth)->body.find("CartPole-v1"), std::string::npos);
  for (int i = 0; i < 500 && a->session.watchers.load() > 0; ++i) std::this_thread::sleep_for(10ms);
  EXPECT_EQ(a->session.watchers.load(), 0);  // the closed stream left its session's count
  server->stop();
  server.reset();
  // The sessions outlive the server: publishing now must not reach the destroyed transport
  // (AddressSanitizer reports it if the hook were still set).
  a->session.log("after the server");
  a->session.stop();
}

}  // namespace
}  // namespace gairl::test
