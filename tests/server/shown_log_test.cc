// The shown-steps record of a session-paced run (server/shown_log.h): lines written at each
// display episode's end, long episodes split and joined again, a torn line left out, and a real
// session's record replaying the environment exactly, every press credited to a recorded step.
#include "gairl/server/shown_log.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/core/streams.h"
#include "gairl/envs/registry.h"
#include "gairl/server/live_display.h"
#include "recorded_session.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

bool shown_test_same(const Vec& a, const Vec& b) {
  return a.size() == b.size() && (a.array() == b.array()).all();
}

class ShownLogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("gairl-shown-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // Steps 0 … n-1 of display episode `ep` (the last one terminal when `end`).
  void show(ShownLog& log, int ep, int n, bool end, int part = 1) {
    std::unique_ptr<Env> env = make_env("CartPole-v1");
    for (int t = 0; t < n; ++t) {
      const bool last = end && t == n - 1;
      const LiveStep s{"part1", kDisplayEpisodeBase + ep, t, *env, 1.0, last, false, 0.0, 0.0};
      Vec obs = Vec::Constant(4, 0.1f * static_cast<float>(t));
      Vec act = Vec::Zero(2);
      act[t % 2] = 1;
      DisplayFrame f{ShownPair{obs, act}, 0.0, part, 3, ep, Vec(obs.array() + 0.05f)};
      log.add(frame_, 0.01 * static_cast<double>(frame_), s, f);
      ++frame_;
    }
  }
  fs::path dir_;
  int64_t frame_ = 0;
};

TEST_F(ShownLogTest, EpisodesAreWrittenAtTheirEndAndLongOnesSplitAndJoinedAgain) {
  const fs::path file = dir_ / "shown.jsonl";
  {
    ShownLog log(file, "CartPole-v1", "run-0");
    show(log, 0, 3, true);
    EXPECT_EQ(load_json_lines(file).lines.size(), 2u) << "written when the episode ended";
    show(log, 1, kShownLineMaxSteps + 5, false);  // a line at the bound, the rest pending
    EXPECT_EQ(load_json_lines(file).lines.size(), 3u);
    show(log, 2, 2, false, 2);  // another episode, of Part 2: the pending one ends "part"
    log.close();                // the last one "closed"
    EXPECT_THROW(ShownLog(file, "CartPole-v1", "run-0"), IoError) << "never overwritten";
  }
  const LoadedShownLog got = load_shown_log(file);
  EXPECT_EQ(got.header.at("env"), "CartPole-v1");
  ASSERT_EQ(got.episodes.size(), 3u);
  EXPECT_EQ(got.episodes[0].end, "terminated");
  EXPECT_EQ(got.episodes[0].steps.size(), 3u);
  EXPECT_EQ(got.episodes[1].end, "part");
  ASSERT_EQ(got.episodes[1].steps.size(), static_cast<size_t>(kShownLineMaxSteps + 5));
  EXPECT_EQ(got.episodes[1].steps.back().step, kShownLineMaxSteps + 4);
  EXPECT_EQ(got.episodes[2].end, "closed");
  EXPECT_EQ(got.episodes[2].part, 2);
  // Floats come back bit for bit, and the pairs are keyed by the feedback logs' step ids.
  const ShownLogStep& s = got.episodes[1].steps[7];
  EXPECT_EQ(s.obs[0], 0.1f * 7.0f);
  EXPECT_EQ(got.episodes[1].final_obs[0],
            0.1f * static_cast<float>(kShownLineMaxSteps + 4) + 0.05f);
  EXPECT_EQ(s.frame, 3 + 7);
  const auto pairs = shown_pairs(got);
  EXPECT_EQ(pairs.size(), static_cast<size_t>(3 + kShownLineMaxSteps + 5 + 2));
  EXPECT_EQ(pairs.at(StepId{kDisplayEpisodeBase + 1, 7}).action[1], 1.0f);

  // A torn last line (a kill mid-append) is left out and reported; a broken one before it is an
  // error naming the file and line.
  std::ofstream(file, std::ios::app) << "{\"display_episode\": 3, \"ste";
  const LoadedShownLog torn = load_shown_log(file);
  EXPECT_EQ(torn.episodes.size(), 3u);
  EXPECT_NE(torn.warning, "");
  const fs::path bad = dir_ / "bad.jsonl";
  std::ofstream(bad) << load_json_lines(file).lines[0].dump() << "\n{\"display_episode\": 3}\n";
  try {
    (void)load_shown_log(bad);
    FAIL() << "a broken record loaded";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.jsonl: line 2: not a shown-episode record"),
              std::string::npos)
        << e.what();
  }
}

TEST(ShownLogSession, ASessionRunsRecordReplaysTheEnvironmentExactlyAndHoldsEveryPressedStep) {
  const test::RecordedSession& rec = test::shared_recorded_session();
  ASSERT_EQ(rec.failure, "");
  ASSERT_EQ(rec.acks.size(), 8u);
  const fs::path run = rec.dir / "run-0";
  const LoadedShownLog log = load_shown_log(run / kShownLogFile);
  EXPECT_EQ(log.warning, "");
  ASSERT_GE(log.episodes.size(), 2u);
  const uint64_t seed = stream_seed(read_json_file(run / "summary.json").at("seed").get<uint64_t>(),
                                    Stream::kLiveDisplay);
  std::unique_ptr<Env> env = make_env("CartPole-v1");
  int64_t last_frame = -1, replayed = 0;
  for (const ShownLogEpisode& e : log.episodes) {
    EXPECT_EQ(e.episode, kDisplayEpisodeBase + e.display_episode);
    ASSERT_EQ(e.steps.front().step, 0);
    Vec obs = env->reset(seed + static_cast<uint64_t>(e.display_episode));
    for (size_t i = 0; i < e.steps.size(); ++i) {
      const ShownLogStep& s = e.steps[i];
      EXPECT_GT(s.frame, last_frame);
      last_frame = s.frame;
      ASSERT_EQ(s.step, static_cast<int>(i));
      ASSERT_TRUE(shown_test_same(s.obs, obs)) << "episode " << e.display_episode << " step " << i;
      const StepResult r = env->step(env->action_space().decode(s.action.data()));
      EXPECT_EQ(s.reward, r.reward);
      EXPECT_EQ(s.terminated, r.terminated);
      EXPECT_EQ(s.truncated, r.truncated);
      obs = r.obs;
      ++replayed;
    }
    ASSERT_TRUE(shown_test_same(e.final_obs, obs));
    EXPECT_EQ(e.end == "terminated", e.steps.back().terminated);
  }
  EXPECT_GT(replayed, 100);
  // Every step a press was credited to is in the record.
  const auto pairs = shown_pairs(log);
  for (const nlohmann::json& a : rec.acks)
    for (const nlohmann::json& c : a.at("credited"))
      EXPECT_TRUE(pairs.count(StepId{c.at("episode").get<int>(), c.at("step").get<int>()}))
          << c.dump();
}

}  // namespace
}  // namespace gairl
