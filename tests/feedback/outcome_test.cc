// The goal/failure rules read from the task table give, for every task and every kind of
// episode end, what outcome.cc's former per-id switch gave.
#include "gairl/feedback/outcome.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>

#include "gairl/core/error.h"
#include "gairl/envs/task_profile.h"

namespace gairl {
namespace {

// The rules as outcome.cc wrote them before the table (without the info overrides).
StepOutcome former_outcome_rule(const std::string& id, const ShownStep& s) {
  if (id == "CartPole-v1") {
    if (s.terminated) return StepOutcome::kFailure;
    return s.truncated ? StepOutcome::kGoal : StepOutcome::kNone;
  }
  if (id == "MountainCar-v0") return s.terminated ? StepOutcome::kGoal : StepOutcome::kNone;
  if (id == "LunarLander-v2" || id == "LunarLanderContinuous-v2") {
    if (!s.terminated || !s.reward) return StepOutcome::kNone;
    if (std::abs(*s.reward - 100.0) < 1e-6) return StepOutcome::kGoal;
    if (std::abs(*s.reward + 100.0) < 1e-6) return StepOutcome::kFailure;
    return StepOutcome::kNone;
  }
  if (id == "InvertedDoublePendulum-v4" || id == "Hopper-v4")
    return s.terminated ? StepOutcome::kFailure : StepOutcome::kNone;
  return StepOutcome::kNone;  // HalfCheetah-v4
}

TEST(OutcomeTableTest, EveryTaskAndEndGivesTheFormerOutcome) {
  ASSERT_EQ(task_profiles().size(), 7u);
  int checked = 0;
  for (const TaskProfile& p : task_profiles())
    for (bool terminated : {false, true})
      for (bool truncated : {false, true})
        for (std::optional<double> reward :
             {std::optional<double>(), std::optional<double>(100.0),
              std::optional<double>(-100.0), std::optional<double>(3.0)}) {
          ShownStep s;
          s.terminated = terminated;
          s.truncated = truncated;
          s.reward = reward;
          EXPECT_EQ(step_outcome(p.id, s), former_outcome_rule(p.id, s))
              << p.id << " terminated " << terminated << " truncated " << truncated;
          ++checked;
        }
  EXPECT_EQ(checked, 7 * 16);
}

TEST(OutcomeTableTest, UnknownIdIsAConfigErrorNamingIt) {
  try {
    check_outcome_rules("Pong-v5");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("goal/failure rules"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'Pong-v5'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("HalfCheetah-v4"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace gairl
