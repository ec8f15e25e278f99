// What a live session writes and says beside the run (issue #20): the web log holds one line per
// press (a 60-fps Deep TAMER press included) and still reads logs of version 1; speed changes,
// pauses and resumes are log lines and control records that readers skip; each part is
// explained as it starts; the finished run's result names the demonstrations' return, the
// task's optimum and the saved policy with the command that replays it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../pipeline/tiny_run.h"
#include "gairl/core/error.h"
#include "gairl/core/rng.h"
#include "gairl/envs/registry.h"
#include "gairl/feedback/feedback_replay.h"
#include "gairl/server/live_session.h"
#include "gairl/server/part_texts.h"
#include "gairl/server/serve_run.h"
#include "gairl/server/serve.h"
#include "gairl/server/session_result.h"
#include "gairl/server/web_feedback.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

class SessionLogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("gairl-sesslog-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  FeedbackLogHeader header() const {
    FeedbackLogHeader h;
    h.run = "run-0";
    h.env = "CartPole-v1";
    h.scale = 2;
    h.meta = {{"fps", 15}};
    return h;
  }
  std::shared_ptr<WebFeedbackSource> source() {
    return std::make_shared<WebFeedbackSource>("run-0", "CartPole-v1", CreditConfig{},
                                               FeedbackLog::create(web_log(), header()));
  }
  fs::path web_log() const { return dir_ / "feedback-web.jsonl"; }
  fs::path dir_;
};

std::string session_log_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

size_t session_log_lines(const fs::path& p) {
  const std::string t = session_log_text(p);
  return static_cast<size_t>(std::count(t.begin(), t.end(), '\n'));
}

TEST_F(SessionLogTest, PressAtSixtyFpsIsOneLineInBothLogs) {
  auto s = source();
  Rng rng(3);
  for (int k = 0; k < 360; ++k) s->shown(k, StepId{0, k}, k / 60.0 + rng.uniform(0.0, 0.004));
  PressRequest r;
  r.value = 1;
  r.frame = 359;
  r.client_time = 10;
  const size_t header_bytes = fs::file_size(web_log());
  const PressResult p = s->press(r, 6.0, 1.7e9);
  ASSERT_GT(p.weights.size(), 220u);
  // Before: one line of ~225 bytes per credited step, ~51 kB for this press.
  const size_t web_bytes = fs::file_size(web_log()) - header_bytes;
  EXPECT_EQ(session_log_lines(web_log()), 2u);
  EXPECT_LT(web_bytes, 6000u);
  const LoadedFeedbackLog web = load_feedback_log(web_log());
  ASSERT_EQ(web.events.size(), p.weights.size());
  for (size_t i = 0; i < p.weights.size(); ++i) {
    EXPECT_EQ(web.events[i].step_id(), p.weights[i].id);
    EXPECT_EQ(web.events[i].weight, p.weights[i].weight);  // bit for bit
  }
  // The run takes them after its next step and logs them in its own log, again one line.
  ShownStep next;
  next.run = "run-0";
  next.episode = 0;
  next.step = 360;
  s->observe(next);
  const std::vector<FeedbackEvent> taken = s->take_feedback();
  auto run_log = FeedbackLog::create(dir_ / "feedback.jsonl", header());
  run_log->append(taken);
  EXPECT_EQ(session_log_lines(run_log->path()), 2u);
  const std::vector<FeedbackEvent> recorded = recorded_session_feedback(dir_, "CartPole-v1");
  ASSERT_EQ(recorded.size(), taken.size());
  EXPECT_EQ(recorded.back(), taken.back());
}

TEST_F(SessionLogTest, SessionOfVersionOneLogsStillResumes) {
  // The web log of a session written before press records; the run had taken press 0.
  fs::copy_file(fs::path(GAIRL_TEST_DATA_DIR) / "feedback" / "v1-web-log.jsonl", web_log());
  const LoadedFeedbackLog old = load_feedback_log(web_log());
  ASSERT_EQ(old.events.size(), 12u);
  std::vector<FeedbackEvent> press0(old.events.begin(), old.events.begin() + 8);
  FeedbackLog::create(dir_ / "feedback.jsonl", header())->append(press0);
  const std::vector<FeedbackEvent> recorded = recorded_session_feedback(dir_, "CartPole-v1");
  ASSERT_EQ(recorded.size(), 12u);
  for (size_t i = 0; i < 12; ++i) EXPECT_EQ(recorded[i], old.events[i]) << i;
}

TEST_F(SessionLogTest, SpeedPauseAndResumeAreLoggedAndSkippedByReaders) {
  LiveSessionConfig c;
  c.env = "CartPole-v1";
  LiveSession session(c);
  session.begin_run(source(), dir_.string());
  session.control({{"action", "speed"}, {"fps", 60}});
  session.control({{"action", "speed"}, {"fps", 60}});  // no change: nothing logged
  session.control({{"action", "pause"}});
  session.control({{"action", "pause"}});
  session.control({{"action", "resume"}});
  const nlohmann::json lines = session.state()["log"];
  ASSERT_EQ(lines.size(), 3u) << lines.dump();
  EXPECT_EQ(lines[0], "speed 15 → 60 fps");
  EXPECT_EQ(lines[1], "paused");
  EXPECT_EQ(lines[2], "resumed");
  const LoadedFeedbackLog log = load_feedback_log(web_log());
  EXPECT_EQ(log.header.meta["fps"], 15);  // the header keeps the first rate …
  ASSERT_EQ(log.controls.size(), 3u);     // … and the records say what changed
  EXPECT_EQ(log.controls[0]["control"], "speed");
  EXPECT_EQ(log.controls[0]["from_fps"], 15.0);
  EXPECT_EQ(log.controls[0]["fps"], 60.0);
  EXPECT_NE(log.controls[0]["note"].get<std::string>().find("header"), std::string::npos);
  EXPECT_EQ(log.controls[1]["control"], "pause");
  EXPECT_EQ(log.controls[2]["control"], "resume");
  EXPECT_TRUE(log.events.empty());
  EXPECT_EQ(FeedbackReplay::from_log(web_log(), "CartPole-v1").total(), 0);
  EXPECT_TRUE(recorded_session_feedback(dir_, "CartPole-v1").empty());
}

TEST_F(SessionLogTest, EachPartIsExplainedAsItStarts) {
  LiveSessionConfig c;
  c.env = "CartPole-v1";
  c.fps = 1000;
  c.parts = part_texts_json({true, 0.05, 1.0});
  LiveSession session(c);
  session.begin_run(nullptr, dir_.string());
  EXPECT_EQ(session.state()["parts"].size(), 2u);  // the texts, in the snapshot from the start
  EXPECT_EQ(session.state()["part"], 0);
  auto env = make_env("CartPole-v1");
  env->reset(1);
  int64_t cursor = 0;
  bool closed = false;
  (void)session.wait_messages(cursor, std::chrono::milliseconds(0), closed);
  for (const char* phase : {"part1", "part1", "part2", "part2"})
    session.show(LiveStep{phase, 4, 0, *env, 1.0, false, false, 0.05, 0.5});
  std::vector<nlohmann::json> parts;
  int frames = 0;
  for (const std::string& m : session.wait_messages(cursor, std::chrono::milliseconds(0), closed)) {
    if (m.rfind("event: part\n", 0) == 0)
      parts.push_back(nlohmann::json::parse(m.substr(m.find("data: ") + 6)));
    if (m.rfind("event: frame\n", 0) != 0) continue;
    ++frames;  // display pace shows the learner's own episodes: display_episode is the episode
    EXPECT_EQ(nlohmann::json::parse(m.substr(m.find("data: ") + 6))["display_episode"], 4);
  }
  EXPECT_EQ(frames, 4);
  ASSERT_EQ(parts.size(), 2u);
  EXPECT_EQ(parts[0]["part"], 1);
  EXPECT_EQ(parts[1]["part"], 2);
  const std::string one = parts[0]["text"], two = parts[1]["text"];
  EXPECT_NE(one.find("GAIL generator"), std::string::npos);
  EXPECT_NE(one.find("α₁ = 0.05"), std::string::npos);
  EXPECT_NE(two.find("new DQN agent"), std::string::npos);
  EXPECT_NE(two.find("starts over"), std::string::npos);
  EXPECT_NE(two.find("α = 1"), std::string::npos);
  EXPECT_EQ(session.state()["part"], 2);
  const nlohmann::json log = session.state()["log"];
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[1], parts[1]["title"]);
  EXPECT_NE(part_text_json({false, 0.05, 0.5}, 2)["text"].get<std::string>().find("TD3"),
            std::string::npos);
  EXPECT_THROW(part_text_json({}, 3), InvalidState);
}

// part2.prefill: Part 2's text says what the agent's buffer starts with instead of "from
// scratch", and `gairl serve` hands the run's setting to the texts.
TEST(SessionLogPrefill, Part2sTextSaysWhatItsBufferStartsWith) {
  const std::string plain = part_text_json({true, 0.05, 1.0}, 2)["text"];
  const std::string demos = part_text_json({true, 0.05, 1.0, "demos"}, 2)["text"];
  const std::string both = part_text_json({true, 0.05, 1.0, "demos+part1"}, 2)["text"];
  EXPECT_NE(plain.find("from scratch"), std::string::npos);
  for (const std::string& t : {demos, both}) {
    EXPECT_EQ(t.find("from scratch"), std::string::npos) << t;
    EXPECT_NE(t.find("replay buffer already holds the demonstrations' steps"), std::string::npos)
        << t;
    EXPECT_NE(t.find("α = 1"), std::string::npos) << t;
  }
  EXPECT_NE(demos.find("part2.prefill = \"demos\""), std::string::npos) << demos;
  EXPECT_EQ(demos.find("Part 1's generator steps"), std::string::npos) << demos;
  EXPECT_NE(both.find("and Part 1's generator steps (part2.prefill = \"demos+part1\")"),
            std::string::npos)
      << both;
  // Part 1's text is the same either way.
  EXPECT_EQ(part_text_json({true, 0.05, 1.0, "demos"}, 1), part_text_json({true, 0.05, 1.0}, 1));
  GairlRunConfig cfg = default_gairl_config();
  cfg.alpha = 1;
  cfg.part2.prefill = Part2Prefill::kDemos;
  const LiveSessionConfig sc = training_session_config(ServeOptions{}, cfg, "session");
  ASSERT_EQ(sc.parts.size(), 2u);
  EXPECT_EQ(sc.parts[1]["text"], demos);
  cfg.part2.prefill = Part2Prefill::kNone;
  EXPECT_EQ(training_session_config(ServeOptions{}, cfg, "session").parts[1]["text"], plain);
}

nlohmann::json session_summary_example() {
  return {{"env", "CartPole-v1"},
          {"agents",
           {{"gairl",
             {{"eval", {{"mean", 481.5}, {"std", 12.25}, {"episodes", 100}}},
              {"env_steps", 110720},
              {"policy", "policies/gairl"}}}}},
          {"demonstrations",
           {{"mean", 104.5}, {"std", 30.0}, {"episodes", 10}, {"source", "built-in suboptimal"}}},
          {"feedback", {{"events", 351}}}};
}

TEST(SessionResult, NamesDemonstrationsOptimumAndTheReplayCommand) {
  const fs::path run = fs::path("runs") / "serve-x" / "run-0";
  const nlohmann::json r = session_result(session_summary_example(), run);
  EXPECT_EQ(r["return"], 481.5);
  EXPECT_EQ(r["return_std"], 12.25);
  EXPECT_EQ(r["episodes"], 100);
  EXPECT_EQ(r["demos_return"], 104.5);
  EXPECT_EQ(r["optimum"], 500.0);  // CartPole-v1's maximum return
  EXPECT_EQ(r["policy_dir"], (run / "policies" / "gairl").string());
  EXPECT_EQ(r["replay_command"], "gairl serve --replay runs/serve-x/run-0/policies/gairl");
  EXPECT_EQ(r["run_dir"], run.string());
  EXPECT_EQ(r["feedback"]["events"], 351);
  const std::string text = session_result_text(r);
  EXPECT_NE(text.find("GAIRL return 481.5 ± 12.2 over 100 episodes; demonstrations 104.5; task "
                      "optimum 500.0"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("watch it: gairl serve --replay runs/serve-x/run-0/policies/gairl"),
            std::string::npos);
  EXPECT_EQ(replay_command("my runs/it's"), "gairl serve --replay 'my runs/it'\\''s'");
  nlohmann::json bad = session_summary_example();
  bad["agents"]["gairl"].erase("policy");
  try {
    session_result(bad, run);
    ADD_FAILURE() << "a summary without the policy passed";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("agents.gairl.policy"), std::string::npos) << e.what();
  }
}

TEST(SessionResult, SaysWhichPart2PolicyWasKept) {
  const fs::path run = fs::path("runs") / "serve-x" / "run-0";
  // Without "kept" in the summary (gairl run, --pace display) the last policy is the result.
  EXPECT_EQ(session_result(session_summary_example(), run)["kept"]["policy"], "last");
  EXPECT_EQ(session_result_text(session_result(session_summary_example(), run)).find("kept:"),
            std::string::npos);
  nlohmann::json s = session_summary_example();
  s["agents"]["gairl"]["kept"] = {{"policy", "best"},
                                  {"env_steps", 85720},
                                  {"curve_return", 500.0},
                                  {"last", {{"episodes", 100}, {"mean", 203.25}, {"std", 8.0}}}};
  const nlohmann::json r = session_result(s, run);
  EXPECT_EQ(r["kept"]["policy"], "best");
  EXPECT_EQ(r["kept"]["env_steps"], 85720);
  EXPECT_EQ(r["kept"]["last"]["mean"], 203.25);
  const std::string text = session_result_text(r);
  EXPECT_NE(text.find("kept: the best Part 2 policy by its greedy evaluations (500.0 at env step "
                      "85720); the last policy's final evaluation 203.2 ± 8.0"),
            std::string::npos)
      << text;
}

TEST_F(SessionLogTest, AFinishedServeRunPrintsItsResultAndTheReplayCommand) {
  ServeOptions o;
  o.overrides = testing::tiny_run_settings();
  o.pace = "display";  // lockstep at 500 fps: the tiny run ends in seconds (session pace: minutes)
  o.port = 0;
  o.fps = 500;
  o.exit_when_done = true;
  o.handle_signals = false;
  o.out = (dir_ / "serve").string();
  o.on_ready = [](const std::string&, int) {};
  ::testing::internal::CaptureStdout();
  serve(o);
  const std::string out = ::testing::internal::GetCapturedStdout();
  const fs::path policy = dir_ / "serve" / "run-0" / "policies" / "gairl";
  EXPECT_TRUE(fs::exists(policy / "policy.json"));
  EXPECT_NE(out.find("over 3 episodes; demonstrations "), std::string::npos) << out;  // tiny run
  EXPECT_NE(out.find("; task optimum 500.0"), std::string::npos) << out;
  EXPECT_NE(out.find("watch it: gairl serve --replay " + policy.string() + "\n"), std::string::npos)
      << out;
}

}  // namespace
}  // namespace gairl
