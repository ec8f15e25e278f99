// GAIRL run configs: the shipped ones load; bad ones fail before any training with a message
// naming the file and the key; c_gairl = c_gail + α·H.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/core/paths.h"
#include "gairl/imitation/controller_demos.h"
#include "gairl/imitation/dataset.h"
#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/pipeline/rewards.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

fs::path write_config(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("gairl_pipeline_cfg_" + name + ".toml");
  std::ofstream(p) << text;
  return p;
}

// The ConfigError message of loading `text`, or "" when it loads.
std::string error_of(const std::string& name, const std::string& text) {
  const fs::path p = write_config(name, text);
  try {
    load_gairl_config(p, {});
  } catch (const ConfigError& e) {
    fs::remove(p);
    return e.what();
  }
  fs::remove(p);
  return "";
}

void expect_names(const std::string& msg, const std::string& file, const std::string& key) {
  EXPECT_NE(msg.find(file), std::string::npos) << msg;
  EXPECT_NE(msg.find(key), std::string::npos) << msg;
}

TEST(GairlConfig, BuiltInDefaultIsCartPoleSuboptimalSimulated) {
  const GairlRunConfig c = load_gairl_config({}, {});
  EXPECT_EQ(c.env, "CartPole-v1");
  EXPECT_EQ(c.demo_quality, "suboptimal");
  EXPECT_EQ(c.feedback.source, FeedbackSourceKind::kSimulated);
  EXPECT_DOUBLE_EQ(c.alpha, 1.0);  // the task's α (paper)
  EXPECT_LT(c.alpha1, c.alpha);
}

TEST(GairlConfig, ShippedConfigLoadsAndEqualsTheDefault) {
  const GairlRunConfig c = load_gairl_config(find_data("configs/gairl/cartpole.toml"), {});
  const GairlRunConfig d = load_gairl_config({}, {});
  EXPECT_EQ(settings_to_json(c), settings_to_json(d));
}

TEST(GairlConfig, TaskAlphas) {
  EXPECT_DOUBLE_EQ(default_alpha("MountainCar-v0"), 1.0);
  EXPECT_DOUBLE_EQ(default_alpha("LunarLander-v2"), 1.0);
  EXPECT_DOUBLE_EQ(default_alpha("InvertedDoublePendulum-v4"), 0.5);
  EXPECT_DOUBLE_EQ(default_alpha("Hopper-v4"), 0.5);
  EXPECT_DOUBLE_EQ(default_alpha("HalfCheetah-v4"), 0.5);
  const GairlRunConfig c = load_gairl_config({}, {"alpha=0.25"});
  EXPECT_DOUBLE_EQ(c.alpha, 0.25);
}

TEST(GairlConfig, UnknownKeyNamesFileAndKey) {
  expect_names(error_of("unknown", "alpah = 1.0\n"), "gairl_pipeline_cfg_unknown", "alpah");
  expect_names(error_of("unknown2", "[hrn]\nlearning_rate = 1.0\n"), "gairl_pipeline_cfg_unknown2",
               "learning_rate");
}

TEST(GairlConfig, WrongTypeNamesFileAndKey) {
  expect_names(error_of("type", "alpha = \"large\"\n"), "gairl_pipeline_cfg_type", "alpha");
  expect_names(error_of("type2", "[hrn]\nbatch_size = 1.5\n"), "gairl_pipeline_cfg_type2",
               "batch_size");
}

TEST(GairlConfig, NegativeAlphaNamesFileAndKey) {
  expect_names(error_of("alpha", "alpha = -0.5\n"), "gairl_pipeline_cfg_alpha", "alpha");
  expect_names(error_of("alpha_m1", "alpha = -1\n"), "gairl_pipeline_cfg_alpha_m1", "alpha");
  expect_names(error_of("alpha1", "alpha1 = -0.1\n"), "gairl_pipeline_cfg_alpha1", "alpha1");
}

TEST(GairlConfig, MissingDatasetNamesFileAndKey) {
  const std::string m = error_of("missing", "demos = \"no/such/demos\"\n");
  expect_names(m, "gairl_pipeline_cfg_missing", "demos");
  EXPECT_NE(m.find("no/such/demos"), std::string::npos) << m;
}

TEST(GairlConfig, DatasetOfAnotherEnvNamesFileKeyAndBothEnvs) {
  const fs::path dir = fs::temp_directory_path() / "gairl_pipeline_cfg_cartpole_demos";
  fs::remove_all(dir);
  write_dataset(dir, cartpole_controller_demos(2, 0));
  const std::string m =
      error_of("otherenv", "env = \"MountainCar-v0\"\ndemos = \"" + dir.string() + "\"\n");
  expect_names(m, "gairl_pipeline_cfg_otherenv", "demos");
  EXPECT_NE(m.find("CartPole-v1"), std::string::npos) << m;
  EXPECT_NE(m.find("MountainCar-v0"), std::string::npos) << m;
  fs::remove_all(dir);
}

TEST(GairlConfig, MissingReplayLogNamesKey) {
  const std::string m =
      error_of("replay", "[feedback]\nsource = \"replay\"\nreplay_log = \"no/such.jsonl\"\n");
  expect_names(m, "gairl_pipeline_cfg_replay", "replay_log");
}

// The ConfigError message of the built-in config with `sets`, or "" when it loads.
std::string set_error(const std::vector<std::string>& sets) {
  try {
    load_gairl_config({}, sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(GairlConfig, OverrideErrorsNameTheSetNotTheDefaults) {
  EXPECT_EQ(set_error({"alpha=-1"}), "--set: alpha must be >= 0 (got -1)");
  const std::string env = set_error({"env=Nope-v0"});
  EXPECT_EQ(env.rfind("--set: env = \"Nope-v0\": ", 0), 0u) << env;
  EXPECT_EQ(env.find("built-in"), std::string::npos) << env;
  const std::string demos = set_error({"demos=no/such/demos"});
  EXPECT_EQ(demos.rfind("--set: demos = \"no/such/demos\": no such dataset folder", 0), 0u)
      << demos;
  EXPECT_EQ(set_error({"feedback.source=replay", "feedback.replay_log=no/such.jsonl"}),
            "--set: [feedback] replay_log = \"no/such.jsonl\": no such file");
}

TEST(GairlConfig, AbsurdOrNonFiniteSettingsAreRefusedNamingKeyValueAndRange) {
  // What made runs endless, exhausted memory, or diverged and saved an all-NaN policy.
  EXPECT_EQ(set_error({"hrn.updates_per_feedback=1000000"}),
            "--set: [hrn] updates_per_feedback must be in [0, 10000] (got 1000000)");
  EXPECT_EQ(set_error({"eval.final_episodes=1e9"}),
            "--set: [eval] final_episodes must be in [1, 100000] (got 1000000000)");
  EXPECT_EQ(set_error({"hrn.hidden=[100000, 100000]"}),
            "--set: [hrn] hidden[0] must be in [1, 4096] (got 100000)");
  EXPECT_EQ(set_error({"dqn.learning_rate=inf"}),
            "--set: [dqn] learning_rate must be in (0, 1] (got inf)");
  EXPECT_EQ(set_error({"dqn.learning_rate=1e30"}),
            "--set: [dqn] learning_rate must be in (0, 1] (got 1e+30)");
  EXPECT_EQ(set_error({"dqn.learning_rate=nan"}).rfind("--set: [dqn] learning_rate must be", 0),
            0u);
  EXPECT_EQ(set_error({"hrn.lr=-0.1"}).rfind("--set: [hrn] lr must be", 0), 0u);
  EXPECT_EQ(set_error({"part2.total_steps=1e12"}),
            "--set: [part2] total_steps must be in [1, 100000000] (got 1000000000000)");
  EXPECT_EQ(set_error({"gail.trpo.gamma=inf"}).rfind("--set: [gail.trpo] gamma must be", 0), 0u);
  EXPECT_EQ(set_error({"feedback.min_delay=nan"}).rfind("--set: [feedback] min_delay must be", 0),
            0u);
  EXPECT_EQ(set_error({"alpha1=inf"}).rfind("--set: alpha1 must be", 0), 0u);
  // A file's value is attributed to the file.
  expect_names(error_of("width", "[dqn.net]\nhidden = [64, 5000]\n"), "gairl_pipeline_cfg_width",
               "[dqn.net] hidden[1] must be in [1, 4096] (got 5000)");
}

class ConstReward : public RewardModel {
 public:
  explicit ConstReward(float v) : v_(v) {}
  void reward(const RewardBatch& b, Vec& out) const override {
    out = Vec::Constant(b.obs.cols(), v_);
  }
  std::string name() const override { return "const"; }

 private:
  float v_;
};

TEST(GairlReward, IsCgailPlusAlphaTimesH) {
  ConstReward c(0.7f), h(-2.0f);
  Mat o = Mat::Zero(4, 3), a = Mat::Zero(2, 3);
  Vec r = Vec::Zero(3);
  RewardBatch b{o, a, o, r};
  Vec out;
  GairlReward(c, h, 0.5).reward(b, out);
  for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(out(i), 0.7f - 1.0f);
  GairlReward(c, h, 0.0).reward(b, out);
  EXPECT_FLOAT_EQ(out(0), 0.7f);
  EXPECT_THROW(GairlReward(c, h, -1.0), ConfigError);
}

}  // namespace
}  // namespace gairl
