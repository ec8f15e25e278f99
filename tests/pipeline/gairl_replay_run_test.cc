// Replaying a feedback log into a run: the same config and seed give the same H and numbers; a log
// none of whose events the run can reach fails the run (early when its steps are passed), and a
// log of another task is refused before anything runs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/feedback/feedback_log.h"
#include "gairl/pipeline/gairl_trainer.h"
#include "tiny_run.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

// TMP/gairl_replay_run_<name>_<pid>: CTest runs the tests at once, each in a process of its own.
fs::path replay_run_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("gairl_replay_run_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

std::vector<std::string> replay_tiny() { return testing::tiny_run_settings(); }

TEST(GairlTrainer, ReplayFromTheFeedbackLogGivesTheSameHAndNumbers) {
  const fs::path a = replay_run_dir("replay_a"), b = replay_run_dir("replay_b");
  GairlRunOptions oa;
  oa.out_dir = a;
  const GairlRunResult ra = run_gairl(load_gairl_config({}, replay_tiny()), oa);
  const LoadedFeedbackLog logged = load_feedback_log(a / "feedback.jsonl");
  ASSERT_GT(logged.events.size(), 50u);
  EXPECT_EQ(ra.summary["feedback"]["events"].get<int64_t>(),
            static_cast<int64_t>(logged.events.size()));
  EXPECT_GT(ra.summary["feedback"]["positive"].get<int64_t>(), 0);
  EXPECT_GT(ra.summary["feedback"]["negative"].get<int64_t>(), 0);
  for (const char* k : {"gairl", "gail", "dqnd", "dqnh", "bc"})
    EXPECT_TRUE(ra.summary["agents"].contains(k)) << k;
  EXPECT_TRUE(fs::exists(a / "summary.json"));
  EXPECT_TRUE(fs::exists(a / "curves" / "gairl.csv"));

  std::vector<std::string> replay = replay_tiny();
  replay.push_back("feedback.source=replay");
  replay.push_back("feedback.replay_log=\"" + (a / "feedback.jsonl").string() + "\"");
  GairlRunOptions ob;
  ob.out_dir = b;
  const GairlRunResult rb = run_gairl(load_gairl_config({}, replay), ob);
  ASSERT_EQ(ra.h_params.size(), rb.h_params.size());
  EXPECT_TRUE(ra.h_params == rb.h_params) << "H differs after replay";
  for (const char* k : {"gairl", "gail", "dqnd", "dqnh", "bc"}) {
    EXPECT_EQ(ra.summary["agents"][k]["eval"], rb.summary["agents"][k]["eval"]) << k;
    EXPECT_EQ(ra.summary["agents"][k]["test_runs"], rb.summary["agents"][k]["test_runs"]) << k;
  }
  EXPECT_EQ(ra.summary["feedback"]["events"], rb.summary["feedback"]["events"]);
  // The replay says how much of its log it delivered: all of it here.
  const nlohmann::json& replayed = rb.summary["feedback"]["replay"];
  EXPECT_EQ(replayed["delivered"].get<size_t>(), logged.events.size());
  EXPECT_EQ(replayed["events"].get<size_t>(), logged.events.size());
  EXPECT_FALSE(ra.summary["feedback"].contains("replay"));
  fs::remove_all(a);
  fs::remove_all(b);
}

// A log none of whose events the run reaches fails the run instead of training without feedback;
// a log of another task is refused before anything runs.
TEST(GairlTrainer, ReplayOfALogTheRunNeverReachesFails) {
  const fs::path dir = replay_run_dir("replay_unreached"), logs = replay_run_dir("replay_logs");
  FeedbackLogHeader h;
  h.run = "elsewhere";
  h.env = "CartPole-v1";
  h.scale = 2;
  auto log = FeedbackLog::create(logs / "far.jsonl", h);
  for (int i = 0; i < 3; ++i) {
    FeedbackEvent e;
    e.run = "elsewhere";
    e.episode = 100000;  // never reached by a tiny run
    e.step = i;
    e.value = 1;
    e.press = i;
    e.received_at = {100000, i};
    log->append(e);
  }
  std::vector<std::string> replay = replay_tiny();
  replay.push_back("feedback.source=replay");
  replay.push_back("feedback.replay_log=\"" + (logs / "far.jsonl").string() + "\"");
  GairlRunOptions o;
  o.out_dir = dir;
  o.gairl_only = true;
  try {
    run_gairl(load_gairl_config({}, replay), o);
    ADD_FAILURE() << "a run that reached none of its replay log's events passed";
  } catch (const InvalidState& e) {
    EXPECT_NE(std::string(e.what()).find("far.jsonl: 0 of 3 events delivered"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  EXPECT_FALSE(fs::exists(dir / "policies" / "gairl"));

  // Events at step 100000 of episode 0, which no CartPole episode reaches: the run fails at its
  // first step of episode 1, in Part 1, before any agent trains.
  auto short_log = FeedbackLog::create(logs / "past.jsonl", h);
  for (int i = 0; i < 3; ++i) {
    FeedbackEvent e;
    e.run = "elsewhere";
    e.episode = 0;
    e.step = 100000 + i;
    e.value = 1;
    e.press = i;
    e.received_at = {0, 100000 + i};
    short_log->append(e);
  }
  short_log.reset();
  replay.back() = "feedback.replay_log=\"" + (logs / "past.jsonl").string() + "\"";
  fs::remove_all(dir);
  try {
    run_gairl(load_gairl_config({}, replay), o);
    ADD_FAILURE() << "a run that passed every step of its replay log's events passed";
  } catch (const InvalidState& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("past.jsonl: none of its 3 events can be delivered: this run reached episode 1 "
                     "step 0"),
              std::string::npos)
        << m;
  }
  EXPECT_FALSE(fs::exists(dir / "stages" / "part1.json"));  // it failed inside Part 1
  EXPECT_FALSE(fs::exists(dir / "summary.json"));

  h.env = "MountainCar-v0";
  h.scale = feedback_scale(h.env);
  FeedbackLog::create(logs / "mc.jsonl", h);
  replay.back() = "feedback.replay_log=\"" + (logs / "mc.jsonl").string() + "\"";
  try {
    load_gairl_config({}, replay);
    ADD_FAILURE() << "a MountainCar log was accepted for CartPole";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("recorded on MountainCar-v0"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
  fs::remove_all(logs);
}

}  // namespace
}  // namespace gairl
