// Settings of the off-policy trainers: strict TOML (unknown keys, wrong types, out-of-range
// values name file and key), --set overrides, the shipped presets and the zoo benchmark file.
#include <gtest/gtest.h>

#include "gairl/core/error.h"
#include "gairl/core/paths.h"
#include "gairl/core/settings.h"
#include "gairl/rl/off_policy_train.h"

namespace gairl {
namespace {
namespace fs = std::filesystem;

template <class T>
std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    ConfigFile doc = ConfigFile::parse(text, "my.toml");
    doc.set_all(sets);
    doc.section<T>("");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(RlConfig, UnknownKeyNamesFileTableAndKey) {
  const std::string e = error_of<DqnRunConfig>("[dqn]\nlearning_rat = 0.1\n");
  EXPECT_NE(e.find("my.toml"), std::string::npos) << e;
  EXPECT_NE(e.find("learning_rat"), std::string::npos) << e;
  EXPECT_NE(e.find("dqn"), std::string::npos) << e;
  const std::string top = error_of<Td3RunConfig>("envv = \"Hopper-v4\"\n");
  EXPECT_NE(top.find("envv"), std::string::npos) << top;
  const std::string nested = error_of<Td3RunConfig>("[td3.actor]\nwidth = [3]\n");
  EXPECT_NE(nested.find("width"), std::string::npos) << nested;
}

TEST(RlConfig, WrongTypesAndRangesAreErrors) {
  std::string e = error_of<DqnRunConfig>("[dqn]\nbatch_size = \"big\"\n");
  EXPECT_NE(e.find("batch_size"), std::string::npos) << e;
  e = error_of<DqnRunConfig>("[dqn]\ngamma = 1.5\n");
  EXPECT_NE(e.find("gamma must be in [0, 1]"), std::string::npos) << e;
  e = error_of<DqnRunConfig>("[dqn]\nloss = \"l1\"\n");
  EXPECT_NE(e.find("loss"), std::string::npos) << e;
  e = error_of<DqnRunConfig>("[dqn.net]\nactivation = \"gelu\"\n");
  EXPECT_NE(e.find("activation"), std::string::npos) << e;
  e = error_of<Td3RunConfig>("[loop]\ntrain_freq = 0\n");
  EXPECT_NE(e.find("train_freq must be >= 1"), std::string::npos) << e;
  e = error_of<Td3RunConfig>("[td3]\ntau = 0\n");
  EXPECT_NE(e.find("tau"), std::string::npos) << e;
  e = error_of<Td3RunConfig>("algo = \"dqn\"\n");
  EXPECT_NE(e.find("td3 trainer"), std::string::npos) << e;
  e = error_of<DqnRunConfig>("", {"dqn.batch_size=-4"});
  EXPECT_NE(e.find("--set"), std::string::npos) << e;
  EXPECT_NE(e.find("batch_size"), std::string::npos) << e;
}

TEST(RlConfig, OverridesApplyAfterTheFile) {
  ConfigFile doc = ConfigFile::parse("[dqn]\nbatch_size = 32\n", "x.toml");
  doc.set_all({"dqn.batch_size=128", "dqn.net.hidden=[64, 64]", "dqn.net.activation=relu"});
  const auto c = doc.section<DqnRunConfig>("");
  EXPECT_EQ(c.agent.batch_size, 128);
  EXPECT_EQ(c.agent.net.hidden, (std::vector<int>{64, 64}));
  EXPECT_EQ(c.agent.net.activation, Activation::kRelu);
}

TEST(RlConfig, DefaultsArePaperNetworksAndSb3Values) {
  const DqnRunConfig d;
  EXPECT_EQ(d.agent.net.hidden, (std::vector<int>{100, 100}));
  EXPECT_EQ(d.agent.net.activation, Activation::kTanh);
  EXPECT_EQ(d.agent.batch_size, 32);
  const Td3RunConfig t;
  EXPECT_EQ(t.agent.actor.hidden, (std::vector<int>{100, 100}));
  EXPECT_EQ(t.agent.critic.activation, Activation::kTanh);
  EXPECT_DOUBLE_EQ(t.agent.tau, 0.005);
  EXPECT_EQ(t.agent.policy_delay, 2);
}

TEST(RlConfig, ZooBenchmarkFileHasTheZooValues) {
  const auto c = ConfigFile::load(find_data("configs/bench/sb3-zoo-dqn-cartpole.toml"))
                     .section<DqnRunConfig>("");
  EXPECT_EQ(c.env, "CartPole-v1");
  EXPECT_EQ(c.loop.total_steps, 50000);
  EXPECT_EQ(c.loop.learning_starts, 1000);
  EXPECT_EQ(c.loop.train_freq, 256);
  EXPECT_EQ(c.loop.gradient_steps, 128);
  EXPECT_DOUBLE_EQ(c.agent.learning_rate, 2.3e-3);
  EXPECT_EQ(c.agent.batch_size, 64);
  EXPECT_EQ(c.agent.buffer_size, 100000);
  EXPECT_DOUBLE_EQ(c.agent.gamma, 0.99);
  EXPECT_EQ(c.agent.target_update_interval, 10);
  EXPECT_DOUBLE_EQ(c.agent.exploration_fraction, 0.16);
  EXPECT_DOUBLE_EQ(c.agent.exploration_final_eps, 0.04);
  EXPECT_EQ(c.agent.net.hidden, (std::vector<int>{256, 256}));
  EXPECT_EQ(c.agent.net.activation, Activation::kRelu);
  EXPECT_EQ(c.agent.loss, DqnLoss::kHuber);
  EXPECT_DOUBLE_EQ(c.agent.max_grad_norm, 10);
}

TEST(RlConfig, EveryPresetLoads) {
  int n = 0;
  for (const char* algo : {"dqn", "td3"})
    for (const auto& f : fs::directory_iterator(find_data(std::string("configs/") + algo))) {
      ConfigFile doc = ConfigFile::load(f.path());
      if (std::string(algo) == "dqn")
        EXPECT_EQ(doc.section<DqnRunConfig>("").env + ".toml", f.path().filename().string());
      else
        EXPECT_EQ(doc.section<Td3RunConfig>("").env + ".toml", f.path().filename().string());
      ++n;
    }
  EXPECT_EQ(n, 6);
}

TEST(RlConfig, ResolvedConfigRoundTripsThroughToml) {
  DqnRunConfig c;
  c.env = "CartPole-v1";
  c.agent.net.hidden = {7, 9};
  c.loop.gradient_steps = -1;
  const std::string text = settings_to_toml(c);
  const auto back = ConfigFile::parse(text, "config.toml").section<DqnRunConfig>("");
  EXPECT_EQ(settings_to_json(back), settings_to_json(c));
}

}  // namespace
}  // namespace gairl
