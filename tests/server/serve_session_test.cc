// `gairl serve --pace session` end to end on the real HTTP server, with a tiny run spread over a
// 9-second session: the learner advances while the display shows its current policy, presses on
// shown frames are learnt by H, the policy shown refreshes, pause stops the learner and its clock,
// and the run ends "finished".
// clang-format off
#include "gairl/core/paths.h"
#include "gairl/server/live_display.h"
#include "gairl/server/serve.h"
#include <httplib.h>
// clang-format on
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "../pipeline/tiny_run.h"
#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/feedback/feedback_log.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// The data of every `event` message in an SSE text, in order.
std::vector<nlohmann::json> session_events(const std::string& stream, const std::string& event) {
  std::vector<nlohmann::json> out;
  const std::string head = "event: " + event + "\ndata: ";
  for (size_t f = stream.find(head); f != std::string::npos; f = stream.find(head, f + 1)) {
    const size_t d = f + head.size(), end = stream.find('\n', d);
    if (end == std::string::npos) break;
    out.push_back(nlohmann::json::parse(stream.substr(d, end - d)));
  }
  return out;
}

int64_t learner_steps(const nlohmann::json& progress) {
  return progress.at("parts")[0].at("steps").get<int64_t>() +
         progress.at("parts")[1].at("steps").get<int64_t>();
}

struct SessionDriver {
  std::mutex mu;
  std::string stream;
  std::vector<double> pressed_h;  // the pressed frames' "h" when they were shown
  int presses = 0;
  nlohmann::json paused, resumed;  // the control answers' states
  std::string failure;             // what went wrong in a driver thread

  std::string text() {
    std::lock_guard lk(mu);
    return stream;
  }
  std::optional<nlohmann::json> last_frame() {
    std::lock_guard lk(mu);
    const std::string head = "event: frame\ndata: ";
    for (size_t f = stream.rfind(head); f != std::string::npos; f = stream.rfind(head, f - 1)) {
      const size_t d = f + head.size(), end = stream.find('\n', d);
      if (end != std::string::npos) return nlohmann::json::parse(stream.substr(d, end - d));
      if (f == 0) break;
    }
    return std::nullopt;
  }
};

void drive_session(SessionDriver& d, int port, const std::string& token) {
  httplib::Client c("127.0.0.1", port);
  const httplib::Headers auth = {{"Authorization", "Bearer " + token}};
  auto post = [&](const char* path, const nlohmann::json& body) {
    auto r = c.Post(path, auth, body.dump(), "application/json");
    if (!r || r->status != 200)
      throw std::runtime_error(std::string(path) + " " + body.dump() + ": " +
                               (r ? std::to_string(r->status) + " " + r->body : "no answer"));
    return nlohmann::json::parse(r->body);
  };
  std::optional<nlohmann::json> frame;
  for (int i = 0; i < 1000 && !(frame = d.last_frame()); ++i) std::this_thread::sleep_for(10ms);
  if (!frame) throw std::runtime_error("no frame shown");
  // 30 "fail" presses (−2), each on the latest shown frame of Part 1.
  for (int k = 0; k < 30; ++k) {
    frame = d.last_frame();
    if (frame->at("part").get<int>() != 1) throw std::runtime_error("Part 1 ended too soon");
    post("/api/feedback", {{"value", -2}, {"step_id", frame->at("id")}, {"client_time", k}});
    std::lock_guard lk(d.mu);
    d.pressed_h.push_back(frame->at("h").is_number() ? frame->at("h").get<double>() : 0.0);
    ++d.presses;
    std::this_thread::sleep_for(25ms);
  }
  const nlohmann::json paused = post("/api/control", {{"action", "pause"}})["state"];
  std::this_thread::sleep_for(700ms);
  const nlohmann::json resumed = post("/api/control", {{"action", "resume"}})["state"];
  std::lock_guard lk(d.mu);
  d.paused = paused;
  d.resumed = resumed;
}

TEST(ServeSession, LearnerAdvancesDisplayShowsPressesTeachHAndPauseStopsTheClock) {
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("gairl-serve-session-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ServeOptions o;
  o.overrides = testing::tiny_run_settings();
  o.overrides.push_back("demo_episodes=1");  // few demonstration labels beside the presses
  o.overrides.push_back("hrn.updates_per_feedback=100");
  o.port = 0;
  o.fps = 100;
  o.credit = "shown";
  o.pace = "session";
  o.minutes = 0.15;  // 9 s: Part 1 (2048 steps) 4.5 s, Part 2 (1500 steps) 4.5 s
  o.part1_share = 0.5;
  o.out = dir.string();
  o.exit_when_done = true;
  o.handle_signals = false;
  SessionDriver d;
  std::thread watcher, driver;
  std::atomic<bool> connected{false};
  o.on_ready = [&](const std::string& url, int port) {
    const std::string token = url.substr(url.find("token=") + 6);
    watcher = std::thread([&d, &connected, port, token] {
      httplib::Client w("127.0.0.1", port);
      w.set_read_timeout(60, 0);
      w.Get(("/api/events?token=" + token).c_str(), [&](const char* data, size_t n) {
        std::lock_guard lk(d.mu);
        d.stream.append(data, n);
        connected = true;
        return d.stream.find("\"status\":\"finished\"") == std::string::npos;
      });
      connected = true;
    });
    for (int i = 0; i < 1000 && !connected; ++i) std::this_thread::sleep_for(5ms);
    driver = std::thread([&d, port, token] {
      try {
        drive_session(d, port, token);
      } catch (const std::exception& e) {
        std::lock_guard lk(d.mu);
        d.failure = e.what();
      }
    });
  };
  serve(o);
  driver.join();
  watcher.join();
  ASSERT_EQ(d.failure, "");
  const std::string stream = d.text();

  // The status carries the pace; the run ended "finished".
  const auto states = session_events(stream, "state");
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states[0].at("pace"), "session");
  EXPECT_DOUBLE_EQ(states[0].at("minutes").get<double>(), 0.15);
  EXPECT_DOUBLE_EQ(states[0].at("part1_share").get<double>(), 0.5);
  EXPECT_NE(stream.find("\"status\":\"finished\""), std::string::npos);

  // The learner advanced while the display showed: progress reports between frames, growing to
  // both parts' budgets.
  const auto progress = session_events(stream, "progress");
  ASSERT_GE(progress.size(), 6u);
  EXPECT_LT(learner_steps(progress.front()), learner_steps(progress.back()));
  EXPECT_EQ(progress.back().at("parts")[1].at("budget").get<int64_t>(), 1500);
  const auto frames = session_events(stream, "frame");
  ASSERT_GT(frames.size(), 200u);
  std::set<int64_t> versions;
  std::set<int> parts;
  for (const auto& f : frames) {
    EXPECT_GE(f.at("episode").get<int>(), kDisplayEpisodeBase);
    versions.insert(f.at("policy").get<int64_t>());
    parts.insert(f.at("part").get<int>());
  }
  EXPECT_GE(versions.size(), 4u) << "the policy shown refreshes";
  EXPECT_EQ(parts, (std::set<int>{1, 2}));

  // Pause stopped the learner (at most the step in flight) and the session clock.
  ASSERT_TRUE(d.paused.contains("progress"));
  ASSERT_TRUE(d.resumed.contains("progress"));
  EXPECT_LE(learner_steps(d.resumed["progress"]) - learner_steps(d.paused["progress"]), 1);
  EXPECT_NEAR(d.resumed["progress"]["session_seconds_left"].get<double>(),
              d.paused["progress"]["session_seconds_left"].get<double>(), 0.3);
  EXPECT_TRUE(d.paused["progress"]["paused"].get<bool>());

  // The presses reached H: every one resolved to its shown pair, and H now agrees with their sign
  // (−2) on those pairs, where it did not when they were shown.
  const nlohmann::json summary = read_json_file(dir / "run-0" / "summary.json");
  EXPECT_EQ(summary["feedback"]["events"].get<int>(), 30);
  EXPECT_EQ(summary["feedback"]["labels"].get<int>(), 30);
  EXPECT_EQ(summary["feedback"]["unresolved"].get<int>(), 0);
  for (const FeedbackEvent& e : load_feedback_log(dir / "run-0" / "feedback.jsonl").events) {
    EXPECT_GE(e.episode, kDisplayEpisodeBase);              // a display step …
    EXPECT_LT(e.received_at.episode, kDisplayEpisodeBase);  // … taken at a learner step
  }
  // Part 1's log line counts presses and the steps they were credited to (credit "shown": one
  // each), not "feedback events".
  int part1_lines = 0;
  for (const auto& l : session_events(stream, "log")) {
    const std::string line = l.at("line");
    if (line.rfind("part 1: ", 0) != 0) continue;
    ++part1_lines;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(line, m, std::regex("; (\\d+) presses / (\\d+) credited steps$")))
        << line;
    EXPECT_GT(std::stoi(m[1]), 0) << line;
    EXPECT_EQ(m[1], m[2]) << line;
  }
  EXPECT_EQ(part1_lines, 1);
  // The last 20 presses (those h_agree covers): how many of their pairs H put below 0 when shown
  // (null before H's first update counts as not).
  ASSERT_EQ(d.pressed_h.size(), 30u);
  int agreed_when_shown = 0;
  for (size_t k = 10; k < 30; ++k) agreed_when_shown += d.pressed_h[k] < 0;
  nlohmann::json agree;
  for (const auto& m : session_events(stream, "metrics"))
    if (m.contains("h_agree") && !m["h_agree"].is_null()) agree = m["h_agree"];
  ASSERT_FALSE(agree.is_null());
  EXPECT_EQ(agree["presses"].get<int>(), 20);
  const double now = agree["share"].get<double>(), then = agreed_when_shown / 20.0;
  std::printf("H agreed with the last 20 presses on their pairs: %.2f when shown, %.2f now\n", then,
              now);
  // Measured: 0.65–0.75 when shown (H had learnt the earlier presses by then), 1.00 after; with
  // 40 updates per batch 0.40–0.65 → 0.95–1.00, and 0.75 once under ThreadSanitizer on a busy
  // machine (H got fewer updates after the last presses).
  EXPECT_GE(now, 0.7);
  EXPECT_TRUE(now >= then + 0.15 || now >= 0.95) << then << " → " << now;
  fs::remove_all(dir);
}

TEST(ServeSession, BadPaceSettingsAreRefusedNamingTheRange) {
  ServeOptions o;
  o.handle_signals = false;
  o.overrides = testing::tiny_run_settings();
  auto message = [&] {
    try {
      serve(o);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  o.pace = "fast";
  EXPECT_EQ(message(), "--pace must be session or display (got fast)");
  o.pace = "session";
  o.minutes = 0;
  EXPECT_EQ(message(), "--minutes must be in [0.01, 600] (got 0)");
  o.minutes = 10;
  o.part1_share = 1;
  EXPECT_EQ(message(), "--part1-share must be in [0.05, 0.95] (got 1)");
}

// --wait-start: nothing is trained (no run folder) while the session waits; the page's Start
// begins the run; the finished run's result (display pace here) names its final evaluation's
// episodes.
TEST(ServeSession, WaitStartTrainsNothingBeforeTheStartControl) {
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("gairl-serve-wait-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ServeOptions o;
  o.overrides = testing::tiny_run_settings();
  o.pace = "display";  // lockstep at 500 fps: the tiny run ends in seconds
  o.fps = 500;
  o.port = 0;
  o.wait_start = true;
  o.out = dir.string();
  o.exit_when_done = true;
  o.handle_signals = false;
  SessionDriver d;
  nlohmann::json waiting = nlohmann::json::object(), started = nlohmann::json::object();
  bool run_before_start = true;
  std::thread watcher, starter;
  o.on_ready = [&](const std::string& url, int port) {
    const std::string token = url.substr(url.find("token=") + 6);
    watcher = std::thread([&d, port, token] {
      httplib::Client w("127.0.0.1", port);
      w.set_read_timeout(60, 0);
      w.Get(("/api/events?token=" + token).c_str(), [&](const char* data, size_t n) {
        std::lock_guard lk(d.mu);
        d.stream.append(data, n);
        return d.stream.find("\"status\":\"finished\"") == std::string::npos;
      });
    });
    starter = std::thread([&, port, token] {
      httplib::Client c("127.0.0.1", port);
      const httplib::Headers auth = {{"Authorization", "Bearer " + token}};
      for (int i = 0; i < 200 && waiting.value("status", "") != "waiting"; ++i) {
        if (auto r = c.Get("/api/state", auth)) waiting = nlohmann::json::parse(r->body);
        std::this_thread::sleep_for(10ms);
      }
      std::this_thread::sleep_for(300ms);
      run_before_start = fs::exists(dir / "run-0");
      auto r = c.Post("/api/control", auth, R"({"action": "start", "minutes": 0.5})",
                      "application/json");
      if (r) started = nlohmann::json::parse(r->body);
    });
  };
  serve(o);
  starter.join();
  watcher.join();
  EXPECT_EQ(waiting.value("status", ""), "waiting");
  EXPECT_FALSE(run_before_start) << "a run began before the start control";
  ASSERT_TRUE(started.contains("state")) << started.dump();
  EXPECT_EQ(started["state"]["status"], "starting");
  EXPECT_TRUE(fs::exists(dir / "run-0" / "summary.json"));
  const auto statuses = session_events(d.text(), "status");
  ASSERT_FALSE(statuses.empty());
  const nlohmann::json& end = statuses.back();
  EXPECT_EQ(end["status"], "finished");
  EXPECT_EQ(end["result"]["episodes"], 3) << end["result"].dump();  // eval.final_episodes
  fs::remove_all(dir);
}

// A killed session-paced run cannot be computed again: --resume says so, and that display-paced
// sessions resume.
TEST(ServeSession, ResumeOfASessionPacedRunIsRefused) {
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("gairl-serve-session-resume-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "run-0");
  FeedbackLogHeader h;
  h.run = "run-0";
  h.env = "CartPole-v1";
  h.scale = 2;
  h.meta = {{"source", "web"}, {"pace", "session"}};
  FeedbackLog::create(dir / "run-0" / "feedback-web.jsonl", h);
  ServeOptions o;
  o.handle_signals = false;
  o.resume = dir.string();
  try {
    serve(o);
    ADD_FAILURE() << "resumed";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("was a --pace session run, which cannot be computed again"), std::string::npos)
        << m;
    EXPECT_NE(m.find("only --pace display sessions resume"), std::string::npos) << m;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gairl
