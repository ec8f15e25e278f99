// MountainCar-v0 against Gymnasium 0.29.1 (every recorded step), the paper reward option,
// walls and goal, reset distribution, determinism, bad input and the scene.
#include "gairl/envs/classic/mountain_car.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "gairl/core/error.h"
#include "gairl/envs/registry.h"
#include "reference.h"

namespace gairl {
namespace {

nlohmann::json mc_start(double position, double velocity) {
  return {{"initial_state", {position, velocity}}};
}

std::string config_error(const nlohmann::json& options) {
  try {
    make_env("MountainCar-v0", options);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no ConfigError)";
}

TEST(MountainCarTest, ReproducesEveryReferenceStep) {
  auto env = make_env("MountainCar-v0");
  const nlohmann::json doc = testing::load_gymnasium_reference("MountainCar-v0");
  ASSERT_EQ(doc.at("env_id"), "MountainCar-v0");
  testing::ReferenceCheck check;
  testing::expect_reproduces_reference(*env, doc, 1e-6, &check);
  EXPECT_EQ(check.steps, 5 * 200 + 116 + 122 + 116 + 115 + 124);
  EXPECT_LT(check.max_obs_diff, 1e-7);
}

TEST(MountainCarTest, SpecAndSpacesAreGymnasiums) {
  auto env = make_env("MountainCar-v0");
  EXPECT_EQ(env->spec().max_episode_steps, 200);
  EXPECT_EQ(env->spec().reward_threshold, -110.0);
  EXPECT_EQ(env->action_space().describe(), "Discrete(3)");
  EXPECT_EQ(env->observation_space().describe(), "Box([-1.2, -0.07], [0.6, 0.07], (2,), float32)");
}

TEST(MountainCarTest, PaperRewardIsDistanceFromMinusPointZeroSix) {
  auto paper = make_env("MountainCar-v0", {{"reward", "paper"}});
  auto gym = make_env("MountainCar-v0", {{"reward", "gymnasium"}});
  EXPECT_EQ(paper->spec().reward_threshold, 0.0);  // −110 refers to Gymnasium's reward
  paper->reset(5);
  gym->reset(5);
  int steps = 0;
  bool saw_positive_side = false;
  while (!paper->episode_over()) {
    // Push with the velocity: swings up and reaches the flag in about 120 steps.
    const double v = static_cast<const MountainCar&>(*paper).state()[1];
    const Action a = Action::discrete(v >= 0 ? 2 : 0);
    StepResult p = paper->step(a), g = gym->step(a);
    // Same dynamics and flags; only the reward differs.
    ASSERT_EQ(p.obs, g.obs);
    ASSERT_EQ(p.terminated, g.terminated);
    ASSERT_EQ(p.truncated, g.truncated);
    EXPECT_EQ(g.reward, -1.0);
    const double pos = static_cast<const MountainCar&>(*paper).state()[0];
    EXPECT_EQ(p.reward, std::abs(pos + 0.06));
    EXPECT_NEAR(p.reward, std::abs(p.obs(0) + 0.06), 1e-7);
    saw_positive_side = saw_positive_side || pos > -0.06;
    ++steps;
  }
  EXPECT_LT(steps, 200);  // reached the flag: termination is unchanged by the option
  EXPECT_TRUE(saw_positive_side);
}

TEST(MountainCarTest, BadOptionsNameTheOptionAndTheAcceptedValues) {
  std::string msg = config_error({{"reward", "sparse"}});
  EXPECT_NE(msg.find("'reward'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("\"gymnasium\", \"paper\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("sparse"), std::string::npos) << msg;
  msg = config_error({{"reward", 1}});
  EXPECT_NE(msg.find("must be one of"), std::string::npos) << msg;
  msg = config_error({{"rewards", "paper"}});
  EXPECT_NE(msg.find("unknown option 'rewards'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("accepted options: reward"), std::string::npos) << msg;
  msg = config_error(nlohmann::json::array({1}));
  EXPECT_NE(msg.find("options must be"), std::string::npos) << msg;
}

TEST(MountainCarTest, ResetPositionIsUniformInMinusPointSixToMinusPointFour) {
  MountainCar env;
  env.reset(11);
  double lo = 0, hi = -1, sum = 0;
  constexpr int kResets = 2000;
  for (int n = 0; n < kResets; ++n) {
    env.reset();
    lo = std::min(lo, env.state()[0]);
    hi = std::max(hi, env.state()[0]);
    sum += env.state()[0];
    ASSERT_EQ(env.state()[1], 0.0);
  }
  EXPECT_GE(lo, -0.6);
  EXPECT_LT(hi, -0.4);
  EXPECT_LT(lo, -0.599);
  EXPECT_GT(hi, -0.401);
  EXPECT_NEAR(sum / kResets, -0.5, 0.002);  // σ of the mean ≈ 0.0013
}

TEST(MountainCarTest, LeftWallIsInelasticAndSpeedIsClipped) {
  MountainCar env;
  env.reset_replay(mc_start(-1.19, -0.07));
  env.step(Action::discrete(0));
  EXPECT_EQ(env.state()[0], -1.2);
  EXPECT_EQ(env.state()[1], 0.0);

  env.reset_replay(mc_start(-0.5, 0.0699));
  env.step(Action::discrete(2));
  EXPECT_EQ(env.state()[1], 0.07);  // clipped before the position update
  EXPECT_DOUBLE_EQ(env.state()[0], -0.5 + 0.07);
}

TEST(MountainCarTest, TerminatesAtTheFlagOnlyWhenNotRollingBack) {
  MountainCar env;
  env.reset_replay(mc_start(0.49, 0.02));
  StepResult r = env.step(Action::discrete(2));
  EXPECT_GE(env.state()[0], 0.5);
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(r.reward, -1.0);

  env.reset_replay(mc_start(0.55, -0.001));
  r = env.step(Action::discrete(0));
  EXPECT_GE(env.state()[0], 0.5);
  EXPECT_LT(env.state()[1], 0.0);
  EXPECT_FALSE(r.terminated);
}

TEST(MountainCarTest, SameSeedGivesIdenticalTrajectories) {
  auto run = [](uint64_t seed) {
    MountainCar env;
    Rng policy(5);
    std::vector<float> trace;
    for (int ep = 0; ep < 3; ++ep) {
      Vec obs = ep == 0 ? env.reset(seed) : env.reset();
      trace.insert(trace.end(), obs.data(), obs.data() + obs.size());
      while (!env.episode_over()) {
        StepResult r = env.step(Action::discrete(policy.integer(3)));
        trace.insert(trace.end(), r.obs.data(), r.obs.data() + r.obs.size());
      }
    }
    return trace;
  };
  EXPECT_EQ(run(8), run(8));
  EXPECT_NE(run(8), run(9));
}

TEST(MountainCarTest, RejectsBadActionsAndReplayFields) {
  MountainCar env;
  EXPECT_THROW(env.step(Action::discrete(1)), InvalidState);
  env.reset(0);
  EXPECT_THROW(env.step(Action::discrete(3)), InvalidAction);
  EXPECT_THROW(env.step(Action::box(Vec::Zero(3))), InvalidAction);
  try {
    env.reset_replay({{"initial_state", {-0.5}}});
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("initial_state: expected an array of 2"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(env.reset_replay({{"initial_state", {-0.5, nullptr}}}), IoError);
  EXPECT_THROW(env.reset_replay({{"initial_qpos", {-0.5, 0}}}), IoError);
}

TEST(MountainCarTest, SceneDrawsTrackCarWheelsAndFlag) {
  MountainCar env;
  env.reset_replay(mc_start(-0.5, 0));
  Scene s = env.scene();
  EXPECT_FLOAT_EQ(s.xmin, -1.2f);
  EXPECT_FLOAT_EQ(s.xmax, 0.6f);
  EXPECT_FLOAT_EQ(s.ymin, 0.f);
  EXPECT_FLOAT_EQ(s.ymax, 1.2f);
  std::map<std::string, const Shape*> by_label;
  for (const Shape& sh : s.shapes) by_label[sh.label] = &sh;
  for (const char* l : {"track", "car", "wheel_front", "wheel_rear", "flag", "flagpole"})
    ASSERT_TRUE(by_label.count(l)) << l;
  const Shape& track = *by_label["track"];
  ASSERT_EQ(track.points.size(), 100u);
  EXPECT_FLOAT_EQ(track.points.front()[0], -1.2f);
  EXPECT_FLOAT_EQ(track.points.back()[0], 0.6f);
  EXPECT_NEAR(track.points.back()[1], 0.45 * std::sin(1.8) + 0.55, 1e-6);
  // The wheels sit on either side of the car's position, 10 px above the track there.
  const auto& wf = by_label["wheel_front"]->points[0];
  const auto& wr = by_label["wheel_rear"]->points[0];
  EXPECT_NEAR((wf[0] + wr[0]) / 2, -0.5, 1e-6);
  EXPECT_NEAR((wf[1] + wr[1]) / 2, MountainCar::height(-0.5) + 0.03, 1e-6);
  EXPECT_NEAR(by_label["flag"]->points[0][0], 0.5, 1e-6);
}

}  // namespace
}  // namespace gairl
