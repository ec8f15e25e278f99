// The simulated trainer's judge on the shipped demonstrators: the expert judged against itself is
// always good, the suboptimal Hopper demonstrator mostly bad, noise lowers the share, and bad
// options name what is wrong.
#include "gairl/pipeline/expert_judge.h"

#include <gtest/gtest.h>

#include <string>

#include "gairl/core/error.h"
#include "gairl/rl/policy.h"

namespace gairl {
namespace {

Policy demonstrator(const std::string& env, const std::string& quality) {
  return Policy::load("data/demonstrators/" + env + "/" + quality);
}

std::string config_error_of(const Policy& p, const JudgeOptions& o) {
  try {
    judge_policy(p, o);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ExpertJudge, DefaultMarginIsZeroForDiscreteAndAQuarterForContinuous) {
  EXPECT_EQ(default_judgement_margin("CartPole-v1"), 0.0);
  EXPECT_EQ(default_judgement_margin("Hopper-v4"), 0.25);
}

TEST(ExpertJudge, TheExpertJudgedAgainstItselfIsAlwaysGood) {
  JudgeOptions o;
  o.episodes = 1;
  const JudgeResult idp = judge_policy(demonstrator("InvertedDoublePendulum-v4", "optimal"), o);
  EXPECT_EQ(idp.steps, 1000);  // the optimal demonstrator holds the whole episode
  EXPECT_EQ(idp.good, 1.0);
  EXPECT_EQ(idp.p10, 0.0);
  EXPECT_EQ(idp.margin, 0.25);
  const JudgeResult cp = judge_policy(demonstrator("CartPole-v1", "optimal"), o);
  EXPECT_EQ(cp.margin, 0.0);
  EXPECT_EQ(cp.good, 1.0);  // Q-advantage of the greedy action is exactly 0
  EXPECT_EQ(cp.steps, 500);
}

TEST(ExpertJudge, NoiseAndAWorseDemonstratorLowerTheGoodShare) {
  JudgeOptions o;
  o.episodes = 2;
  o.noise = 0.1;  // TD3's exploration: RMS ≈ 0.1 < 0.25, still nearly all good
  const JudgeResult explore = judge_policy(demonstrator("Hopper-v4", "optimal"), o);
  EXPECT_GT(explore.good, 0.95);
  EXPECT_LT(explore.p50, 0.0);
  o.noise = 0.3;
  const JudgeResult noisy = judge_policy(demonstrator("Hopper-v4", "optimal"), o);
  EXPECT_LT(noisy.good, 0.8);
  EXPECT_GT(noisy.good, 0.4);
  o.noise = 0;
  // The suboptimal demonstrator (about half the optimal return) is mostly far from the optimal
  // one's actions: measured 7 % good at the default margin, 25 %+ at 0.5.
  const Policy sub = demonstrator("Hopper-v4", "suboptimal");
  const JudgeResult strict = judge_policy(sub, o);
  EXPECT_LT(strict.good, 0.2);
  o.margin = 0.5;
  const JudgeResult lenient = judge_policy(sub, o);
  EXPECT_GT(lenient.good, strict.good + 0.1);
  EXPECT_EQ(lenient.steps, strict.steps);  // judging does not change what the policy does
}

TEST(ExpertJudge, BadOptionsNameTheField) {
  const Policy cp = demonstrator("CartPole-v1", "optimal");
  JudgeOptions o;
  o.episodes = 1;
  o.noise = 0.1;
  EXPECT_NE(config_error_of(cp, o).find("noise applies to continuous actions"), std::string::npos);
  o.noise = -1;
  EXPECT_NE(config_error_of(cp, o).find("noise must be"), std::string::npos);
  o.noise = 0;
  o.margin = -0.5;
  EXPECT_NE(config_error_of(cp, o).find("margin must be >= 0"), std::string::npos);
  o.margin = -1;
  o.expert = "data/demonstrators/MountainCar-v0/optimal";
  EXPECT_NE(config_error_of(cp, o).find("was trained on MountainCar-v0, not CartPole-v1"),
            std::string::npos);
  o.expert = "controller";
  EXPECT_EQ(config_error_of(cp, o), "");
  EXPECT_NE(config_error_of(demonstrator("MountainCar-v0", "optimal"), o)
                .find("is CartPole-v1's, not MountainCar-v0's"),
            std::string::npos);
}

}  // namespace
}  // namespace gairl
