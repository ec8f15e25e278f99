// The table of per-task facts: one row per registered environment and one environment per row,
// the values the per-task if-chains gave before the table (so a row cannot change a default
// unnoticed), and the error for an unknown id.
#include "gairl/envs/task_profile.h"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/envs/registry.h"

namespace gairl {
namespace {

std::vector<std::string> profile_ids() {
  std::vector<std::string> ids;
  for (const TaskProfile& p : task_profiles()) ids.push_back(p.id);
  return ids;
}

TEST(TaskProfileTest, OneRowPerRegisteredEnvironmentInTheRegistrysOrder) {
  EXPECT_EQ(profile_ids(), env_ids());
  for (const std::string& id : env_ids()) EXPECT_EQ(&task_profile(id), find_task_profile(id));
}

// What feedback_event.cc, gairl_config.cc, expert_judge.cc, report_data.cc and
// dataset_metadata.cc returned before the table.
struct OldFacts {
  int n;
  double alpha;
  const char* label_optimal;
  const char* label_suboptimal;
  const char* entry_point;
};

TEST(TaskProfileTest, ValuesEqualTheFormerPerFileDefaults) {
  const std::map<std::string, OldFacts> old = {
      {"CartPole-v1", {2, 1.0, "CO", "CS", "gymnasium.envs.classic_control.cartpole:CartPoleEnv"}},
      {"MountainCar-v0",
       {6, 1.0, "MC", "MC", "gymnasium.envs.classic_control.mountain_car:MountainCarEnv"}},
      {"LunarLander-v2", {5, 1.0, "LL", "LL", "gymnasium.envs.box2d.lunar_lander:LunarLander"}},
      {"LunarLanderContinuous-v2",
       {5, 1.0, "LL", "LL", "gymnasium.envs.box2d.lunar_lander:LunarLander"}},
      {"InvertedDoublePendulum-v4",
       {4, 0.5, "IDP", "IDP",
        "gymnasium.envs.mujoco.inverted_double_pendulum_v4:InvertedDoublePendulumEnv"}},
      {"Hopper-v4", {5, 0.5, "HP", "HP", "gymnasium.envs.mujoco.hopper_v4:HopperEnv"}},
      {"HalfCheetah-v4",
       {5, 0.5, "HC", "HC", "gymnasium.envs.mujoco.half_cheetah_v4:HalfCheetahEnv"}},
  };
  ASSERT_EQ(old.size(), task_profiles().size());
  for (const TaskProfile& p : task_profiles()) {
    SCOPED_TRACE(p.id);
    const OldFacts& o = old.at(p.id);
    EXPECT_EQ(p.feedback_scale, o.n);
    EXPECT_EQ(p.default_alpha, o.alpha);
    EXPECT_EQ(p.label_optimal, o.label_optimal);
    EXPECT_EQ(p.label_suboptimal, o.label_suboptimal);
    EXPECT_EQ(p.entry_point, o.entry_point);
    // The continuous variant is Gymnasium's LunarLander with continuous = True.
    const nlohmann::json kwargs = p.id == "LunarLanderContinuous-v2"
                                      ? nlohmann::json{{"continuous", true}}
                                      : nlohmann::json::object();
    EXPECT_EQ(p.entry_kwargs, kwargs);
    // The judge's margin was derived from the action space: 0 discrete, 0.25 continuous.
    EXPECT_EQ(p.judgement_margin, make_env(p.id)->action_space().is_discrete() ? 0.0 : 0.25);
  }
}

TEST(TaskProfileTest, NormalisationReferencesKeepTheirFixedParts) {
  // Fixed optima: CartPole's maximum return and the stand-ins; MountainCar's 0 is -200.
  EXPECT_EQ(task_profile("CartPole-v1").reference.kind, ReferenceKind::kFixed);
  EXPECT_EQ(task_profile("CartPole-v1").reference.optimal, 500);
  EXPECT_EQ(task_profile("CartPole-v1").reference.optimal_variance, 0);
  EXPECT_EQ(task_profile("LunarLanderContinuous-v2").reference.optimal, 200);
  EXPECT_EQ(task_profile("Hopper-v4").reference.kind, ReferenceKind::kFixed);
  EXPECT_EQ(task_profile("Hopper-v4").reference.optimal, 3800);
  EXPECT_EQ(task_profile("MountainCar-v0").reference.low, -200);
  for (const char* id :
       {"MountainCar-v0", "LunarLander-v2", "InvertedDoublePendulum-v4", "HalfCheetah-v4"})
    EXPECT_EQ(task_profile(id).reference.kind, ReferenceKind::kDemonstrator) << id;
  for (const TaskProfile& p : task_profiles()) {
    EXPECT_EQ(p.reference.low, p.id == "MountainCar-v0" ? -200 : 0) << p.id;
    EXPECT_EQ(p.reference.optimal_variance, p.id == "CartPole-v1" ? 0 : -1) << p.id;
    // A demonstrator reference shows the measured return in its note.
    EXPECT_TRUE(p.reference.kind != ReferenceKind::kDemonstrator ||
                p.reference.note.find("{}") != std::string::npos)
        << p.id;
  }
}

TEST(TaskProfileTest, UnknownIdNamesItAndListsTheKnownOnes) {
  EXPECT_EQ(find_task_profile("Pong-v5"), nullptr);
  EXPECT_EQ(find_task_profile("cartpole-v1"), nullptr);  // case-sensitive, as the registry
  try {
    task_profile("Pong-v5", "alpha");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("alpha: unknown task 'Pong-v5'", 0), 0u) << msg;
    for (const std::string& id : env_ids()) EXPECT_NE(msg.find(id), std::string::npos) << id;
  }
  try {
    task_profile("");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("unknown task ''", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace gairl
