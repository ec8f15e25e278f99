// Hostile clients against the server of `gairl serve` (issue #18 §3): oversized and chunked
// bodies, deep or duplicate-key JSON, numbers out of range, header floods, trickling and idle
// connections, connection caps, option bounds at start-up, the common headers on every answer.
// Each of these failed on the cpp-httplib server it replaced.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/server/serve.h"
#include "http_fixture.h"
#include "raw_http_client.h"

namespace gairl {
namespace {

using namespace std::chrono_literals;
using test::kToken;
using test::raw_header_count;
using test::raw_status;
using test::RawConnection;
using HardClock = std::chrono::steady_clock;

double hard_seconds_since(HardClock::time_point t0) {
  return std::chrono::duration<double>(HardClock::now() - t0).count();
}

class HttpHardeningTest : public test::HttpServerTest {
 protected:
  // A request with the token; a body gets Content-Type application/json and its length.
  static std::string raw_request(const std::string& method, const std::string& target,
                                 const std::string& body = "", const std::string& extra = "") {
    std::string r = method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" +
                    "Authorization: Bearer " + kToken + "\r\n" + extra;
    if (!body.empty())
      r += "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
           "\r\n";
    return r + "\r\n" + body;
  }
  std::string exchange(const std::string& request, const std::string& source = "127.0.0.1") {
    RawConnection c(port_, source);
    c.send(request);
    return c.response();
  }
  bool alive() {
    auto r = client().Get("/api/state", auth());
    return r && r->status == 200;
  }
  size_t logged() const { return load_feedback_log(log_path()).events.size(); }
  static std::string press(int frame) {
    return R"({"value":1,"step_id":)" + std::to_string(frame) + R"(,"client_time":1.0})";
  }
};

TEST_F(HttpHardeningTest, ChunkedBodyOverTheLimitIs413AndTheServerLives) {
  start();
  show_steps(3);
  for (const char* target : {"/api/feedback", "/"}) {
    RawConnection c(port_);
    c.send("POST " + std::string(target) +
           " HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer " + kToken +
           "\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n");
    const std::string chunk = "400\r\n" + std::string(1024, ' ') + "\r\n";  // 1 KiB chunks
    for (int i = 0; i < 256 && c.send(chunk); ++i) {
    }
    const std::string r = c.response();
    EXPECT_EQ(raw_status(r), 413) << target << ": " << r;
  }
  // One chunk announced bigger than the limit is refused before any of it is sent.
  const std::string r = exchange(
      "POST /api/feedback HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer " + kToken +
      "\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n100000\r\n");
  EXPECT_EQ(raw_status(r), 413) << r;
  EXPECT_TRUE(alive());
  EXPECT_EQ(logged(), 0u);
  // Within the limit, a chunked press (and one that waits for 100 Continue) is acknowledged.
  const std::string body = press(2);
  const std::string hex = fmt::format("{:x}", body.size());
  const std::string head =
      "POST /api/feedback HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer " + kToken +
      "\r\nContent-Type: application/json\r\n";
  EXPECT_EQ(raw_status(exchange(head + "Transfer-Encoding: chunked\r\n\r\n" + hex + "\r\n" + body +
                                "\r\n0\r\n\r\n")),
            200);
  RawConnection c(port_);
  c.send(head + "Expect: 100-continue\r\nContent-Length: " + std::to_string(body.size()) +
         "\r\n\r\n");
  EXPECT_EQ(raw_status(c.response(2)), 100);
  c.send(body);
  EXPECT_EQ(raw_status(c.response()), 200);
  EXPECT_EQ(logged(), 2u);
}

TEST_F(HttpHardeningTest, DeeplyNestedJsonIs400AndTheServerLives) {
  start("train", 32, 1000, [](HttpServerConfig& c) { c.max_body = 256 << 10; });
  show_steps(3);
  const std::string deep = R"({"value":)" + std::string(100000, '[') + std::string(100000, ']') +
                           R"(,"step_id":1,"client_time":1.0})";
  auto r = post("/api/feedback", deep);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(r->body.find("nested more than 16 levels deep"), std::string::npos) << r->body;
  // A value within the depth is quoted back only as core's bounded, non-recursive excerpt.
  r = post("/api/feedback", R"({"value":[[[[[[1]]]]]],"step_id":1,"client_time":1.0})");
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(r->body.find("(got [[[[[[1]]]]]])"), std::string::npos) << r->body;
  EXPECT_TRUE(alive());
  EXPECT_EQ(logged(), 0u);
}

TEST_F(HttpHardeningTest, NumbersOutOfRangeDuplicateKeysAndNulAre400) {
  start();
  show_steps(5);
  const std::vector<std::string> bad = {
      R"({"value":1e400,"step_id":2,"client_time":1.0})",
      R"({"value":1,"step_id":1e400,"client_time":1.0})",
      R"({"value":1,"step_id":2,"client_time":-1e400})",
      R"({"value":1,"step_id":2,"client_time":1.0,"shown_time":1e400})",
      R"({"value":2,"value":1,"step_id":2,"client_time":1.0})",
      R"({"value":1,"step_id":2,"client_time":1.0})" + std::string(1, '\0'),
      R"({"value":1,"step_id":2,)" + std::string(1, '\0') + R"("client_time":1.0})",
  };
  for (const std::string& b : bad) {
    auto r = post("/api/feedback", b);
    ASSERT_TRUE(r) << b;
    EXPECT_EQ(r->status, 400) << b << " → " << r->body;
  }
  EXPECT_NE(post("/api/feedback", bad[4])->body.find("duplicate key \\\"value\\\""),
            std::string::npos);
  EXPECT_NE(post("/api/feedback", bad[5])->body.find("NUL"), std::string::npos);
  EXPECT_EQ(post("/api/control", R"({"action":"speed","fps":1e400})")->status, 400);
  EXPECT_EQ(post("/api/control", R"({"action":"pause","action":"resume"})")->status, 400);
  EXPECT_FALSE(session_->state()["paused"].get<bool>());
  EXPECT_EQ(logged(), 0u);
}

TEST_F(HttpHardeningTest, ContentTypeMustBeJsonExactly) {
  start();
  auto c = client();
  const std::string pause = R"({"action":"pause"})";
  for (const char* type :
       {"application/jsonx", "application/json-seq", "text/json", "application/json; foo=bar",
        "application/json; charset=latin1", "application/json, text/plain"}) {
    auto r = c.Post("/api/control", auth(), pause, type);
    ASSERT_TRUE(r) << type;
    EXPECT_EQ(r->status, 400) << type;
  }
  EXPECT_FALSE(session_->state()["paused"].get<bool>());
  for (const char* type :
       {"application/json; charset=utf-8", "Application/JSON", "application/json;charset=UTF-8"}) {
    auto r = c.Post("/api/control", auth(), pause, type);
    ASSERT_TRUE(r) << type;
    EXPECT_EQ(r->status, 200) << type;
  }
  EXPECT_TRUE(session_->state()["paused"].get<bool>());
}

TEST_F(HttpHardeningTest, TooManyOrTooLargeHeadersAre431) {
  start("train", 32, 1000, [](HttpServerConfig& c) { c.max_headers = 10; });
  std::string many;
  for (int i = 0; i < 20; ++i) many += "X-H" + std::to_string(i) + ": 1\r\n";
  EXPECT_EQ(raw_status(exchange(raw_request("GET", "/api/state", "", many))), 431);
  std::string flood;
  for (int i = 0; i < 5000; ++i) flood += "X: 1\r\n";
  EXPECT_EQ(raw_status(exchange(raw_request("GET", "/api/state", "", flood))), 431);
  // 100 MB of header: answered and closed after the first 8 KiB, the rest is never kept.
  RawConnection big(port_);
  big.send("GET /api/state HTTP/1.1\r\nX-Big: ");
  const std::string mb(1 << 20, 'a');
  int sent = 0;
  while (sent < 100 && big.send(mb)) ++sent;
  EXPECT_LT(sent, 100);  // the server stopped reading and closed
  EXPECT_TRUE(alive());
}

TEST_F(HttpHardeningTest, ThreeHundredTricklersDoNotDelayAPress) {
  start("train", 32, 1000, [](HttpServerConfig& c) { c.request_timeout_s = 60; });
  show_steps(5);
  // 300 connections from six loopback addresses (50 each, under the per-address cap), each
  // sending its request line and then one header byte at a time, never finishing.
  std::vector<std::unique_ptr<RawConnection>> slow;
  for (int i = 0; i < 300; ++i) {
    slow.push_back(std::make_unique<RawConnection>(port_, fmt::format("127.0.0.{}", 2 + i / 50)));
    ASSERT_TRUE(slow.back()->ok()) << i;
    slow.back()->send("GET / HTTP/1.1\r\nX-Slow: ");
  }
  std::atomic<bool> trickling{true};
  std::thread trickler([&] {
    while (trickling) {
      for (auto& c : slow) c->send("x");
      std::this_thread::sleep_for(100ms);
    }
  });
  std::this_thread::sleep_for(300ms);
  const auto t0 = HardClock::now();
  auto r = post("/api/feedback", press(4));
  const double took = hard_seconds_since(t0);
  trickling = false;
  trickler.join();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  EXPECT_LT(took, 1.0);
  EXPECT_EQ(logged(), 1u);
  int open = 0;
  for (auto& c : slow) open += c->closed_within(0) ? 0 : 1;
  EXPECT_EQ(open, 300);  // none was refused or cut: they are all still being read
}

TEST_F(HttpHardeningTest, TricklingAndIdleConnectionsAreClosedAtTheirDeadlines) {
  start("train", 32, 1000, [](HttpServerConfig& c) {
    c.request_timeout_s = 0.5;
    c.idle_timeout_s = 0.3;
  });
  RawConnection t(port_);
  auto t0 = HardClock::now();
  t.send("GET /api/state HTTP/1.1\r\nX-Slow: ");
  while (!t.closed_within(0.05) && hard_seconds_since(t0) < 5) t.send("x");
  double took = hard_seconds_since(t0);
  EXPECT_GT(took, 0.4);
  EXPECT_LT(took, 1.5);
  // Connected but silent, and kept alive after an answer: closed after the idle time.
  RawConnection idle(port_);
  t0 = HardClock::now();
  EXPECT_TRUE(idle.closed_within(3));
  took = hard_seconds_since(t0);
  EXPECT_GT(took, 0.2);
  EXPECT_LT(took, 1.5);
  RawConnection kept(port_);
  kept.send(raw_request("GET", "/api/state"));
  EXPECT_EQ(raw_status(kept.response()), 200);
  EXPECT_TRUE(kept.closed_within(3));
}

TEST_F(HttpHardeningTest, ConnectionCapsRefuseExtrasAtOnce) {
  start("train", 2, 1000, [](HttpServerConfig& c) {
    c.max_connections = 6;
    c.max_connections_per_address = 3;
    c.idle_timeout_s = 60;
  });
  std::vector<std::unique_ptr<RawConnection>> held;
  auto hold = [&](const std::string& source) {
    held.push_back(std::make_unique<RawConnection>(port_, source));
    held.back()->send(raw_request("GET", "/api/state"));
    return raw_status(held.back()->response());
  };
  auto refused = [&](const std::string& source) {
    RawConnection c(port_, source);
    const auto t0 = HardClock::now();
    const std::string r = c.response(2);
    return (r.empty() || raw_status(r) == 503) && hard_seconds_since(t0) < 0.5 &&
           raw_header_count(r, "X-Frame-Options") == (r.empty() ? 0 : 1);
  };
  for (int i = 0; i < 3; ++i) EXPECT_EQ(hold("127.0.0.1"), 200);
  EXPECT_TRUE(refused("127.0.0.1"));  // the address's cap
  for (int i = 0; i < 3; ++i) EXPECT_EQ(hold("127.0.0.2"), 200);
  EXPECT_TRUE(refused("127.0.0.3"));  // the total
  held.front()->close();              // a place is free again once the server sees it go
  int status = -1;
  for (int i = 0; i < 50 && status != 200; ++i) {
    std::this_thread::sleep_for(20ms);
    RawConnection c(port_, "127.0.0.3");
    c.send(raw_request("GET", "/api/state"));
    status = raw_status(c.response(2));
  }
  EXPECT_EQ(status, 200);
}

TEST_F(HttpHardeningTest, EveryAnswerCarriesTheCommonHeadersOnce) {
  start("train", 1, 1000, [](HttpServerConfig& c) { c.max_headers = 10; });
  RawConnection stream(port_);
  stream.send(raw_request("GET", "/api/events"));
  const std::string first = stream.response(1);  // no length: read until the deadline
  EXPECT_EQ(raw_status(first), 200);
  EXPECT_NE(first.find("retry: 1000"), std::string::npos);
  EXPECT_NE(first.find("event: state"), std::string::npos);
  EXPECT_NE(first.find(": ping"), std::string::npos);  // ping_s is 0.2 in the fixture
  std::string many;
  for (int i = 0; i < 20; ++i) many += "X-H" + std::to_string(i) + ": 1\r\n";
  const std::vector<std::pair<int, std::string>> cases = {
      {503, raw_request("GET", "/api/events")},  // the one watcher is taken
      {200, "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"},
      {401, "GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"},
      {404, raw_request("GET", "/nothing")},
      {405, raw_request("GET", "/api/feedback")},
      {413, raw_request("POST", "/api/feedback", std::string(2000, ' '))},
      {431, raw_request("GET", "/api/state", "", many)},
      {400, "GET /api/state HTTP/1.1\r\nHost: a\r\nHost: b\r\n\r\n"},
  };
  for (const auto& [status, req] : cases) {
    const std::string r = exchange(req);
    EXPECT_EQ(raw_status(r), status) << req.substr(0, 60);
    for (const char* h :
         {"X-Frame-Options", "X-Content-Type-Options", "Cache-Control", "Referrer-Policy"})
      EXPECT_EQ(raw_header_count(r, h), 1) << status << " " << h << "\n" << r;
  }
}

TEST(HttpLimitsTest, OptionsOutOfBoundsAreRefusedBeforeAnythingStarts) {
  LiveSessionConfig sc;
  sc.mode = "watch";
  sc.env = "CartPole-v1";
  LiveSession session(sc);
  HttpServerConfig base;
  base.port = 0;
  base.token = kToken;
  base.web_dir = find_data("web/index.html").parent_path();
  for (int w : {0, 1025, 100000, 1 << 30}) {
    HttpServerConfig c = base;
    c.max_watchers = w;
    try {
      HttpServer s(session, c);
      ADD_FAILURE() << w << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("--max-watchers must be in [1, 1024]"),
                std::string::npos)
          << e.what();
    }
  }
  auto refused = [&](auto change) {
    HttpServerConfig c = base;
    change(c);
    EXPECT_THROW({ HttpServer s(session, c); }, ConfigError);
  };
  refused([](HttpServerConfig& c) { c.max_body = size_t{1} << 30; });
  refused([](HttpServerConfig& c) { c.max_header_bytes = 100; });
  refused([](HttpServerConfig& c) { c.threads = 0; });
  refused([](HttpServerConfig& c) { c.threads = 100000; });
  refused([](HttpServerConfig& c) { c.max_connections = 1 << 20; });
  refused([](HttpServerConfig& c) { c.max_connections_per_address = 0; });
  refused([](HttpServerConfig& c) { c.request_timeout_s = std::nan(""); });
  refused([](HttpServerConfig& c) { c.ping_s = 0; });
  // Through `gairl serve`: refused before the address is printed.
  ServeOptions o;
  o.watch = "CartPole-v1";
  o.port = 0;
  o.handle_signals = false;
  o.max_watchers = 100000;
  bool ready = false;
  o.on_ready = [&](const std::string&, int) { ready = true; };
  EXPECT_THROW(serve(o), ConfigError);
  EXPECT_FALSE(ready);
}

}  // namespace
}  // namespace gairl
