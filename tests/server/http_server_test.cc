// HTTP API tests of server/http_server.h against a live server on a free loopback port: token,
// Origin, body size, bad JSON and values, controls, many watchers at once, and that an
// acknowledged press is in the durable log.
#include "gairl/server/http_server.h"

#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

#include "gairl/core/error.h"
#include "gairl/core/paths.h"
#include "gairl/envs/registry.h"
#include "gairl/server/serve.h"
#include "http_fixture.h"

namespace gairl {
namespace {

using namespace std::chrono_literals;
using test::HttpServerTest;
using test::kToken;

TEST_F(HttpServerTest, TokenIsRequiredOnEveryApiRoute) {
  start();
  auto c = client();
  for (const char* path : {"/api/state", "/api/events"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 401) << path;
    r = c.Get(path, {{"Authorization", "Bearer wrong-token-wrong-token-wrong-tok"}});
    EXPECT_EQ(r->status, 401) << path;
    r = c.Get((std::string(path) + "?token=" + kToken.substr(0, 31) + "0").c_str());
    EXPECT_EQ(r->status, 401) << path;
  }
  for (const char* path : {"/api/feedback", "/api/control"}) {
    auto r = c.Post(path, R"({"action":"pause"})", "application/json");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 401) << path;
  }
  EXPECT_FALSE(session_->state()["paused"].get<bool>());
  auto r = c.Get("/api/state", auth());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(nlohmann::json::parse(r->body)["env"].get<std::string>(), "CartPole-v1");
  r = c.Get(("/api/state?token=" + kToken).c_str());
  EXPECT_EQ(r->status, 200);
  // The page itself is static and public; its files only, nothing else of web/.
  r = c.Get("/");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_NE(r->body.find("<canvas"), std::string::npos);
  EXPECT_EQ(r->get_header_value("Referrer-Policy"), "no-referrer");
  EXPECT_EQ(c.Get("/app.js")->status, 200);
  EXPECT_EQ(c.Get("/scene.js")->status, 200);
  EXPECT_EQ(c.Get("/package.json")->status, 404);
  EXPECT_NE(c.Get("/../CMakeLists.txt")->status, 200);
}

TEST_F(HttpServerTest, ForeignOriginIsRefused) {
  start();
  httplib::Headers h = auth();
  h.emplace("Origin", "http://evil.example");
  auto r = post("/api/control", R"({"action":"pause"})", h);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403);
  EXPECT_FALSE(session_->state()["paused"].get<bool>());
  show_steps(3);
  r = post("/api/feedback", R"({"value":1,"step_id":1,"client_time":1.0})", h);
  EXPECT_EQ(r->status, 403);
  h = auth();
  h.emplace("Origin", "null");
  EXPECT_EQ(post("/api/control", R"({"action":"pause"})", h)->status, 403);
  // The page's own origin is accepted.
  h = auth();
  h.emplace("Origin", "http://127.0.0.1:" + std::to_string(port_));
  r = post("/api/control", R"({"action":"pause"})", h);
  EXPECT_EQ(r->status, 200);
  EXPECT_TRUE(session_->state()["paused"].get<bool>());
  EXPECT_EQ(load_feedback_log(log_path()).events.size(), 0u);
}

TEST_F(HttpServerTest, OversizedBodyIsRefused) {
  start();
  show_steps(3);
  std::string big =
      R"({"value":1,"step_id":1,"client_time":1.0,"pad":")" + std::string(4000, 'x') + "\"}";
  auto r = post("/api/feedback", big);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413);
  EXPECT_EQ(load_feedback_log(log_path()).events.size(), 0u);
}

TEST_F(HttpServerTest, MalformedOrUnknownInputIs400AndChangesNothing) {
  start();
  show_steps(5);
  const std::vector<std::string> bad_feedback = {
      "{not json",
      "[1, 2]",
      R"({"value":3,"step_id":2,"client_time":1.0})",  // CartPole's N is 2
      R"({"value":-3,"step_id":2,"client_time":1.0})",
      R"({"value":0,"step_id":2,"client_time":1.0})",
      R"({"value":"1","step_id":2,"client_time":1.0})",
      R"({"value":1,"step_id":2.5,"client_time":1.0})",
      R"({"value":1,"step_id":99,"client_time":1.0})",  // never shown
      R"({"value":1,"client_time":1.0})",
      R"({"value":1,"step_id":2})",
      R"({"value":1,"step_id":2,"client_time":1.0,"extra":true})",
  };
  for (const std::string& b : bad_feedback) {
    auto r = post("/api/feedback", b);
    ASSERT_TRUE(r) << b;
    EXPECT_EQ(r->status, 400) << b << " → " << r->body;
    EXPECT_TRUE(nlohmann::json::parse(r->body).contains("error")) << b;
  }
  // The wrong content type is refused too.
  auto r = client().Post("/api/feedback", auth(), R"({"value":1,"step_id":2,"client_time":1})",
                         "text/plain");
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(load_feedback_log(log_path()).events.size(), 0u);
  EXPECT_EQ(source_->stats().presses, 0);

  const std::vector<std::string> bad_control = {"{",
                                                R"({"action":"jump"})",
                                                R"({"action":"speed"})",
                                                R"({"action":"speed","fps":0})",
                                                R"({"action":"speed","fps":61})",
                                                R"({"action":"speed","fps":"fast"})",
                                                R"({"action":"pause","fps":10})",
                                                R"({"action":1})",
                                                R"({"verb":"pause"})"};
  for (const std::string& b : bad_control) {
    r = post("/api/control", b);
    ASSERT_TRUE(r) << b;
    EXPECT_EQ(r->status, 400) << b;
  }
  const nlohmann::json s = session_->state();
  EXPECT_FALSE(s["paused"].get<bool>());
  EXPECT_EQ(s["fps"].get<double>(), 1000.0);
  EXPECT_EQ(client().Get("/api/nothing", auth())->status, 404);
}

TEST_F(HttpServerTest, AcknowledgedPressIsInTheLog) {
  start();
  show_steps(30);
  auto r = post("/api/feedback", R"({"value":-1,"step_id":25,"client_time":12.5})");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const nlohmann::json j = nlohmann::json::parse(r->body);
  EXPECT_EQ(j["press"].get<int>(), 0);
  ASSERT_EQ(j["credited"].size(), 1u);
  EXPECT_EQ(j["credited"][0]["episode"].get<int>(), shown_[25].episode);
  EXPECT_EQ(j["credited"][0]["step"].get<int>(), shown_[25].step);
  // Read back right after the answer, from the file, not from memory.
  const LoadedFeedbackLog log = load_feedback_log(log_path());
  ASSERT_EQ(log.events.size(), 1u);
  EXPECT_EQ(log.events[0].value, -1.0);
  EXPECT_EQ(log.events[0].step_id(), shown_[25]);
  EXPECT_EQ(log.events[0].time_given, 12.5);
  EXPECT_EQ(log.events[0].received_at, shown_[29]);
  EXPECT_FALSE(log.torn_tail);
  // +N goes through as well, and the counts follow.
  r = post("/api/feedback", R"({"value":2,"step_id":29,"client_time":13.0})");
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(load_feedback_log(log_path()).events.size(), 2u);
  const nlohmann::json s = nlohmann::json::parse(client().Get("/api/state", auth())->body);
  EXPECT_EQ(s["feedback"]["presses"].get<int>(), 2);
  EXPECT_EQ(s["feedback"]["goal"].get<int>(), 1);
  EXPECT_EQ(s["feedback"]["bad"].get<int>(), 1);
}

TEST_F(HttpServerTest, PauseSpeedAndReset) {
  start("train", 32, 200);
  start_driver();
  std::this_thread::sleep_for(100ms);
  ASSERT_EQ(post("/api/control", R"({"action":"pause"})")->status, 200);
  std::this_thread::sleep_for(50ms);
  const int64_t frozen = session_->state()["frames"].get<int64_t>();
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(session_->state()["frames"].get<int64_t>(), frozen);  // blocked while paused
  ASSERT_EQ(post("/api/control", R"({"action":"resume"})")->status, 200);
  ASSERT_EQ(post("/api/control", R"({"action":"speed","fps":20})")->status, 200);
  std::this_thread::sleep_for(30ms);
  const int64_t a = session_->state()["frames"].get<int64_t>();
  std::this_thread::sleep_for(500ms);
  const int64_t b = session_->state()["frames"].get<int64_t>();
  EXPECT_GT(b, frozen);
  EXPECT_GE(b - a, 7);  // 20 fps for 0.5 s: 10 frames
  EXPECT_LE(b - a, 12);
  ASSERT_EQ(post("/api/control", R"({"action":"reset"})")->status, 200);
  for (int i = 0; i < 200 && !interrupted_; ++i) std::this_thread::sleep_for(5ms);
  EXPECT_TRUE(interrupted_);  // show() threw: the serve loop starts a new run
}

TEST_F(HttpServerTest, TwentyWatchersSeeTheSameFrames) {
  constexpr int kWatchers = 20;
  start("train", kWatchers, 200);
  start_driver();
  std::vector<std::thread> watchers;
  std::vector<std::vector<int64_t>> ids(kWatchers);
  std::atomic<int> done{0};
  std::atomic<bool> checked{false};  // streams stay open until the 21st has been refused
  for (int w = 0; w < kWatchers; ++w)
    watchers.emplace_back([&, w] {
      httplib::Client c("127.0.0.1", port_);
      c.set_read_timeout(5, 0);
      std::string buf;
      c.Get(("/api/events?token=" + kToken).c_str(), [&](const char* d, size_t n) {
        buf.append(d, n);
        size_t pos;
        while ((pos = buf.find("\n\n")) != std::string::npos) {
          const std::string msg = buf.substr(0, pos);
          buf.erase(0, pos + 2);
          if (msg.rfind("event: frame\n", 0) == 0) {
            const auto j = nlohmann::json::parse(msg.substr(msg.find("data: ") + 6));
            ids[w].push_back(j["id"].get<int64_t>());
            EXPECT_TRUE(j["scene"]["shapes"].is_array());
          }
        }
        return ids[w].size() < 40 || !checked;
      });
      ++done;
    });
  // While they all watch, one more is refused.
  for (int i = 0; i < 400 && session_->watchers.load() < kWatchers; ++i)
    std::this_thread::sleep_for(5ms);
  EXPECT_EQ(session_->watchers.load(), kWatchers);
  auto extra = client().Get(("/api/events?token=" + kToken).c_str());
  ASSERT_TRUE(extra);
  EXPECT_EQ(extra->status, 503);
  // Feedback still gets through with every stream open (on a shown step: on a loaded machine
  // the watchers can all be connected before the driver has shown the first frame).
  for (int i = 0; i < 400 && session_->state()["frames"].get<int64_t>() < 1; ++i)
    std::this_thread::sleep_for(5ms);
  const int64_t f = session_->state()["frames"].get<int64_t>() - 1;
  ASSERT_GE(f, 0) << "no frame shown in 2 s";
  auto r = post("/api/feedback",
                R"({"value":1,"step_id":)" + std::to_string(f) + R"(,"client_time":1.0})");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  checked = true;
  for (auto& t : watchers) t.join();
  EXPECT_EQ(done.load(), kWatchers);
  for (int w = 0; w < kWatchers; ++w) {
    ASSERT_GE(ids[w].size(), 40u) << w;
    // In order and without gaps: nobody fell behind at 200 fps.
    for (size_t i = 1; i < ids[w].size(); ++i) EXPECT_EQ(ids[w][i], ids[w][i - 1] + 1) << w;
  }
  // Closed streams are counted out again.
  for (int i = 0; i < 400 && session_->watchers.load() > 0; ++i) std::this_thread::sleep_for(5ms);
  EXPECT_EQ(session_->watchers.load(), 0);
}

TEST_F(HttpServerTest, MetricsReachTheStateAndTheStream) {
  start();
  // Before the learners report, the snapshot says null (the page shows "—").
  nlohmann::json s = nlohmann::json::parse(client().Get("/api/state", auth())->body);
  EXPECT_TRUE(s["metrics"]["hrn_loss"].is_null());
  EXPECT_TRUE(s["metrics"]["accuracy"].is_null());
  EXPECT_TRUE(s["metrics"]["gairl_reward"].is_null());
  std::string stream;
  std::thread watcher([&] {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(5, 0);
    c.Get(("/api/events?token=" + kToken).c_str(), [&](const char* d, size_t n) {
      stream.append(d, n);
      return stream.find("event: metrics") == std::string::npos ||
             stream.find("\"generator\":0.75") == std::string::npos;
    });
  });
  for (int i = 0; i < 400 && session_->watchers.load() < 1; ++i) std::this_thread::sleep_for(5ms);
  session_->metrics(LiveMetrics{"part1", 0.125, 40, {}, {}});    // H learnt from feedback
  show_steps(5);                                                 // GAIRL rewards 0, .25, … 1
  session_->metrics(LiveMetrics{"part1", {}, 40, 0.875, 0.75});  // a discriminator round
  watcher.join();
  s = nlohmann::json::parse(client().Get("/api/state", auth())->body);
  EXPECT_EQ(s["metrics"]["hrn_loss"].get<double>(), 0.125);  // kept: the round had no loss
  EXPECT_EQ(s["metrics"]["h_updates"].get<int>(), 40);
  EXPECT_EQ(s["metrics"]["accuracy"]["expert"].get<double>(), 0.875);
  EXPECT_EQ(s["metrics"]["accuracy"]["generator"].get<double>(), 0.75);
  EXPECT_EQ(s["metrics"]["gairl_reward"].get<double>(), 1.0);  // the last step's
  // Frames carry the step's GAIRL reward and the episode's sum so far.
  const size_t f = stream.rfind("event: frame");
  ASSERT_NE(f, std::string::npos) << stream;
  const size_t d = stream.find("data: ", f) + 6;
  const auto frame = nlohmann::json::parse(stream.substr(d, stream.find('\n', d) - d));
  EXPECT_EQ(frame["gairl_reward"].get<double>(), 1.0);
  EXPECT_EQ(frame["gairl_return"].get<double>(), 2.5);
  EXPECT_NE(stream.find("event: metrics"), std::string::npos);
}

TEST_F(HttpServerTest, ReplaySessionRefusesFeedback) {
  start("replay");
  show_steps(3);
  auto r = post("/api/feedback", R"({"value":1,"step_id":1,"client_time":1.0})");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 409);
  EXPECT_EQ(post("/api/control", R"({"action":"pause"})")->status, 200);
}

// `gairl serve --watch`: the page is served with the watch session's state, a watcher sees the
// random episode frame by frame to MountainCar's 200-step limit, presses are refused (nothing
// trains), and serve() returns after the one episode it was asked for.
TEST(ServeTest, WatchModeServesAndEnds) {
  ServeOptions o;
  o.watch = "MountainCar-v0";
  o.port = 0;
  o.fps = 1000;
  o.episodes = 1;
  o.exit_when_done = true;
  o.handle_signals = false;
  std::string url, token, stream;
  nlohmann::json state;
  int page_status = 0, feedback_status = 0;
  std::atomic<bool> connected{false};
  std::thread watcher;
  o.on_ready = [&](const std::string& u, int port) {
    url = u;
    token = u.substr(u.find("token=") + 6);
    httplib::Client c("127.0.0.1", port);
    page_status = c.Get("/")->status;
    state = nlohmann::json::parse(c.Get(("/api/state?token=" + token).c_str())->body);
    feedback_status = c.Post("/api/feedback", {{"Authorization", "Bearer " + token}},
                             R"({"value":1,"step_id":0,"client_time":1.0})", "application/json")
                          ->status;
    watcher = std::thread([&, port] {
      httplib::Client w("127.0.0.1", port);
      w.set_read_timeout(10, 0);
      w.Get(("/api/events?token=" + token).c_str(), [&](const char* d, size_t n) {
        stream.append(d, n);
        connected = true;
        return stream.find("event: episode") == std::string::npos;
      });
      connected = true;
    });
    // The episode starts when this returns: wait for the stream's first event.
    for (int i = 0; i < 1000 && !connected; ++i) std::this_thread::sleep_for(5ms);
  };
  serve(o);  // MountainCar's random episode ends by its 200-step limit
  watcher.join();
  ASSERT_EQ(url.rfind("http://127.0.0.1:", 0), 0u) << url;
  EXPECT_EQ(token.size(), 32u);
  EXPECT_EQ(token.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_EQ(page_status, 200);
  EXPECT_EQ(state["mode"].get<std::string>(), "watch");
  EXPECT_EQ(state["env"].get<std::string>(), "MountainCar-v0");
  EXPECT_EQ(feedback_status, 409);  // a watch session trains nothing
  // The stream opens with the session's snapshot, before any frame.
  ASSERT_LT(stream.find("event: state\n"), stream.find("event: frame\n")) << stream.substr(0, 200);
  // Frames in order up to the episode's end, then the episode record.
  int64_t frames = 0, last_step = -1;
  bool truncated = false;
  for (size_t f = stream.find("event: frame\n"); f != std::string::npos;
       f = stream.find("event: frame\n", f + 1)) {
    const size_t d = stream.find("data: ", f) + 6;
    const auto j = nlohmann::json::parse(stream.substr(d, stream.find('\n', d) - d));
    EXPECT_GT(j["step"].get<int64_t>(), last_step);
    last_step = j["step"].get<int64_t>();
    truncated = j["truncated"].get<bool>();
    ++frames;
  }
  EXPECT_GT(frames, 0);
  EXPECT_EQ(last_step, 199);
  EXPECT_TRUE(truncated);
  const size_t e = stream.find("event: episode\n");
  ASSERT_NE(e, std::string::npos);
  const size_t d = stream.find("data: ", e) + 6;
  const auto episode = nlohmann::json::parse(stream.substr(d, stream.find('\n', d) - d));
  EXPECT_EQ(episode["length"].get<int>(), 200);
  EXPECT_FALSE(episode["terminated"].get<bool>());
  EXPECT_DOUBLE_EQ(episode["return"].get<double>(), -200.0);
}

TEST(ServeTest, BadOptionsFailBeforeServing) {
  ServeOptions o;
  o.handle_signals = false;
  o.watch = "NoSuchEnv-v0";
  EXPECT_THROW(serve(o), ConfigError);
  o.watch = "CartPole-v1";
  o.replay = "x";
  EXPECT_THROW(serve(o), ConfigError);
  o.replay.clear();
  o.credit = "sometimes";
  EXPECT_THROW(serve(o), ConfigError);
  o.credit = "shown";
  o.fps = 0;
  EXPECT_THROW(serve(o), ConfigError);
  ServeOptions p;
  p.handle_signals = false;
  p.replay = "/nonexistent-policy-folder";
  EXPECT_THROW(serve(p), IoError);
}

TEST(ServeTest, Loopback) {
  EXPECT_TRUE(is_loopback_address("127.0.0.1"));
  EXPECT_TRUE(is_loopback_address("127.4.5.6"));
  EXPECT_TRUE(is_loopback_address("::1"));
  EXPECT_TRUE(is_loopback_address("localhost"));
  EXPECT_FALSE(is_loopback_address("0.0.0.0"));
  EXPECT_FALSE(is_loopback_address("192.168.1.2"));
  EXPECT_NE(make_session_token(), make_session_token());
}

}  // namespace
}  // namespace gairl
