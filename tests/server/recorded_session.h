// A short session-paced `gairl serve` run on the real HTTP server with scripted presses, as the
// study's live sessions write it (OUT/sessions/a<ARRIVAL>/<STEP_ID>/run-0/): the fixture of the
// shown-steps, export and replay tests. A presser thread reads the latest frame id from
// /api/state and presses on it; the acknowledged presses are returned.
#pragma once

// clang-format off
#include "gairl/server/serve.h"
#include <httplib.h>
// clang-format on
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "../pipeline/tiny_run.h"

namespace gairl::test {

struct RecordedSession {
  std::filesystem::path dir;          // the serve folder (run-0/ inside)
  std::vector<std::string> settings;  // the run's --set
  std::vector<nlohmann::json> acks;   // the acknowledged presses' answers, in order
  std::string failure;                // what went wrong in the presser ("" when nothing)
};

// Presses `values` (one after the other, ~40 ms apart) on the latest shown frame.
inline void recorded_session_press(RecordedSession& r, std::mutex& mu, int port,
                                   const std::string& token, const std::vector<double>& values) {
  httplib::Client c("127.0.0.1", port);
  const httplib::Headers auth = {{"Authorization", "Bearer " + token}};
  int64_t frames = 0;
  for (int i = 0; i < 2000 && frames < 5; ++i) {
    if (auto s = c.Get("/api/state", auth); s && s->status == 200)
      frames = nlohmann::json::parse(s->body).value("frames", int64_t{0});
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  for (size_t k = 0; k < values.size(); ++k) {
    auto s = c.Get("/api/state", auth);
    const int64_t latest = s ? nlohmann::json::parse(s->body).value("frames", int64_t{0}) - 1 : 0;
    const nlohmann::json body = {
        {"value", values[k]}, {"step_id", latest}, {"client_time", static_cast<double>(k)}};
    auto a = c.Post("/api/feedback", auth, body.dump(), "application/json");
    std::lock_guard lk(mu);
    if (!a || a->status != 200) {
      r.failure = "press " + std::to_string(k) + ": " + (a ? a->body : "no answer");
      return;
    }
    r.acks.push_back(nlohmann::json::parse(a->body));
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
  }
}

// Runs the session into `dir` (removed first): a tiny CartPole run over `minutes`, the presses
// early in Part 1.
inline RecordedSession record_session(const std::filesystem::path& dir,
                                      const std::vector<std::string>& extra_set,
                                      const std::vector<double>& values, double minutes = 0.06) {
  std::filesystem::remove_all(dir);
  RecordedSession r;
  r.dir = dir;
  r.settings = testing::tiny_run_settings();
  r.settings.push_back("demo_episodes=1");
  r.settings.insert(r.settings.end(), extra_set.begin(), extra_set.end());
  ServeOptions o;
  o.overrides = r.settings;
  o.port = 0;
  o.fps = 100;
  o.credit = "deep_tamer";
  o.pace = "session";
  o.minutes = minutes;
  o.part1_share = 0.5;
  o.out = dir.string();
  o.exit_when_done = true;
  o.handle_signals = false;
  std::mutex mu;
  std::thread presser;
  o.on_ready = [&](const std::string& url, int port) {
    const std::string token = url.substr(url.find("token=") + 6);
    presser = std::thread([&, port, token] { recorded_session_press(r, mu, port, token, values); });
  };
  serve(o);
  presser.join();
  return r;
}

// One recorded session per test program (8 presses of every kind), shared by its tests.
// Its folder is removed when the program ends.
inline const RecordedSession& shared_recorded_session() {
  struct Held {
    RecordedSession r;
    ~Held() { std::filesystem::remove_all(r.dir); }
  };
  static const Held held{record_session(std::filesystem::path(::testing::TempDir()) /
                                            ("gairl-recorded-" + std::to_string(::getpid())),
                                        {}, {-2, 1, -1, 2, -2, 1, -1, 2})};
  return held.r;
}

}  // namespace gairl::test
