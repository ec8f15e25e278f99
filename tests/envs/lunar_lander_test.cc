// LunarLander-v2 / LunarLanderContinuous-v2 against Gymnasium 0.29.1: free flight step by step,
// the heuristic controller over whole episodes, terrain, determinism, clipping, options, replay
// input, bad actions and the scene.
#include "gairl/envs/box2d/lunar_lander.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/envs/box2d/lunar_heuristic.h"
#include "gairl/envs/registry.h"
#include "reference.h"

namespace gairl {
namespace {

const char* const kLanderIds[] = {"LunarLander-v2", "LunarLanderContinuous-v2"};

// Free-flight tolerance on every observation value. Gymnasium runs Box2D 2.3 (pybox2d), we run
// 2.4.1, whose joint solver differs (sequential instead of block-solved limits, predictive
// limits). With the 2.3 limit timing reproduced (see advance()), the two agree in flight to
// float32 rounding plus solver convergence: measured at most 4.2e-5 over the 20 recorded
// episodes (2,354 free-flight steps). 1e-4 leaves room for compiler/FMA differences but still
// fails if a leg stops one step early (that shows as ~8e-3 in obs[5]) or a constant is off.
constexpr double kFreeFlightTol = 1e-4;
// Rewards are 100 × differences of the shaping terms, so they inherit 100 × the observation
// error (measured at most 1.6e-3).
constexpr double kFreeFlightRewardTol = 1e-2;

Action action_of(const nlohmann::json& a) {
  if (!a.is_array()) return Action::discrete(a.get<int>());
  Vec v(static_cast<Eigen::Index>(a.size()));
  for (size_t i = 0; i < a.size(); ++i) v(static_cast<Eigen::Index>(i)) = a[i].get<float>();
  return Action::box(v);
}

bool has_leg_contact(const nlohmann::json& obs) {
  return obs[6].get<double>() > 0 || obs[7].get<double>() > 0;
}

std::string ll_message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

Action ll_box(float a0, float a1) { return Action::box(Eigen::Vector2f(a0, a1)); }

class LunarLanderReference : public ::testing::TestWithParam<const char*> {};

TEST_P(LunarLanderReference, FreeFlightMatchesGymnasiumStepByStep) {
  const std::string id = GetParam();
  auto env = make_env(id);
  const nlohmann::json doc = testing::load_gymnasium_reference(id);
  ASSERT_EQ(doc.at("env_id"), id);
  int free_steps = 0;
  double max_obs = 0, max_reward = 0;
  for (const auto& ep : doc.at("episodes")) {
    SCOPED_TRACE(id + " seed " + ep.at("seed").dump() + " " + ep.at("policy").dump());
    Vec obs = env->reset_replay(ep);
    for (int i = 0; i < 8; ++i) {
      EXPECT_NEAR(obs(i), ep.at("reset_obs")[i].get<double>(), kFreeFlightTol) << "reset " << i;
      max_obs = std::max(max_obs, std::abs(obs(i) - ep["reset_obs"][i].get<double>()));
    }
    const auto& actions = ep.at("actions");
    for (size_t t = 0; t < actions.size(); ++t) {
      const StepResult r = env->step(action_of(actions[t]));
      const auto& want = ep.at("obs")[t];
      // The first leg contact happens on the same step as in Gymnasium; from there on contact
      // dynamics (not compared step by step) take over.
      ASSERT_EQ(r.obs(6), want[6].get<double>()) << "leg 0 contact at step " << t;
      ASSERT_EQ(r.obs(7), want[7].get<double>()) << "leg 1 contact at step " << t;
      if (has_leg_contact(want)) break;
      for (int i = 0; i < 8; ++i) {
        ASSERT_NEAR(r.obs(i), want[i].get<double>(), kFreeFlightTol) << "step " << t << " " << i;
        max_obs = std::max(max_obs, std::abs(r.obs(i) - want[i].get<double>()));
      }
      const double reward = ep.at("rewards")[t].get<double>();
      ASSERT_NEAR(r.reward, reward, kFreeFlightRewardTol) << "step " << t;
      max_reward = std::max(max_reward, std::abs(r.reward - reward));
      // Crashes with the hull and flights off the screen end on the same step, with −100.
      ASSERT_EQ(r.terminated, ep.at("terminated")[t].get<bool>()) << "step " << t;
      ++free_steps;
      if (r.terminated) break;
    }
  }
  EXPECT_EQ(free_steps, id == "LunarLander-v2" ? 1125 : 1229);
  RecordProperty("max_obs_diff", std::to_string(max_obs));
  RecordProperty("max_reward_diff", std::to_string(max_reward));
}

// The controller against Gymnasium's own decisions: on the recorded heuristic episodes, each
// recorded action is what lunar_heuristic makes of the observation before it.
TEST_P(LunarLanderReference, HeuristicReproducesGymnasiumsActions) {
  const std::string id = GetParam();
  const bool continuous = id != "LunarLander-v2";
  const nlohmann::json doc = testing::load_gymnasium_reference(id);
  int compared = 0;
  for (const auto& ep : doc.at("episodes")) {
    if (ep.at("policy") != "heuristic") continue;
    const auto& actions = ep.at("actions");
    for (size_t t = 0; t < actions.size(); ++t) {
      const auto& o = t == 0 ? ep.at("reset_obs") : ep.at("obs")[t - 1];
      Vec obs(8);
      for (int i = 0; i < 8; ++i) obs(i) = o[i].get<float>();
      const Action a = lunar_heuristic(obs, continuous);
      if (continuous) {
        ASSERT_EQ(a.values.size(), 2);
        EXPECT_NEAR(a.values(0), actions[t][0].get<double>(), 1e-6) << "step " << t;
        EXPECT_NEAR(a.values(1), actions[t][1].get<double>(), 1e-6) << "step " << t;
      } else {
        EXPECT_EQ(a.index, actions[t].get<int>()) << "step " << t;
      }
      ++compared;
    }
  }
  EXPECT_GT(compared, 1000);
}

// Whole episodes are not step-exact on Box2D 2.4.1 (contacts differ), so compare outcomes: the
// heuristic, closed-loop on our observations, from each recorded heuristic episode's terrain,
// force and draws, must score within 5 % of the recorded mean and land in as many episodes.
TEST_P(LunarLanderReference, HeuristicScoresAndLandsLikeGymnasium) {
  const std::string id = GetParam();
  const bool continuous = id != "LunarLander-v2";
  auto env = make_env(id);
  const nlohmann::json doc = testing::load_gymnasium_reference(id);
  double ours = 0, theirs = 0;
  int episodes = 0, our_landings = 0, their_landings = 0;
  for (const auto& ep : doc.at("episodes")) {
    if (ep.at("policy") != "heuristic") continue;
    Vec obs = env->reset_replay(ep);
    double ret = 0;
    StepResult r;
    do {
      r = env->step(lunar_heuristic(obs, continuous));
      obs = r.obs;
      ret += r.reward;
    } while (!r.terminated && !r.truncated);
    ours += ret;
    theirs += ep.at("episode_return").get<double>();
    // Landed: came to rest (asleep), which ends the episode with +100.
    our_landings += r.terminated && r.reward == 100.0;
    their_landings += ep.at("terminated").back().get<bool>() && ep.at("rewards").back() == 100.0;
    ++episodes;
  }
  ASSERT_EQ(episodes, 5);
  ours /= episodes;
  theirs /= episodes;
  EXPECT_NEAR(ours, theirs, 0.05 * std::abs(theirs));
  EXPECT_EQ(our_landings, their_landings);
  EXPECT_EQ(their_landings, 5);
  RecordProperty("mean_return", std::to_string(ours));
  RecordProperty("reference_mean_return", std::to_string(theirs));
}

INSTANTIATE_TEST_SUITE_P(BothVariants, LunarLanderReference, ::testing::ValuesIn(kLanderIds),
                         [](const auto& info) {
                           return std::string(info.param) == "LunarLander-v2" ? "Discrete"
                                                                              : "Continuous";
                         });

TEST(LunarLanderTest, SpecAndSpacesAreGymnasiumsV2) {
  for (const char* id : kLanderIds) {
    auto env = make_env(id);
    EXPECT_EQ(env->id(), id);
    EXPECT_EQ(env->spec().max_episode_steps, 1000);
    EXPECT_EQ(env->spec().reward_threshold, 200.0);
    const Space& obs = env->observation_space();
    ASSERT_EQ(obs.dim(), 8);
    EXPECT_FLOAT_EQ(obs.high()(0), 1.5f);
    EXPECT_FLOAT_EQ(obs.high()(2), 5.f);
    EXPECT_FLOAT_EQ(obs.high()(4), static_cast<float>(M_PI));
    EXPECT_FLOAT_EQ(obs.high()(7), 1.f);
    EXPECT_FLOAT_EQ(obs.low()(7), 0.f);
  }
  EXPECT_EQ(make_env("LunarLander-v2")->action_space().describe(), "Discrete(4)");
  const Space a =
      make_env("LunarLanderContinuous-v2")->action_space();  // copy: the env is a temporary
  ASSERT_FALSE(a.is_discrete());
  EXPECT_EQ(a.dim(), 2);
  EXPECT_EQ(a.low()(0), -1.f);
  EXPECT_EQ(a.high()(1), 1.f);
}

TEST(LunarLanderTest, TerrainIsFlattenedAndSmoothedWithPointThreeThree) {
  const nlohmann::json doc = testing::load_gymnasium_reference("LunarLander-v2");
  const nlohmann::json& ep = doc.at("episodes")[0];
  LunarLander env(false, {});
  env.reset_replay(ep);
  std::vector<double> h = ep.at("terrain_heights").get<std::vector<double>>();
  for (int i = 3; i <= 7; ++i) h[i] = 40.0 / 3 / 4;  // helipad_y = H/4
  // Python's height[-1] is height[11].
  EXPECT_DOUBLE_EQ(env.terrain()[0], 0.33 * (h[11] + h[0] + h[1]));
  EXPECT_DOUBLE_EQ(env.terrain()[2], 0.33 * (h[1] + h[2] + h[3]));
  EXPECT_DOUBLE_EQ(env.terrain()[10], 0.33 * (h[9] + h[10] + h[11]));
  for (int i = 4; i <= 6; ++i) EXPECT_NEAR(env.terrain()[i], 3.3, 1e-12) << i;  // not 3.3333
}

TEST(LunarLanderTest, SameSeedSameTrajectoryAndFreshWorldPerEpisode) {
  for (const char* id : kLanderIds) {
    auto run = [&](uint64_t seed) {
      auto env = make_env(id);
      Rng policy(99);
      std::vector<float> trace;
      Vec obs = env->reset(seed);
      for (int episode = 0; episode < 3; ++episode) {
        if (episode > 0) obs = env->reset();
        trace.insert(trace.end(), obs.data(), obs.data() + obs.size());
        for (bool done = false; !done;) {
          const Action a = env->action_space().is_discrete()
                               ? Action::discrete(policy.integer(4))
                               : ll_box(static_cast<float>(policy.uniform(-1, 1)),
                                        static_cast<float>(policy.uniform(-1, 1)));
          const StepResult r = env->step(a);
          trace.insert(trace.end(), r.obs.data(), r.obs.data() + r.obs.size());
          trace.push_back(static_cast<float>(r.reward));
          done = r.terminated || r.truncated;
        }
      }
      return trace;
    };
    const std::vector<float> a = run(5), b = run(5), c = run(6);
    EXPECT_GT(a.size(), 3u * 9 * 20);
    EXPECT_EQ(a, b) << id;
    EXPECT_NE(a, c) << id;
  }
  // Re-seeding the same environment repeats the episode exactly: nothing of the previous world
  // (Box2D keeps contact and broad-phase state) survives a reset.
  auto env = make_env("LunarLander-v2");
  std::vector<float> first, second;
  for (auto* trace : {&first, &second}) {
    Vec obs = env->reset(11);
    for (bool done = false; !done;) {
      const StepResult r = env->step(lunar_heuristic(obs, false));
      obs = r.obs;
      trace->insert(trace->end(), obs.data(), obs.data() + obs.size());
      done = r.terminated || r.truncated;
    }
  }
  EXPECT_EQ(first, second);
}

TEST(LunarLanderTest, ResetDrawsTerrainAndForceFromTheSeed) {
  LunarLander env(false, {});
  std::map<int, int> seen;
  double force_sum = 0;
  for (uint64_t s = 0; s < 200; ++s) {
    const Vec obs = env.reset(s);
    // The reset's no-op step: the lander (with its legs, 4.96 kg) has just been pushed by a force
    // of |f| ≤ 1000 per component for 1/50 s: |Δv| ≤ 4.03 units/s, i.e. |obs[2]| ≤ 0.81.
    EXPECT_LE(std::abs(obs(2)), 0.85f);
    EXPECT_EQ(obs(6), 0.f);
    force_sum += obs(2);
    seen[static_cast<int>(env.terrain()[0] * 2)]++;
  }
  EXPECT_NEAR(force_sum / 200, 0.0, 0.1);  // symmetric force distribution (σ of mean ≈ 0.033)
  EXPECT_GT(seen.size(), 5u);              // terrain varies with the seed
}

TEST(LunarLanderTest, ContinuousActionsAreClippedAndThresholded) {
  const nlohmann::json doc = testing::load_gymnasium_reference("LunarLanderContinuous-v2");
  const nlohmann::json& ep = doc.at("episodes")[1];
  LunarLander env(true, {});
  auto trajectory = [&](const Action& a) {
    env.reset_replay(ep);
    std::vector<float> trace;
    for (int t = 0; t < 20; ++t) {
      const StepResult r = env.step(a);
      trace.insert(trace.end(), r.obs.data(), r.obs.data() + r.obs.size());
      trace.push_back(static_cast<float>(r.reward));
    }
    return trace;
  };
  // Out-of-range values act as the bound.
  EXPECT_EQ(trajectory(ll_box(7.f, -3.f)), trajectory(ll_box(1.f, -1.f)));
  // Main engine only for a0 > 0, side engines only for |a1| > 0.5: these are all "no engine".
  const auto idle = trajectory(ll_box(0.f, 0.f));
  EXPECT_EQ(trajectory(ll_box(-1.f, 0.5f)), idle);
  EXPECT_EQ(trajectory(ll_box(0.f, -0.5f)), idle);
  EXPECT_NE(trajectory(ll_box(0.01f, 0.f)), idle);
  EXPECT_NE(trajectory(ll_box(0.f, 0.51f)), idle);
}

TEST(LunarLanderTest, OptionsChangeGravityAndWind) {
  const nlohmann::json doc = testing::load_gymnasium_reference("LunarLander-v2");
  const nlohmann::json& ep = doc.at("episodes")[0];
  for (double g : {-10.0, -5.0}) {
    auto env = make_env("LunarLander-v2", {{"gravity", g}});
    env->reset_replay(ep);
    // Once the legs swing at their motor speed (about 10 steps) and before they reach their
    // limits (about 24), the lander falls freely: obs[3] = vy·(H/2)/FPS changes by
    // g/FPS·(H/2)/FPS per step.
    for (int t = 0; t < 12; ++t) env->step(Action::discrete(0));
    const float vy0 = env->step(Action::discrete(0)).obs(3);
    const float vy1 = env->step(Action::discrete(0)).obs(3);
    EXPECT_NEAR(vy1 - vy0, g / 50 * (40.0 / 6) / 50, 1e-4) << g;
  }
  auto calm = make_env("LunarLander-v2");
  auto windy = make_env("LunarLander-v2", {{"enable_wind", true}, {"wind_power", 20.0}});
  calm->reset(3);
  windy->reset(3);
  double dx = 0;
  for (int t = 0; t < 30; ++t) {
    const Vec a = calm->step(Action::discrete(0)).obs, b = windy->step(Action::discrete(0)).obs;
    dx = std::max(dx, static_cast<double>(std::abs(a(0) - b(0))));
  }
  EXPECT_GT(dx, 1e-3);
}

TEST(LunarLanderTest, BadOptionsNameTheOption) {
  EXPECT_THROW(make_env("LunarLander-v2", {{"gravity", -12.0}}), ConfigError);
  EXPECT_THROW(make_env("LunarLander-v2", {{"gravity", 0.0}}), ConfigError);
  EXPECT_THROW(make_env("LunarLander-v2", {{"gravity", -20.0}}), ConfigError);
  EXPECT_THROW(make_env("LunarLander-v2", {{"gravity", "low"}}), ConfigError);
  EXPECT_THROW(make_env("LunarLander-v2", {{"enable_wind", "yes"}}), ConfigError);
  EXPECT_THROW(make_env("LunarLander-v2", {{"wind_power", std::nan("")}}), ConfigError);
  EXPECT_THROW(make_env("LunarLander-v2", {{"turbulence_power", nullptr}}), ConfigError);
  EXPECT_NO_THROW(make_env("LunarLanderContinuous-v2", {{"gravity", -11.99},
                                                        {"enable_wind", false},
                                                        {"wind_power", 15.0},
                                                        {"turbulence_power", 1.5}}));
  const std::string m = ll_message_of([] { make_env("LunarLander-v2", {{"continuous", true}}); });
  EXPECT_NE(m.find("'continuous'"), std::string::npos) << m;
  EXPECT_NE(m.find("gravity"), std::string::npos) << m;  // lists what is accepted
  const std::string g = ll_message_of([] { make_env("LunarLander-v2", {{"gravity", 3}}); });
  EXPECT_NE(g.find("'gravity'"), std::string::npos) << g;
}

TEST(LunarLanderTest, BadActionsAreTypedErrors) {
  auto discrete = make_env("LunarLander-v2");
  discrete->reset(0);
  EXPECT_THROW(discrete->step(Action::discrete(4)), InvalidAction);
  EXPECT_THROW(discrete->step(Action::discrete(-1)), InvalidAction);
  EXPECT_THROW(discrete->step(ll_box(0.f, 0.f)), InvalidAction);
  auto continuous = make_env("LunarLanderContinuous-v2");
  continuous->reset(0);
  EXPECT_THROW(continuous->step(Action::box(Vec::Zero(3))), InvalidAction);
  EXPECT_THROW(continuous->step(Action::box(Vec::Zero(1))), InvalidAction);
  EXPECT_THROW(continuous->step(Action::discrete(1)), InvalidAction);
  EXPECT_THROW(continuous->step(ll_box(std::nanf(""), 0.f)), InvalidAction);
  EXPECT_THROW(continuous->step(ll_box(0.f, std::numeric_limits<float>::infinity())),
               InvalidAction);
  // The rejected actions did not advance the episode.
  EXPECT_EQ(continuous->elapsed_steps(), 0);
  // step after the end: spin with the left engine until the episode ends.
  auto env = make_env("LunarLander-v2");
  env->reset(1);
  StepResult r;
  do r = env->step(Action::discrete(1));
  while (!r.terminated && !r.truncated);
  EXPECT_THROW(env->step(Action::discrete(0)), InvalidState);
  EXPECT_THROW(make_env("LunarLander-v2")->step(Action::discrete(0)), InvalidState);
}

TEST(LunarLanderTest, MalformedReplayEpisodesNameTheField) {
  const nlohmann::json doc = testing::load_gymnasium_reference("LunarLander-v2");
  const nlohmann::json good = doc.at("episodes")[0];
  auto env = make_env("LunarLander-v2");
  auto error_for = [&](const std::function<void(nlohmann::json&)>& spoil) {
    nlohmann::json ep = good;
    spoil(ep);
    try {
      env->reset_replay(ep);
    } catch (const IoError& e) {
      return std::string(e.what());
    }
    return std::string("(no IoError)");
  };
  auto expect_names = [](const std::string& msg, const std::string& field) {
    EXPECT_EQ(msg.rfind(field, 0), 0u) << msg;
  };
  expect_names(error_for([](auto& ep) { ep.erase("terrain_heights"); }), "terrain_heights");
  expect_names(error_for([](auto& ep) { ep["terrain_heights"].erase(0); }), "terrain_heights");
  expect_names(error_for([](auto& ep) { ep["terrain_heights"][3] = "x"; }), "terrain_heights[3]");
  expect_names(error_for([](auto& ep) { ep.erase("initial_force"); }), "initial_force");
  expect_names(error_for([](auto& ep) { ep["initial_force"] = 5; }), "initial_force");
  expect_names(error_for([](auto& ep) { ep.erase("dispersions"); }), "dispersions");
  expect_names(error_for([](auto& ep) { ep["dispersions"] = "none"; }), "dispersions");
  expect_names(error_for([](auto& ep) { ep["dispersions"][7] = {0.5}; }), "dispersions[7]");
  expect_names(error_for([](auto& ep) { ep["dispersions"][2][1] = 3.0; }), "dispersions[2][1]");
  expect_names(error_for([](auto& ep) { ep["seed"] = -4; }), "seed");
  EXPECT_THROW(env->reset_replay(nlohmann::json::array()), IoError);
  EXPECT_NO_THROW(env->reset_replay(good));
}

TEST(LunarLanderTest, ReplayRunsOnPastTheRecordedDrawsReproducibly) {
  const nlohmann::json doc = testing::load_gymnasium_reference("LunarLander-v2");
  nlohmann::json ep = doc.at("episodes")[1];
  ep["dispersions"] = nlohmann::json::array();  // every draw from rng(), reseeded from `seed`
  auto env = make_env("LunarLander-v2");
  auto run = [&] {
    std::vector<float> trace;
    env->reset_replay(ep);
    for (int t = 0; t < 50; ++t) {
      const StepResult r = env->step(Action::discrete(2));
      trace.insert(trace.end(), r.obs.data(), r.obs.data() + r.obs.size());
    }
    return trace;
  };
  const auto a = run();
  env->reset(12345);  // disturbs the RNG stream in between
  EXPECT_EQ(run(), a);
}

TEST(LunarLanderTest, HeuristicRejectsWrongObservationLength) {
  EXPECT_THROW(lunar_heuristic(Vec::Zero(7), false), ShapeError);
  Vec resting = Vec::Zero(8);
  EXPECT_EQ(lunar_heuristic(resting, false).index, 0);
  resting(3) = -1.0f;  // falling fast above the pad: main engine
  EXPECT_EQ(lunar_heuristic(resting, false).index, 2);
  const Action a = lunar_heuristic(resting, true);
  EXPECT_FLOAT_EQ(a.values(0), 1.f);
}

TEST(LunarLanderTest, SceneDrawsTheWorldAndTheFlames) {
  LunarLander env(false, {});
  env.reset(2);
  Scene s = env.scene();
  EXPECT_FLOAT_EQ(s.xmin, 0.f);
  EXPECT_FLOAT_EQ(s.xmax, 20.f);
  EXPECT_FLOAT_EQ(s.ymin, 0.f);
  EXPECT_NEAR(s.ymax, 13.3333, 1e-4);
  std::map<std::string, int> count;
  for (const Shape& sh : s.shapes) count[sh.label]++;
  EXPECT_EQ(count["sky"], 10);
  EXPECT_EQ(count["moon"], 1);
  EXPECT_EQ(count["pole"], 2);
  EXPECT_EQ(count["flag"], 2);
  EXPECT_EQ(count["hull"], 1);
  EXPECT_EQ(count["leg_left"], 1);
  EXPECT_EQ(count["leg_right"], 1);
  EXPECT_EQ(count["flame_main"] + count["flame_left"] + count["flame_right"], 0);
  for (const Shape& sh : s.shapes) {
    if (sh.label == "hull") {
      ASSERT_EQ(sh.points.size(), 6u);
      // The hull spans 34 px = 1.133 units around the lander, near the top centre.
      float xmin = 1e9f, xmax = -1e9f;
      for (const auto& p : sh.points) xmin = std::min(xmin, p[0]), xmax = std::max(xmax, p[0]);
      EXPECT_NEAR(xmax - xmin, 34.0 / 30, 0.01);
      EXPECT_NEAR((xmin + xmax) / 2, 10.0, 0.2);
    }
    if (sh.label == "flag") {
      EXPECT_NEAR(sh.points[0][1], 40.0 / 3 / 4 + 50.0 / 30, 1e-5);
    }
    if (sh.label == "moon") {
      EXPECT_NEAR(sh.points[5][1], env.terrain()[4], 1e-5);
    }
  }
  env.step(Action::discrete(2));
  s = env.scene();
  count.clear();
  for (const Shape& sh : s.shapes) count[sh.label]++;
  EXPECT_EQ(count["flame_main"], 1);
  env.step(Action::discrete(3));
  s = env.scene();
  count.clear();
  for (const Shape& sh : s.shapes) count[sh.label]++;
  EXPECT_EQ(count["flame_main"], 0);
  EXPECT_EQ(count["flame_left"], 1);
  const nlohmann::json j = s.to_json();
  EXPECT_EQ(j.at("shapes").size(), s.shapes.size());
}

}  // namespace
}  // namespace gairl
