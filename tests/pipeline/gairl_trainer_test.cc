// The GAIRL trainer: a run replayed from its feedback log trains the same H and gives the same
// numbers; GAIRL on CartPole-v1 from suboptimal demonstrations reaches 475 (*Learns*).
#include "gairl/pipeline/gairl_trainer.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "gairl/feedback/feedback_log.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("gairl_pipeline_" + name);
  fs::remove_all(d);
  return d;
}

// A run of a few seconds: every stage runs, nothing learns much.
std::vector<std::string> tiny() {
  return {"gail.total_steps=2048",
          "gail.g_steps=1",
          "gail.trpo.timesteps_per_batch=512",
          "part2.total_steps=1500",
          "part2.learning_starts=500",
          "dqn.buffer_size=5000",
          "dqn.net.hidden=[32, 32]",
          "bc.max_epochs=5",
          "eval.final_episodes=3",
          "eval.test_runs=2",
          "eval.curve_freq=1000",
          "eval.curve_episodes=1",
          "feedback.train_every=100",
          "hrn.updates_per_feedback=5"};
}

TEST(GairlTrainer, ReplayFromTheFeedbackLogGivesTheSameHAndNumbers) {
  const fs::path a = fresh_dir("replay_a"), b = fresh_dir("replay_b");
  GairlRunOptions oa;
  oa.out_dir = a;
  const GairlRunResult ra = run_gairl(load_gairl_config({}, tiny()), oa);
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

  std::vector<std::string> replay = tiny();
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
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(GairlTrainerLearns, CartPoleFromSuboptimalDemosReaches475) {
  const fs::path d = fresh_dir("learns");
  GairlRunOptions o;
  o.out_dir = d;
  const GairlRunResult r = run_gairl(load_gairl_config({}, {}), o);
  const double demos = r.summary["demonstrations"]["mean"].get<double>();
  const double gairl = r.summary["agents"]["gairl"]["eval"]["mean"].get<double>();
  EXPECT_LT(demos, 400.0);  // the demonstrations really are suboptimal
  EXPECT_GE(gairl, 475.0) << r.summary["agents"].dump();
  EXPECT_GT(gairl, demos);
  fs::remove_all(d);
}

}  // namespace
}  // namespace gairl
