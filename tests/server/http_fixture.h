// The fixture of the server tests (tests/server/http_*_test.cc): a CartPole training session
// whose frames the test shows, behind an HttpServer on a free loopback port, and an httplib
// client (an HTTP implementation independent of the server's).
#pragma once

// The project's headers (Eigen) before httplib.h: it brings <resolv.h>, whose `_res` macro
// breaks Eigen's parameter names.
// clang-format off
#include "gairl/core/paths.h"
#include "gairl/envs/registry.h"
#include "gairl/server/http_server.h"
#include <httplib.h>
// clang-format on
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace gairl::test {

namespace fs = std::filesystem;

inline const std::string kToken = "0123456789abcdef0123456789abcdef";

class HttpServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("gairl-http-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    stop_driver();
    if (server_) server_->stop();
    fs::remove_all(dir_);
  }

  // A training session on CartPole-v1 whose "run" is this test: frames come from show().
  void start(const std::string& mode = "train", int max_watchers = 32, double fps = 1000,
             const std::function<void(HttpServerConfig&)>& tune = {}) {
    LiveSessionConfig sc;
    sc.mode = mode;
    sc.env = "CartPole-v1";
    sc.fps = fps;
    session_ = std::make_unique<LiveSession>(sc);
    if (mode == "train") {
      FeedbackLogHeader h;
      h.run = "run-0";
      h.env = "CartPole-v1";
      h.scale = 2;
      CreditConfig c;
      c.mode = CreditMode::kShown;
      source_ = std::make_shared<WebFeedbackSource>("run-0", "CartPole-v1", c,
                                                    FeedbackLog::create(log_path(), h));
    }
    session_->begin_run(source_, dir_.string());
    HttpServerConfig hc;
    hc.port = 0;
    hc.token = kToken;
    hc.web_dir = find_data("web/index.html").parent_path();
    hc.max_body = 1024;
    hc.max_watchers = max_watchers;
    hc.ping_s = 0.2;
    if (tune) tune(hc);
    server_ = std::make_unique<HttpServer>(*session_, hc);
    port_ = server_->start();
    env_ = make_env("CartPole-v1");
    env_->reset(1);
  }
  fs::path log_path() const { return dir_ / "feedback-web.jsonl"; }

  // Shows one step of CartPole with alternating actions (and the episode's next on its end).
  void show_step() {
    if (env_->episode_over()) {
      env_->reset();
      ++episode_;
      step_ = 0;
    }
    const StepResult r = env_->step(Action::discrete(step_ % 2));
    // The GAIRL reward of a step is 0.25 × its index in the episode (checked by the metrics test).
    session_->show(LiveStep{"part1", episode_, step_, *env_, r.reward, r.terminated, r.truncated,
                            0.05, 0.25 * step_});
    shown_.push_back(StepId{episode_, step_});  // only the driving thread touches it
    ++step_;
  }
  void show_steps(int n) {
    for (int i = 0; i < n; ++i) show_step();
  }
  // Frames keep coming on another thread until stop_driver().
  void start_driver() {
    driving_ = true;
    driver_ = std::thread([this] {
      try {
        while (driving_) show_step();
      } catch (const SessionInterrupted&) {
        interrupted_ = true;
      }
    });
  }
  void stop_driver() {
    driving_ = false;
    if (driver_.joinable()) {
      session_->stop();
      driver_.join();
    }
  }

  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(5, 0);
    return c;
  }
  httplib::Headers auth() const { return {{"Authorization", "Bearer " + kToken}}; }
  httplib::Result post(const std::string& path, const std::string& body,
                       httplib::Headers h = {}) const {
    if (h.empty()) h = auth();
    return client().Post(path.c_str(), h, body, "application/json");
  }

  fs::path dir_;
  std::unique_ptr<LiveSession> session_;
  std::shared_ptr<WebFeedbackSource> source_;
  std::unique_ptr<HttpServer> server_;
  std::unique_ptr<Env> env_;
  int port_ = 0, episode_ = 0, step_ = 0;
  std::vector<StepId> shown_;  // the step of each frame, by frame id
  std::atomic<bool> driving_{false}, interrupted_{false};
  std::thread driver_;
};

}  // namespace gairl::test
