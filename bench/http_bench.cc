// Google Benchmark of the `gairl serve` HTTP server under hostile load (issue #18 §3's goals):
// - press/N: a valid POST /api/feedback acknowledged (credited, written and fdatasync'ed to the
//   web log) while N other connections trickle one header byte each per 100 ms; goal < 1 s.
// - spam_rss: the process's resident memory while 64 connections send 1 MiB of header each and
//   64 more 1 MiB chunked bodies, again and again; goal < 100 MB.
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "../tests/server/raw_http_client.h"
#include "gairl/core/paths.h"
#include "gairl/envs/registry.h"
#include "gairl/server/http_server.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;
using test::RawConnection;
const std::string kBenchToken = "0123456789abcdef0123456789abcdef";

// A CartPole training session with 20 frames shown, served on a free loopback port.
struct BenchServer {
  fs::path dir = fs::temp_directory_path() / fmt::format("gairl-http-bench-{}", ::getpid());
  std::unique_ptr<LiveSession> session;
  std::unique_ptr<HttpServer> server;
  int port = 0;

  BenchServer() {
    fs::create_directories(dir);
    LiveSessionConfig sc;
    sc.env = "CartPole-v1";
    sc.fps = 1000;
    session = std::make_unique<LiveSession>(sc);
    FeedbackLogHeader h;
    h.run = "run-0";
    h.env = sc.env;
    h.scale = 2;
    auto source =
        std::make_shared<WebFeedbackSource>("run-0", sc.env, CreditConfig{CreditMode::kShown},
                                            FeedbackLog::create(dir / "feedback-web.jsonl", h));
    session->begin_run(source, dir.string());
    HttpServerConfig hc;
    hc.port = 0;
    hc.token = kBenchToken;
    hc.web_dir = find_data("web/index.html").parent_path();
    hc.request_timeout_s = 600;  // the tricklers stay for the whole benchmark
    server = std::make_unique<HttpServer>(*session, hc);
    port = server->start();
    auto env = make_env(sc.env);
    env->reset(1);
    for (int i = 0; i < 20; ++i) {
      const StepResult r = env->step(Action::discrete(i % 2));
      session->show(LiveStep{"part1", 0, i, *env, r.reward, r.terminated, r.truncated, 0, 0});
    }
  }
  ~BenchServer() {
    server->stop();
    fs::remove_all(dir);
  }
};

std::string bench_press_request() {
  const std::string body = R"({"value":1,"step_id":10,"client_time":1.0})";
  return "POST /api/feedback HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer " + kBenchToken +
         "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
         "\r\n\r\n" + body;
}

void BM_Press(benchmark::State& state) {
  BenchServer s;
  std::vector<std::unique_ptr<RawConnection>> slow;
  for (int i = 0; i < state.range(0); ++i) {
    slow.push_back(std::make_unique<RawConnection>(s.port, fmt::format("127.0.0.{}", 2 + i / 50)));
    slow.back()->send("GET / HTTP/1.1\r\nX-Slow: ");
  }
  std::atomic<bool> trickling{true};
  std::thread trickler([&] {
    while (trickling) {
      for (auto& c : slow) c->send("x");
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  RawConnection c(s.port);  // one kept-alive connection, as the page's
  const std::string req = bench_press_request();
  double worst = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    c.send(req);
    const std::string r = c.response();
    worst = std::max(worst,
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (test::raw_status(r) != 200) state.SkipWithError(("press refused: " + r).c_str());
  }
  trickling = false;
  trickler.join();
  state.counters["worst_ms"] = worst * 1e3;
}
BENCHMARK(BM_Press)->Name("press")->Arg(0)->Arg(300)->UseRealTime()->Unit(benchmark::kMillisecond);

double bench_rss_mb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024;
  return 0;
}

void BM_SpamRss(benchmark::State& state) {
  BenchServer s;
  const double before = bench_rss_mb();
  const std::string mib(1 << 20, 'a');
  const std::string chunk = fmt::format("{:x}\r\n", mib.size()) + mib + "\r\n";
  double peak = before;
  for (auto _ : state) {
    std::vector<std::thread> spam;
    std::atomic<double> worst{before};
    for (int i = 0; i < 128; ++i)
      spam.emplace_back([&, i] {
        RawConnection c(s.port, fmt::format("127.0.1.{}", 1 + i / 32));
        if (i % 2 == 0) {
          c.send("GET /api/state HTTP/1.1\r\nX-Big: ");
          c.send(mib);
        } else {
          c.send("POST / HTTP/1.1\r\nHost: a\r\nTransfer-Encoding: chunked\r\n\r\n");
          c.send(chunk);
        }
        const double now = bench_rss_mb();
        double w = worst.load();
        while (now > w && !worst.compare_exchange_weak(w, now)) {
        }
        c.response(2);
      });
    for (auto& t : spam) t.join();
    peak = std::max(peak, worst.load());
  }
  state.counters["rss_before_mb"] = before;
  state.counters["rss_peak_mb"] = peak;
}
BENCHMARK(BM_SpamRss)
    ->Name("spam_rss")
    ->Iterations(5)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gairl

BENCHMARK_MAIN();
