// The GAIRL trainer: a refused run writes nothing, only the GAIRL agent depends on alpha, the live
// hooks, Part 1's budget, resume at every stage; GAIRL on CartPole-v1 from suboptimal
// demonstrations reaches 475 in the median of three seeds (*Learns*). Replays of a feedback log:
// gairl_replay_run_test.cc.
#include "gairl/pipeline/gairl_trainer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/feedback/feedback_log.h"
#include "gairl/pipeline/run_stages.h"
#include "tiny_run.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

// TMP/gairl_pipeline_<name>_<pid>: CTest runs the tests at once, each in a process of its own.
fs::path fresh_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("gairl_pipeline_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

std::vector<std::string> tiny() { return testing::tiny_run_settings(); }

TEST(GairlTrainer, ARunRefusedAfterItsConfigLoadedWritesNothing) {
  // A replay log that is not a feedback log is refused with the config, before any folder.
  const fs::path dir = fresh_dir("late_refusal"), log = fresh_dir("late_refusal.jsonl");
  std::ofstream(log) << "not a feedback log\n";
  std::vector<std::string> sets = tiny();
  sets.push_back("feedback.source=replay");
  sets.push_back("feedback.replay_log=\"" + log.string() + "\"");
  EXPECT_THROW(load_gairl_config({}, sets), ConfigError);
  fs::remove(log);
  // A run folder that cannot be set up whole (a file where curves/ goes) is left as it was:
  // the config record written before the failure is removed again, the user's file is kept.
  fs::create_directories(dir);
  std::ofstream(dir / "curves") << "mine\n";
  GairlRunOptions o;
  o.out_dir = dir;
  EXPECT_THROW(run_gairl(load_gairl_config({}, tiny()), o), std::exception);
  EXPECT_FALSE(fs::exists(dir / "stages")) << "stages/config.json left behind";
  EXPECT_TRUE(fs::is_regular_file(dir / "curves"));
  EXPECT_FALSE(fs::exists(dir / "feedback.jsonl"));
  fs::remove_all(dir);
}

// What a sweep's baselines_once rests on: only the GAIRL agent depends on α. Two runs that
// differ in α alone give BC, GAIL, DQND and DQNH the same numbers; a --gairl-only run trains
// GAIRL to the same numbers as the full run of its α, and nothing else.
TEST(GairlTrainer, OnlyTheGairlAgentDependsOnAlpha) {
  const fs::path a = fresh_dir("alpha_a"), b = fresh_dir("alpha_b"), c = fresh_dir("alpha_c");
  std::vector<std::string> one = tiny(), two = tiny();
  one.push_back("alpha=1");
  two.push_back("alpha=0.1");
  GairlRunOptions oa, ob, oc;
  oa.out_dir = a;
  ob.out_dir = b;
  oc.out_dir = c;
  oc.gairl_only = true;
  const GairlRunResult ra = run_gairl(load_gairl_config({}, one), oa);
  const GairlRunResult rb = run_gairl(load_gairl_config({}, two), ob);
  const GairlRunResult rc = run_gairl(load_gairl_config({}, two), oc);
  for (const char* k : {"gail", "dqnd", "dqnh", "bc"}) {
    EXPECT_EQ(ra.summary["agents"][k]["eval"], rb.summary["agents"][k]["eval"]) << k;
    EXPECT_EQ(ra.summary["agents"][k]["test_runs"], rb.summary["agents"][k]["test_runs"]) << k;
  }
  // α matters to GAIRL: its reward differs from the first Part 2 step on.
  EXPECT_NE(ra.summary["agents"]["gairl"]["eval"], rb.summary["agents"]["gairl"]["eval"]);
  ASSERT_EQ(rc.summary["agents"].size(), 1u);
  EXPECT_EQ(rc.summary["agents"]["gairl"]["eval"], rb.summary["agents"]["gairl"]["eval"]);
  EXPECT_FALSE(fs::exists(c / "curves" / "dqnd.csv"));
  fs::remove_all(a);
  fs::remove_all(b);
  fs::remove_all(c);
}

// The live page's hooks: every shown step carries a finite GAIRL reward, H's loss and D's
// accuracies are reported, and watching changes none of the run's numbers.
TEST(GairlTrainer, LiveHooksReportRewardsAndMetricsWithoutChangingTheRun) {
  const fs::path a = fresh_dir("live_a"), b = fresh_dir("live_b");
  const GairlRunConfig c = load_gairl_config({}, tiny());
  GairlRunOptions plain;
  plain.out_dir = a;
  plain.gairl_only = true;
  const GairlRunResult ra = run_gairl(c, plain);

  GairlRunOptions live = plain;
  live.out_dir = b;
  int part1 = 0, part2 = 0, not_one = 0, losses = 0, rounds = 0;
  bool finite = true, in_range = true;
  int64_t last_updates = 0;
  live.on_step = [&](const LiveStep& s) {
    (std::string(s.phase) == "part1" ? part1 : part2)++;
    finite = finite && std::isfinite(s.gairl_reward);
    if (s.gairl_reward != s.reward) ++not_one;  // CartPole's true reward is 1 every step
  };
  live.on_metrics = [&](const LiveMetrics& m) {
    if (m.hrn_loss) {
      ++losses;
      finite = finite && std::isfinite(*m.hrn_loss) && *m.hrn_loss >= 0;
    }
    if (m.d_expert) {
      ++rounds;
      in_range = in_range && *m.d_expert >= 0 && *m.d_expert <= 1 && m.d_generator &&
                 *m.d_generator >= 0 && *m.d_generator <= 1;
    }
    EXPECT_GE(m.h_updates, last_updates);
    last_updates = m.h_updates;
  };
  const GairlRunResult rb = run_gairl(c, live);
  EXPECT_EQ(part1, ra.summary["agents"]["gairl"]["part1"]["env_steps"].get<int>());
  EXPECT_EQ(part1 + part2, ra.summary["agents"]["gairl"]["env_steps"].get<int>());
  EXPECT_GE(part2, 1500);
  EXPECT_GT(not_one, 3000);  // the GAIRL reward is not the true one
  EXPECT_TRUE(finite);
  EXPECT_TRUE(in_range);
  EXPECT_GT(losses, 0);
  EXPECT_EQ(rounds, ra.summary["agents"]["gairl"]["part1"]["rounds"].get<int>());
  EXPECT_EQ(last_updates, ra.summary["feedback"]["h_updates"].get<int64_t>());
  EXPECT_TRUE(ra.h_params == rb.h_params);
  EXPECT_EQ(ra.summary["agents"]["gairl"]["eval"], rb.summary["agents"]["gairl"]["eval"]);
  fs::remove_all(a);
  fs::remove_all(b);
}

// feedback.part1_budget keeps presses for Part 2: Part 1 stops at it, Part 2 gets the rest.
TEST(GairlTrainer, Part1BudgetLeavesFeedbackForPart2) {
  std::vector<std::string> s = tiny();
  for (const char* k : {"feedback.budget=300", "feedback.delay=\"none\""}) s.push_back(k);
  auto events = [&](const std::string& name, bool capped) {
    std::vector<std::string> t = s;
    if (capped) t.push_back("feedback.part1_budget=40");
    GairlRunOptions o;
    o.out_dir = fresh_dir(name);
    o.gairl_only = true;
    const GairlRunResult r = run_gairl(load_gairl_config({}, t), o);
    fs::remove_all(o.out_dir);
    return std::pair{r.summary["feedback"]["part1_events"].get<int64_t>(),
                     r.summary["feedback"]["events"].get<int64_t>()};
  };
  const auto [p1, all] = events("part1_budget_off", false);
  const auto [p1_capped, all_capped] = events("part1_budget_on", true);
  EXPECT_GT(p1, 40);         // without it Part 1 takes more
  EXPECT_EQ(p1_capped, 40);  // no reaction delay: every press arrives in its part
  EXPECT_GT(all_capped - p1_capped, all - p1);  // Part 2 gets more
  EXPECT_LE(all_capped, 300);
}

std::string file_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A run stopped after an agent's stage or inside one (a kill's stand-in) and resumed ends with the
// numbers, curves, feedback log and H of an uninterrupted run, computed once for every scenario.
// Each scenario is a test of its own, so a failure names it; each runs with --jobs 1 (param 1)
// and, its first attempt and the resume, with --jobs 2 (param 2: the other agents are stopped
// mid-way when one ends the run, at points that vary, so only what does not vary is checked).
class GairlTrainerResume : public ::testing::TestWithParam<int> {
 protected:
  // Smaller than tiny(): seven runs and resumes (the ASan pass runs these too).
  static std::vector<std::string> small() {
    std::vector<std::string> s = tiny();
    for (const char* k : {"gail.total_steps=1024", "part2.total_steps=800",
                          "part2.learning_starts=300", "bc.max_epochs=2", "eval.curve_freq=300"})
      s.push_back(k);
    return s;
  }
  static void SetUpTestSuite() {
    config_ = new GairlRunConfig(load_gairl_config({}, small()));
    GairlRunOptions o;
    o.out_dir = fresh_dir("resume_whole");
    whole_ = new GairlRunResult(run_gairl(*config_, o));
  }
  static void TearDownTestSuite() {
    fs::remove_all(whole_->run_dir);
    delete whole_;
    delete config_;
  }

  // The first attempt in a fresh folder, checkpointing every 200 steps, ended by `stop_after`.
  fs::path stopped_run(const std::string& name, const std::string& stop_after) {
    const fs::path d = fresh_dir("resume_" + name + "_jobs" + std::to_string(GetParam()));
    GairlRunOptions first;
    first.out_dir = d;
    first.checkpoint_every = 200;
    first.stop_after = stop_after;
    first.jobs = GetParam();
    EXPECT_THROW(run_gairl(*config_, first), InvalidState);
    EXPECT_FALSE(fs::exists(d / "summary.json"));
    return d;
  }

  // Without --resume the folder is refused; with it (after `prepare`, a scenario's change to the
  // folder) the run goes on.
  GairlRunResult resumed_run(const fs::path& d,
                             const std::function<void(const GairlRunOptions&)>& prepare = {}) {
    GairlRunOptions again;
    again.out_dir = d;
    again.jobs = GetParam();
    EXPECT_THROW(run_gairl(*config_, again), ConfigError);
    again.resume = true;
    if (prepare) prepare(again);
    return run_gairl(*config_, again);
  }

  // A scenario that only stops and resumes: stopped by `stop_after`, showing `progress` (unless
  // "") to `gairl sweep --dry-run`, then resumed like the whole run (`continued`: as below).
  void stop_and_resume(const std::string& name, const std::string& stop_after,
                       const std::string& progress, const std::string& continued) {
    const fs::path d = stopped_run(name, stop_after);
    if (!progress.empty()) expect_progress(d, progress);
    expect_like_the_whole_run(d, resumed_run(d), continued, false);
  }

  // What `gairl sweep --dry-run` shows of the stopped run: `progress` with one thread; with two
  // it starts with Part 1 and has the stopped agent's part (its checkpoint, or its stage done).
  void expect_progress(const fs::path& d, const std::string& progress) {
    const std::string got = run_progress(d);
    if (GetParam() == 1) {
      EXPECT_EQ(got, progress);
      return;
    }
    EXPECT_EQ(got.rfind("part 1", 0), 0u) << got;
    const size_t cut = progress.find("; ");
    const std::string stopped_part = cut == std::string::npos
                                         ? progress.substr(progress.rfind(", ") + 2)
                                         : progress.substr(cut + 2);
    EXPECT_NE(got.find(stopped_part.substr(0, stopped_part.find(" done"))), std::string::npos)
        << got;
  }

  // The resumed run `r` in `d` ended like the uninterrupted one; the agent named `continued`
  // ("" none) went on from its checkpoint; the log was cut back to Part 1's events iff `log_cut`.
  // Then other settings are refused, naming the key. Removes `d`.
  void expect_like_the_whole_run(const fs::path& d, const GairlRunResult& r,
                                 const std::string& continued, bool log_cut) {
    const GairlRunResult& full = *whole_;
    const fs::path whole = full.run_dir;
    for (const char* k : {"gairl", "gail", "dqnd", "dqnh", "bc"}) {
      EXPECT_EQ(full.summary["agents"][k]["eval"], r.summary["agents"][k]["eval"]) << k;
      EXPECT_EQ(full.summary["agents"][k]["test_runs"], r.summary["agents"][k]["test_runs"]) << k;
      EXPECT_EQ(file_text(whole / "curves" / (std::string(k) + ".csv")),
                file_text(d / "curves" / (std::string(k) + ".csv")))
          << k;
    }
    EXPECT_EQ(full.summary["feedback"], r.summary["feedback"]);
    EXPECT_TRUE(full.h_params == r.h_params);
    const LoadedFeedbackLog la = load_feedback_log(whole / "feedback.jsonl");
    const LoadedFeedbackLog lb = load_feedback_log(d / "feedback.jsonl");
    ASSERT_EQ(la.events.size(), lb.events.size());
    for (size_t i = 0; i < la.events.size(); ++i)
      ASSERT_EQ(la.events[i].step_id(), lb.events[i].step_id()) << i;
    EXPECT_GE(r.summary["resumed"].size(), 2u);  // Part 1 and at least one agent
    for (const std::string agent : {"dqnd", "gairl", "gail"}) {
      const bool from_512 = r.summary["resumed"].dump().find(
                                agent + " (from its checkpoint at step 512") != std::string::npos;
      if (GetParam() == 1 || agent == continued) {  // (two threads: others may have one too)
        EXPECT_EQ(from_512, agent == continued) << r.summary["resumed"].dump();
      }
      // Removed when the agent is done.
      EXPECT_FALSE(fs::exists(d / "stages" / (agent + ".checkpoint.safetensors")));
    }
    // The log was cut back to Part 1's events only there (with two threads also where the GAIRL
    // agent was stopped past its last checkpoint); the whole first log is kept aside.
    if (GetParam() == 1 || log_cut) {
      EXPECT_EQ(fs::exists(d / "stages" / "feedback-attempt-1.jsonl"), log_cut);
    }
    // Other settings are refused, naming the key.
    fs::remove(d / "summary.json");
    GairlRunOptions again;
    again.out_dir = d;
    again.resume = true;
    again.jobs = GetParam();
    std::vector<std::string> other = small();
    other.push_back("alpha=0.25");
    try {
      run_gairl(load_gairl_config({}, other), again);
      ADD_FAILURE() << "other settings were accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("'alpha'"), std::string::npos) << e.what();
    }
    // A nested setting is named by its whole path.
    other = small();
    other.push_back("gail.discriminator.reward=logit");
    try {
      run_gairl(load_gairl_config({}, other), again);
      ADD_FAILURE() << "other settings were accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("'gail.discriminator.reward'"), std::string::npos)
          << e.what();
    }
    fs::remove_all(d);
  }

  static GairlRunConfig* config_;
  static GairlRunResult* whole_;
};
GairlRunConfig* GairlTrainerResume::config_ = nullptr;
GairlRunResult* GairlTrainerResume::whole_ = nullptr;

// Stopped after BC. Its settings record was written before a setting existed
// (gail.discriminator.reward came later): the missing setting is its default, which is how that
// run ran, so it resumes.
TEST_P(GairlTrainerResume, AfterBcWithASettingMissingFromItsRecord) {
  const fs::path d = stopped_run("bc", "bc");
  expect_progress(d, "part 1, bc done");  // what `gairl sweep --dry-run` shows
  const GairlRunResult r = resumed_run(d, [&](const GairlRunOptions&) {
    const fs::path rec = d / "stages" / "config.json";
    nlohmann::json j = nlohmann::json::parse(file_text(rec));
    ASSERT_EQ(j["gail"]["discriminator"].erase("reward"), 1u);
    std::ofstream(rec, std::ios::trunc) << j.dump(1);
  });
  expect_like_the_whole_run(d, r, "", false);
}

// Stopped after the GAIRL agent's stage: its record is kept.
TEST_P(GairlTrainerResume, AfterTheGairlAgent) { stop_and_resume("gairl", "gairl", "", ""); }

// Killed while the GAIRL agent trained, before any checkpoint of it, after its feedback was
// logged (its record removed): it trains again, and the log is cut back to Part 1's events.
TEST_P(GairlTrainerResume, InsideTheGairlAgentBeforeItsCheckpoint) {
  const fs::path d = stopped_run("gairl-mid", "gairl");
  fs::remove(d / "stages" / "gairl.json");
  fs::remove(d / "stages" / "gairl.checkpoint.safetensors");
  expect_like_the_whole_run(d, resumed_run(d), "", true);
}

// Killed inside the DQND agent right after its first checkpoint at or past step 400 (512:
// collection phases are 256 steps; checkpoints every 200), with a curve point written before it;
// the resumed run continues the agent from there. A damaged checkpoint is an error naming the
// file; the intact one then resumes.
TEST_P(GairlTrainerResume, InsideDqndFromItsCheckpoint) {
  const fs::path d = stopped_run("dqnd", "dqnd@400");
  expect_progress(d, "part 1, bc, gairl done; dqnd at step 512 of 800");
  const GairlRunResult r = resumed_run(d, [&](const GairlRunOptions& again) {
    const fs::path ck = d / "stages" / "dqnd.checkpoint.safetensors";
    ASSERT_TRUE(fs::exists(ck));
    const std::string good = file_text(ck);
    std::ofstream(ck, std::ios::binary | std::ios::trunc) << "not a checkpoint";
    try {
      run_gairl(*config_, again);
      ADD_FAILURE() << "a damaged checkpoint was accepted";
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find("dqnd.checkpoint.safetensors"), std::string::npos)
          << e.what();
    }
    std::ofstream(ck, std::ios::binary | std::ios::trunc) << good;
  });
  expect_like_the_whole_run(d, r, "dqnd", false);
}

// The same inside the GAIRL agent, whose checkpoint also holds H, B2, the feedback channel, the
// simulated trainer and the log's length: the resumed run's H, log and curves are those of the
// unbroken run.
TEST_P(GairlTrainerResume, InsideTheGairlAgentFromItsCheckpoint) {
  stop_and_resume("gairl-ck", "gairl@400", "part 1, bc done; gairl at step 512 of 800", "gairl");
}

// Inside the GAIL agent's TRPO continuation, after its checkpoint between rounds at Part 2 step
// 512 (512-step rounds); the resumed run replays the unfinished episode and goes on from there.
TEST_P(GairlTrainerResume, InsideGailFromItsCheckpoint) {
  stop_and_resume("gail", "gail@400", "part 1, bc, gairl, dqnd, dqnh done; gail at step 512 of 800",
                  "gail");
}

INSTANTIATE_TEST_SUITE_P(Jobs, GairlTrainerResume, ::testing::Values(1, 2));

// `gairl run`'s default (CartPole-v1, suboptimal demonstrations, the simulated trainer): over
// seeds 0-2 the median of the GAIRL agent's final evaluation reaches 475 and beats the
// demonstrations it learnt from.
TEST(GairlTrainerLearns, MedianOfThreeSeedsFromSuboptimalDemosReaches475) {
  std::vector<double> finals;
  double demos = 0;
  for (int seed : {0, 1, 2}) {
    const fs::path d = fresh_dir("learns-" + std::to_string(seed));
    GairlRunOptions o;
    o.out_dir = d;
    // The GAIRL agent only (its numbers are the full run's: every agent has its own seeded
    // streams); the four baselines would triple the test's time.
    o.gairl_only = true;
    const GairlRunResult r =
        run_gairl(load_gairl_config({}, {"seed=" + std::to_string(seed)}), o);
    demos = r.summary["demonstrations"]["mean"].get<double>();
    finals.push_back(r.summary["agents"]["gairl"]["eval"]["mean"].get<double>());
    fs::remove_all(d);
  }
  std::vector<double> sorted = finals;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_LT(demos, 400.0);  // the demonstrations really are suboptimal
  EXPECT_GE(sorted[1], 475.0) << "final evaluations of seeds 0-2: " << finals[0] << ", "
                              << finals[1] << ", " << finals[2];
  EXPECT_GT(sorted[1], demos);
}

}  // namespace
}  // namespace gairl
