// The Env base class on a minimal task: life cycle (step before reset, after the end), the time
// limit, action validation (index, kind, length, NaN, infinity), pass-through of finite
// out-of-bounds Box actions, seeding, and the default replay hook.
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "gairl/core/error.h"
#include "gairl/envs/env.h"

namespace gairl {
namespace {

// Box(2) actions in [−1, 1]; observation = one RNG draw and the last action; terminates when the
// first action value exceeds 0.9.
class ProbeEnv final : public Env {
 public:
  explicit ProbeEnv(int time_limit)
      : Env({"Probe-v0", time_limit, 0}, Space::box(3, -10.f, 10.f), Space::box(2, -1.f, 1.f)) {}
  Scene scene() const override { return Scene(); }
  int impl_steps = 0;
  Vec last_action;

 protected:
  Vec reset_impl() override {
    Vec obs = Vec::Zero(3);
    obs(0) = static_cast<float>(rng().uniform());
    return obs;
  }
  StepResult step_impl(const Action& a) override {
    ++impl_steps;
    last_action = a.values;
    StepResult r;
    r.obs = Vec::Zero(3);
    r.obs(0) = static_cast<float>(rng().uniform());
    r.obs.tail(2) = a.values;
    r.reward = 1;
    r.terminated = a.values(0) > 0.9f;
    return r;
  }
};

Action base_box(float a, float b) {
  Vec v(2);
  v << a, b;
  return Action::box(v);
}

TEST(EnvBaseTest, StepBeforeResetIsAnInvalidState) {
  ProbeEnv env(10);
  try {
    env.step(base_box(0, 0));
    FAIL();
  } catch (const InvalidState& e) {
    EXPECT_NE(std::string(e.what()).find("Probe-v0: step() called before reset()"),
              std::string::npos);
  }
  EXPECT_EQ(env.impl_steps, 0);
}

TEST(EnvBaseTest, StepAfterTerminationNeedsReset) {
  ProbeEnv env(10);
  env.reset(1);
  StepResult r = env.step(base_box(0.95f, 0));
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_TRUE(env.episode_over());
  try {
    env.step(base_box(0, 0));
    FAIL();
  } catch (const InvalidState& e) {
    EXPECT_NE(std::string(e.what()).find("without reset()"), std::string::npos);
  }
  EXPECT_EQ(env.impl_steps, 1);
  env.reset();
  EXPECT_FALSE(env.episode_over());
  EXPECT_EQ(env.elapsed_steps(), 0);
  EXPECT_NO_THROW(env.step(base_box(0, 0)));
}

TEST(EnvBaseTest, TimeLimitTruncatesOnTheLastStep) {
  ProbeEnv env(3);
  env.reset(1);
  EXPECT_FALSE(env.step(base_box(0, 0)).truncated);
  EXPECT_FALSE(env.step(base_box(0, 0)).truncated);
  StepResult r = env.step(base_box(0.95f, 0));
  EXPECT_TRUE(r.truncated);  // both flags can be set on the same step, as in Gymnasium
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(env.elapsed_steps(), 3);
  EXPECT_THROW(env.step(base_box(0, 0)), InvalidState);

  ProbeEnv unlimited(0);
  unlimited.reset(1);
  for (int t = 0; t < 1000; ++t) ASSERT_FALSE(unlimited.step(base_box(0, 0)).truncated);
}

TEST(EnvBaseTest, RejectsMalformedActionsBeforeTheTaskSeesThem) {
  ProbeEnv env(10);
  env.reset(1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  try {
    env.step(base_box(0, nan));
    FAIL();
  } catch (const InvalidAction& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("Probe-v0 action"), std::string::npos) << msg;
    EXPECT_NE(msg.find("NaN"), std::string::npos) << msg;
  }
  EXPECT_THROW(env.step(base_box(inf, 0)), InvalidAction);
  EXPECT_THROW(env.step(base_box(0, -inf)), InvalidAction);
  EXPECT_THROW(env.step(Action::box(Vec::Zero(3))), InvalidAction);  // wrong length
  EXPECT_THROW(env.step(Action::box(Vec())), InvalidAction);         // no values
  EXPECT_THROW(env.step(Action::discrete(0)), InvalidAction);        // wrong kind
  EXPECT_EQ(env.impl_steps, 0);
  EXPECT_EQ(env.elapsed_steps(), 0);
  EXPECT_FALSE(env.episode_over());  // a rejected action does not end the episode
}

TEST(EnvBaseTest, FiniteOutOfBoundsBoxActionsReachTheTask) {
  ProbeEnv env(10);
  env.reset(1);
  env.step(base_box(-5, 3));  // Gymnasium passes these on; each task clips as it does upstream
  ASSERT_EQ(env.last_action.size(), 2);
  EXPECT_EQ(env.last_action(0), -5.f);
  EXPECT_EQ(env.last_action(1), 3.f);
}

TEST(EnvBaseTest, SeedingRestartsTheStreamAndResetContinuesIt) {
  ProbeEnv a(10), b(10);
  const float a0 = a.reset(42)(0);
  EXPECT_EQ(b.reset(42)(0), a0);
  EXPECT_EQ(a.step(base_box(0, 0)).obs(0), b.step(base_box(0, 0)).obs(0));
  const float a1 = a.reset()(0);
  EXPECT_NE(a1, a0);  // the unseeded reset continues the stream
  EXPECT_EQ(b.reset()(0), a1);
  EXPECT_NE(ProbeEnv(10).reset(43)(0), a0);
}

TEST(EnvBaseTest, ReplayIsRefusedByTasksWithoutIt) {
  ProbeEnv env(10);
  EXPECT_THROW(env.reset_replay({{"initial_state", {0.0}}}), InvalidState);
  EXPECT_THROW(env.step(base_box(0, 0)), InvalidState);
}

}  // namespace
}  // namespace gairl
