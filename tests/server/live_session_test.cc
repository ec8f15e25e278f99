// Tests for server/live_session.h: the request bodies the HTTP layer hands to the session, and
// the waiting state of `gairl serve --wait-start`.
#include "gairl/server/live_session.h"

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>

#include "gairl/core/error.h"

namespace gairl {
namespace {

using namespace std::chrono_literals;

std::string config_error_of(LiveSession& s, const nlohmann::json& body, bool feedback) {
  try {
    feedback ? s.feedback(body) : s.control(body);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no ConfigError)";
}

// Found by fuzz/feedback_body_fuzz.cc: a value nested 100,000 deep was written into the 400's
// message recursively and overflowed the stack (the session died). The message now quotes the
// start of the value.
TEST(LiveSessionBodies, DeepValuesAreRefusedWithAShortMessage) {
  LiveSessionConfig c;
  c.env = "CartPole-v1";
  LiveSession s(c);
  const int n = 100000;
  const nlohmann::json body =
      nlohmann::json::parse(R"({"value": )" + std::string(n, '[') + std::string(n, ']') +
                            R"(, "step_id": 0, "client_time": 1})");
  const std::string e = config_error_of(s, body, true);
  EXPECT_EQ(e.rfind("POST /api/feedback: 'value' must be a number (got [[[[", 0), 0u) << e;
  EXPECT_LT(e.size(), 200u);
  const nlohmann::json speed = {{"action", "speed"}, {"fps", 1e308}};
  EXPECT_EQ(config_error_of(s, speed, false),
            "POST /api/control: fps must be in [1, 60] (got 1e+308)");
}

std::string invalid_state_of(LiveSession& s, const nlohmann::json& body) {
  try {
    s.control(body);
  } catch (const InvalidState& e) {
    return e.what();
  }
  return "(no InvalidState)";
}

LiveSessionConfig waiting_session_config() {
  LiveSessionConfig c;
  c.env = "CartPole-v1";
  c.pace = "session";
  c.plan = SessionPlan{10, 0.4, {1000, 1000}};
  return c;
}

// --wait-start: the session waits in status "waiting" until the start control, whose "minutes"
// (checked like --minutes) become the session's length: the clock of the run begun after it
// plans that long. A start when nothing waits is refused (409).
TEST(LiveSessionStart, WaitsForTheStartControlAndTakesItsMinutes) {
  LiveSession s(waiting_session_config());
  const std::string not_waiting = invalid_state_of(s, {{"action", "start"}});
  EXPECT_EQ(not_waiting.rfind("POST /api/control: start: the session is not waiting", 0), 0u)
      << not_waiting;
  bool started = false;
  std::thread waiter([&] { started = s.wait_for_start(); });
  for (int i = 0; i < 500 && s.state()["status"] != "waiting"; ++i)
    std::this_thread::sleep_for(2ms);
  ASSERT_EQ(s.state()["status"], "waiting");
  EXPECT_EQ(config_error_of(s, {{"action", "start"}, {"minutes", 0.001}}, false),
            "POST /api/control: start: minutes must be a number in [0.01, 600] (got 0.001)");
  EXPECT_EQ(config_error_of(s, {{"action", "start"}, {"minutes", "7"}}, false),
            "POST /api/control: start: minutes must be a number in [0.01, 600] (got \"7\")");
  EXPECT_EQ(config_error_of(s, {{"action", "pause"}, {"minutes", 7}}, false),
            "POST /api/control: 'minutes' belongs to the start action only");
  EXPECT_EQ(config_error_of(s, {{"action", "begin"}}, false),
            "POST /api/control: unknown action 'begin' (expected pause, resume, reset, speed or "
            "start)");
  std::this_thread::sleep_for(20ms);
  EXPECT_EQ(s.state()["status"], "waiting") << "refused starts start nothing";
  const nlohmann::json r = s.control({{"action", "start"}, {"minutes", 2.5}});
  waiter.join();
  EXPECT_TRUE(started);
  EXPECT_EQ(r["state"]["status"], "starting");
  EXPECT_EQ(r["state"]["minutes"], 2.5);
  EXPECT_EQ(s.state()["log"].back(), "start: a 2.5-minute session");
  s.begin_run(nullptr, "runs/x/run-0");
  s.learner_step(1);
  const nlohmann::json st = s.state();
  EXPECT_EQ(st["status"], "training");
  EXPECT_EQ(st["progress"]["session_seconds"], 150.0);
  // The page keeps the later of two states by rev: the start's answer is older than this one.
  EXPECT_GT(st["rev"].get<int64_t>(), r["state"]["rev"].get<int64_t>());
  EXPECT_EQ(invalid_state_of(s, {{"action", "start"}}), not_waiting);
}

// Without minutes the plan's length stays; stop() ends the wait without a start.
TEST(LiveSessionStart, StartWithoutMinutesKeepsThePlanAndStopEndsTheWait) {
  LiveSession s(waiting_session_config());
  bool started = true;
  std::thread waiter([&] { started = s.wait_for_start(); });
  for (int i = 0; i < 500 && s.state()["status"] != "waiting"; ++i)
    std::this_thread::sleep_for(2ms);
  s.stop();
  waiter.join();
  EXPECT_FALSE(started);
  LiveSession t(waiting_session_config());
  std::thread waiter2([&] { started = t.wait_for_start(); });
  for (int i = 0; i < 500 && t.state()["status"] != "waiting"; ++i)
    std::this_thread::sleep_for(2ms);
  EXPECT_EQ(t.control({{"action", "start"}})["state"]["minutes"], 10.0);
  waiter2.join();
  EXPECT_TRUE(started);
}

}  // namespace
}  // namespace gairl
