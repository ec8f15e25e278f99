// CartPole-v1 against Gymnasium 0.29.1: every recorded step, spaces and spec, reset
// distribution, termination thresholds, determinism, bad input and the scene.
#include "gairl/envs/classic/cartpole.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/envs/registry.h"
#include "reference.h"

namespace gairl {
namespace {

nlohmann::json cp_start(double x, double x_dot, double theta, double theta_dot) {
  return {{"initial_state", {x, x_dot, theta, theta_dot}}};
}

std::string cp_message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CartPoleTest, ReproducesEveryReferenceStep) {
  auto env = make_env("CartPole-v1");
  const nlohmann::json doc = testing::load_gymnasium_reference("CartPole-v1");
  ASSERT_EQ(doc.at("env_id"), "CartPole-v1");
  testing::ReferenceCheck check;
  testing::expect_reproduces_reference(*env, doc, 1e-6, &check);
  // 5 random episodes (13 … 53 steps) and 5 heuristic ones truncated at 500.
  EXPECT_EQ(check.steps, 53 + 38 + 16 + 22 + 13 + 5 * 500);
  // float64 dynamics in Gymnasium's operation order: only float32 rounding of the output remains.
  EXPECT_LT(check.max_obs_diff, 1e-7);
}

TEST(CartPoleTest, SpecAndSpacesAreGymnasiums) {
  auto env = make_env("CartPole-v1");
  EXPECT_EQ(env->id(), "CartPole-v1");
  EXPECT_EQ(env->spec().max_episode_steps, 500);
  EXPECT_EQ(env->spec().reward_threshold, 475.0);
  ASSERT_TRUE(env->action_space().is_discrete());
  EXPECT_EQ(env->action_space().n(), 2);
  const Space& obs = env->observation_space();
  ASSERT_EQ(obs.dim(), 4);
  EXPECT_FLOAT_EQ(obs.high()(0), 4.8f);
  EXPECT_EQ(obs.high()(1), FLT_MAX);  // Gymnasium 0.29.1: float32-max, not inf
  EXPECT_FLOAT_EQ(obs.high()(2), 0.41887903f);
  EXPECT_EQ(obs.high()(3), FLT_MAX);
  EXPECT_EQ(obs.low(), -obs.high());
  EXPECT_DOUBLE_EQ(CartPole::kThetaThreshold, 0.20943951023931953);
}

TEST(CartPoleTest, ResetDrawsEveryStateValueUniformlyInFiveHundredths) {
  CartPole env;
  double sum[4] = {0, 0, 0, 0}, lo = 1, hi = -1;
  constexpr int kResets = 2000;
  env.reset(7);
  for (int n = 0; n < kResets; ++n) {
    Vec obs = env.reset();
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(obs(i), static_cast<float>(env.state()[i]));
      sum[i] += env.state()[i];
      lo = std::min(lo, env.state()[i]);
      hi = std::max(hi, env.state()[i]);
    }
  }
  EXPECT_GE(lo, -0.05);
  EXPECT_LT(hi, 0.05);
  EXPECT_LT(lo, -0.049);  // the whole interval is used
  EXPECT_GT(hi, 0.049);
  for (double s : sum) EXPECT_NEAR(s / kResets, 0.0, 0.003);  // σ of the mean ≈ 0.00065
}

TEST(CartPoleTest, SameSeedGivesIdenticalTrajectories) {
  auto run = [](uint64_t seed) {
    CartPole env;
    Rng policy(99);
    std::vector<float> trace;
    Vec obs = env.reset(seed);
    trace.assign(obs.data(), obs.data() + obs.size());
    for (int t = 0; t < 300; ++t) {
      StepResult r = env.step(Action::discrete(policy.integer(2)));
      trace.insert(trace.end(), r.obs.data(), r.obs.data() + r.obs.size());
      if (r.terminated || r.truncated) obs = env.reset();
    }
    return trace;
  };
  EXPECT_EQ(run(3), run(3));
  EXPECT_NE(run(3), run(4));
}

TEST(CartPoleTest, TerminationThresholdsAreStrict) {
  CartPole env;
  // x = 2.4 exactly is still alive; with the velocity the push gives, the next step leaves.
  env.reset_replay(cp_start(2.4, 0, 0, 0));
  StepResult r = env.step(Action::discrete(1));
  EXPECT_EQ(env.state()[0], 2.4);
  EXPECT_FALSE(r.terminated);
  r = env.step(Action::discrete(1));
  EXPECT_GT(env.state()[0], 2.4);
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(r.reward, 1.0);  // the terminating step is rewarded too
  EXPECT_FALSE(r.truncated);

  env.reset_replay(cp_start(0, 0, -CartPole::kThetaThreshold, 0));
  r = env.step(Action::discrete(1));  // θ uses the old θ̇ = 0: still exactly at −12°
  EXPECT_EQ(env.state()[2], -CartPole::kThetaThreshold);
  EXPECT_FALSE(r.terminated);
  r = env.step(Action::discrete(1));  // pushing toward +x tips the pole further to −x
  EXPECT_LT(env.state()[2], -CartPole::kThetaThreshold);
  EXPECT_TRUE(r.terminated);
}

TEST(CartPoleTest, OneStepFollowsTheEulerEquations) {
  CartPole env;
  env.reset_replay(cp_start(0.1, -0.2, 0.05, 0.3));
  env.step(Action::discrete(0));
  // Hand-evaluated from §1.4 with F = −10.
  const double s = std::sin(0.05), c = std::cos(0.05);
  const double temp = (-10 + 0.05 * 0.09 * s) / 1.1;
  const double thetaacc = (9.8 * s - c * temp) / (0.5 * (4.0 / 3.0 - 0.1 * c * c / 1.1));
  const double xacc = temp - 0.05 * thetaacc * c / 1.1;
  EXPECT_NEAR(env.state()[0], 0.1 + 0.02 * -0.2, 1e-15);
  EXPECT_NEAR(env.state()[1], -0.2 + 0.02 * xacc, 1e-15);
  EXPECT_NEAR(env.state()[2], 0.05 + 0.02 * 0.3, 1e-15);
  EXPECT_NEAR(env.state()[3], 0.3 + 0.02 * thetaacc, 1e-15);
  EXPECT_LT(xacc, 0);      // pushed to −x
  EXPECT_GT(thetaacc, 0);  // which tips the pole further to +x
}

TEST(CartPoleTest, TruncatesAtFiveHundredSteps) {
  CartPole env;
  env.reset_replay(cp_start(0, 0, 0, 0));
  StepResult r;
  for (int t = 0; t < 500; ++t) {
    ASSERT_FALSE(env.episode_over()) << t;
    // Lean-correcting push keeps the pole up for the whole episode.
    r = env.step(Action::discrete(env.state()[2] + 0.5 * env.state()[3] > 0 ? 1 : 0));
    ASSERT_FALSE(r.terminated) << t;
    EXPECT_EQ(r.truncated, t == 499) << t;
  }
  EXPECT_TRUE(env.episode_over());
  EXPECT_THROW(env.step(Action::discrete(0)), InvalidState);
}

TEST(CartPoleTest, RejectsBadActions) {
  CartPole env;
  EXPECT_THROW(env.step(Action::discrete(0)), InvalidState);  // before reset
  env.reset(0);
  const std::string msg = cp_message_of([&] { env.step(Action::discrete(2)); });
  EXPECT_NE(msg.find("CartPole-v1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("Discrete(2)"), std::string::npos) << msg;
  EXPECT_THROW(env.step(Action::discrete(-1)), InvalidAction);
  EXPECT_THROW(env.step(Action::box(Vec::Zero(1))), InvalidAction);  // wrong kind
  EXPECT_EQ(env.elapsed_steps(), 0);  // rejected actions change nothing
  EXPECT_NO_THROW(env.step(Action::discrete(1)));
}

TEST(CartPoleTest, RejectsEveryOption) {
  const std::string msg = cp_message_of([] {
    make_env("CartPole-v1", {{"sutton_barto_reward", true}});
  });
  EXPECT_NE(msg.find("sutton_barto_reward"), std::string::npos) << msg;
  EXPECT_NE(msg.find("takes no options"), std::string::npos) << msg;
  EXPECT_THROW(make_env("CartPole-v1", {{"x", 1}}), ConfigError);
  EXPECT_NO_THROW(make_env("CartPole-v1", nlohmann::json::object()));
}

TEST(CartPoleTest, ReplayStartNamesTheBadField) {
  CartPole env;
  auto replay_error = [&](const nlohmann::json& ep) {
    try {
      env.reset_replay(ep);
    } catch (const IoError& e) {
      return std::string(e.what());
    }
    return std::string("(no IoError)");
  };
  EXPECT_NE(replay_error({{"seed", 1}}).find("initial_state: missing"), std::string::npos);
  EXPECT_NE(replay_error({{"initial_state", {0.0, 0.0, 0.0}}})
                .find("initial_state: expected an array of 4"),
            std::string::npos);
  EXPECT_NE(replay_error({{"initial_state", {0.0, 0.0, "x", 0.0}}}).find("initial_state[2]"),
            std::string::npos);
  EXPECT_NE(replay_error({{"initial_state", "abc"}}).find("initial_state"), std::string::npos);
  EXPECT_NE(replay_error(nlohmann::json::array()).find("expected an object"), std::string::npos);
  // A failed replay start leaves no episode running.
  EXPECT_THROW(env.step(Action::discrete(0)), InvalidState);
}

TEST(CartPoleTest, SceneDrawsCartPoleTrackAndAxleInMetres) {
  CartPole env;
  env.reset_replay(cp_start(1.0, 0, 0.2, 0));
  Scene s = env.scene();
  EXPECT_FLOAT_EQ(s.xmin, -2.4f);
  EXPECT_FLOAT_EQ(s.xmax, 2.4f);
  EXPECT_FLOAT_EQ(s.ymax - s.ymin, 3.2f);  // 600×400 px at 125 px/m
  const Shape* pole = nullptr;
  const Shape* cart = nullptr;
  int found = 0;
  for (const Shape& sh : s.shapes) {
    if (sh.label == "pole") pole = &sh;
    if (sh.label == "cart") cart = &sh;
    found += sh.label == "track" || sh.label == "axle" || sh.label == "pole" || sh.label == "cart";
  }
  EXPECT_EQ(found, 4);
  ASSERT_TRUE(pole && cart);
  ASSERT_EQ(cart->points.size(), 4u);
  EXPECT_FLOAT_EQ(cart->points[1][0] - cart->points[0][0], 0.4f);  // 50 px
  // The tip's centre lies 0.96 m along the pole from the axle, at x + L·sin θ.
  ASSERT_EQ(pole->points.size(), 4u);
  const float tip_x = (pole->points[2][0] + pole->points[3][0]) / 2;
  const float tip_y = (pole->points[2][1] + pole->points[3][1]) / 2;
  EXPECT_NEAR(tip_x, 1.0 + 0.96 * std::sin(0.2), 1e-5);
  EXPECT_NEAR(tip_y, 0.06 + 0.96 * std::cos(0.2), 1e-5);
  EXPECT_EQ(s.to_json()["shapes"].size(), s.shapes.size());
}

}  // namespace
}  // namespace gairl
