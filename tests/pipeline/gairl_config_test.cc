// GAIRL run configs: the shipped ones load; bad ones fail before any training with a message
// naming the file and the key; c_gairl = c_gail + α·H.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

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
  EXPECT_EQ(c.feedback.source, "simulated");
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
