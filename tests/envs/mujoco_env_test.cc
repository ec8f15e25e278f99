// Behaviour of the MuJoCo tasks beyond the reference rollouts: determinism, reset noise, MuJoCo's
// control clamping, options, replay start states, scenes and every kind of bad input.
#include "gairl/envs/mujoco/mujoco_env.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "gairl/core/error.h"
#include "gairl/core/rng.h"
#include "gairl/envs/registry.h"

namespace gairl {
namespace {

using nlohmann::json;

const char* const kMujocoIds[] = {"InvertedDoublePendulum-v4", "Hopper-v4", "HalfCheetah-v4"};

std::unique_ptr<MujocoEnv> make_mj_env(const std::string& id,
                                       const json& options = json::object()) {
  std::unique_ptr<Env> env = make_env(id, options);
  auto* m = dynamic_cast<MujocoEnv*>(env.get());
  if (!m) throw Error(id + " is not a MujocoEnv");
  env.release();
  return std::unique_ptr<MujocoEnv>(m);
}

Action random_action(Rng& rng, int n) {
  Vec v(n);
  for (int i = 0; i < n; ++i) v(i) = static_cast<float>(rng.uniform(-1, 1));
  return Action::box(v);
}

Action mj_box(std::initializer_list<float> values) {
  Vec v(static_cast<int>(values.size()));
  int i = 0;
  for (float x : values) v(i++) = x;
  return Action::box(v);
}

// A start state for replay: qpos0 and zero velocity, with the given overrides.
json start_state(const MujocoEnv& env) {
  json q = json::array(), v = json::array();
  for (int i = 0; i < env.model()->nq; ++i) q.push_back(env.model()->qpos0[i]);
  for (int i = 0; i < env.model()->nv; ++i) v.push_back(0.0);
  return {{"initial_qpos", q}, {"initial_qvel", v}};
}

template <typename E>
void expect_error_mentioning(const std::function<void()>& f,
                             std::initializer_list<const char*> parts) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const E& e) {
    for (const char* p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos)
          << "'" << p << "' not in: " << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

TEST(MujocoEnv, SameSeedGivesIdenticalTrajectories) {
  for (const char* id : kMujocoIds) {
    SCOPED_TRACE(id);
    auto a = make_env(id), b = make_env(id);
    Rng ra(11), rb(11);
    Vec oa = a->reset(7), ob = b->reset(7);
    EXPECT_EQ(oa, ob);
    EXPECT_NE(oa, make_env(id)->reset(8));
    const int n = a->action_space().dim();
    for (int t = 0; t < 300; ++t) {
      StepResult sa = a->step(random_action(ra, n)), sb = b->step(random_action(rb, n));
      ASSERT_EQ(sa.obs, sb.obs) << "step " << t;
      ASSERT_EQ(sa.reward, sb.reward);
      ASSERT_EQ(sa.terminated, sb.terminated);
      ASSERT_EQ(sa.truncated, sb.truncated);
      if (sa.terminated || sa.truncated) {
        ASSERT_EQ(a->reset(), b->reset());
      }
    }
  }
}

TEST(MujocoEnv, ResetNoiseHasGymnasiumsDistribution) {
  // Hopper: uniform ±5e-3 on qpos and qvel; IDP and HalfCheetah: uniform ±0.1 on qpos and
  // 0.1·N(0, 1) on qvel.
  struct Row {
    const char* id;
    double qpos_half_width, qvel_std;
    bool qvel_uniform;
  };
  for (const Row& r : {Row{"InvertedDoublePendulum-v4", 0.1, 0.1, false},
                       Row{"Hopper-v4", 5e-3, 5e-3 / std::sqrt(3.0), true},
                       Row{"HalfCheetah-v4", 0.1, 0.1, false}}) {
    SCOPED_TRACE(r.id);
    auto env = make_mj_env(r.id);
    const mjModel* m = env->model();
    double sum2 = 0, max_abs_v = 0;
    int count = 0;
    for (int k = 0; k < 400; ++k) {
      env->reset(static_cast<uint64_t>(k));
      for (int i = 0; i < m->nq; ++i) {
        EXPECT_LE(std::abs(env->data()->qpos[i] - m->qpos0[i]), r.qpos_half_width);
      }
      for (int i = 0; i < m->nv; ++i) {
        sum2 += env->data()->qvel[i] * env->data()->qvel[i];
        max_abs_v = std::max(max_abs_v, std::abs(env->data()->qvel[i]));
        ++count;
      }
    }
    EXPECT_NEAR(std::sqrt(sum2 / count), r.qvel_std, 0.08 * r.qvel_std);
    if (r.qvel_uniform) {
      EXPECT_LE(max_abs_v, 5e-3);
    } else {
      EXPECT_GT(max_abs_v, 2 * r.qvel_std);  // a normal has tails
    }
  }
  auto quiet = make_mj_env("Hopper-v4", {{"reset_noise_scale", 0.0}});
  quiet->reset(3);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(quiet->data()->qpos[i], quiet->model()->qpos0[i]);
}

TEST(MujocoEnv, OutOfBoundsActionsAreClampedByMujocoButCostedRaw) {
  auto a = make_mj_env("Hopper-v4"), b = make_mj_env("Hopper-v4");
  a->reset_replay(start_state(*a));
  b->reset_replay(start_state(*b));
  StepResult ra = a->step(mj_box({3.0f, -2.0f, 0.5f}));
  StepResult rb = b->step(mj_box({1.0f, -1.0f, 0.5f}));
  EXPECT_EQ(a->observation_f64(), b->observation_f64());  // same physics: ctrlrange clamps
  EXPECT_EQ(a->data()->ctrl[0], 3.0);                     // ctrl keeps the raw action
  EXPECT_NEAR(rb.reward - ra.reward, 1e-3 * (9 + 4 - 1 - 1), 1e-12);
}

TEST(MujocoEnv, HopperOptionsFollowV4) {
  const json strict = {{"healthy_z_range", {1.3, "inf"}}};  // unhealthy at the start (z = 1.25)
  auto a = make_mj_env("Hopper-v4", strict);
  auto b = make_mj_env("Hopper-v4",
                       {{"healthy_z_range", {1.3, "inf"}}, {"terminate_when_unhealthy", false}});
  a->reset_replay(start_state(*a));
  b->reset_replay(start_state(*b));
  StepResult ra = a->step(mj_box({0, 0, 0})), rb = b->step(mj_box({0, 0, 0}));
  EXPECT_TRUE(ra.terminated);
  EXPECT_FALSE(rb.terminated);
  // v4 pays the healthy reward on the terminating step, and never without termination when
  // unhealthy.
  EXPECT_NEAR(ra.reward - rb.reward, 1.0, 1e-12);

  auto plain = make_mj_env(
      "Hopper-v4",
      {{"forward_reward_weight", 0.0}, {"ctrl_cost_weight", 0.0}, {"healthy_reward", 2.5}});
  plain->reset(1);
  EXPECT_EQ(plain->step(mj_box({0.3f, -0.2f, 0.9f})).reward, 2.5);

  auto full = make_mj_env("Hopper-v4", {{"exclude_current_positions_from_observation", false}});
  auto dflt = make_mj_env("Hopper-v4");
  json s = start_state(*full);
  s["initial_qpos"][0] = 0.75;
  Vec of = full->reset_replay(s), od = dflt->reset_replay(s);
  ASSERT_EQ(of.size(), 12);
  EXPECT_FLOAT_EQ(of(0), 0.75f);
  EXPECT_EQ(Vec(of.tail(11)), od);
}

TEST(MujocoEnv, HalfCheetahOptions) {
  auto env =
      make_mj_env("HalfCheetah-v4", {{"forward_reward_weight", 0.0}, {"ctrl_cost_weight", 1.0}});
  env->reset(2);
  EXPECT_NEAR(env->step(mj_box({1, 0.5f, 0, 0, 0, -2})).reward, -(1 + 0.25 + 4), 1e-12);
  auto full =
      make_mj_env("HalfCheetah-v4", {{"exclude_current_positions_from_observation", false}});
  json s = start_state(*full);
  s["initial_qpos"][0] = -1.5;
  EXPECT_FLOAT_EQ(full->reset_replay(s)(0), -1.5f);
}

TEST(MujocoEnv, VelocityClippingAndHealthUseTheRightVelocities) {
  // IDP and Hopper clip observed velocities to ±10; HalfCheetah does not clip; Hopper's health
  // check uses the unclipped velocity.
  auto idp = make_mj_env("InvertedDoublePendulum-v4");
  json s = start_state(*idp);
  s["initial_qvel"] = {50.0, -30.0, 0.0};
  Vec o = idp->reset_replay(s);
  EXPECT_EQ(o(5), 10.0f);
  EXPECT_EQ(o(6), -10.0f);

  auto hopper = make_mj_env("Hopper-v4");
  s = start_state(*hopper);
  s["initial_qvel"][0] = 500.0;  // rootx: no damping, stays far above 100
  hopper->reset_replay(s);
  StepResult r = hopper->step(mj_box({0, 0, 0}));
  EXPECT_EQ(r.obs(5), 10.0f);
  EXPECT_TRUE(r.terminated);

  auto cheetah = make_mj_env("HalfCheetah-v4");
  s = start_state(*cheetah);
  s["initial_qvel"][0] = 50.0;
  EXPECT_EQ(cheetah->reset_replay(s)(8), 50.0f);
}

TEST(MujocoEnv, TimeLimitTruncatesAtOneThousandSteps) {
  auto env = make_env("HalfCheetah-v4");
  env->reset(0);
  Rng rng(1);
  StepResult r;
  for (int t = 0; t < 1000; ++t) {
    ASSERT_FALSE(r.truncated);
    r = env->step(random_action(rng, 6));
  }
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
  EXPECT_THROW(env->step(random_action(rng, 6)), InvalidState);
}

TEST(MujocoEnv, BadActionsAreTypedErrors) {
  for (const char* id : kMujocoIds) {
    SCOPED_TRACE(id);
    auto env = make_env(id);
    const int n = env->action_space().dim();
    EXPECT_THROW(env->step(Action::box(Vec::Zero(n))), InvalidState);  // before reset
    env->reset(0);
    expect_error_mentioning<InvalidAction>([&] { env->step(Action::box(Vec::Zero(n + 1))); },
                                           {id, std::to_string(n).c_str()});
    Vec v = Vec::Zero(n);
    v(n - 1) = std::numeric_limits<float>::quiet_NaN();
    expect_error_mentioning<InvalidAction>([&] { env->step(Action::box(v)); }, {"NaN"});
    v(n - 1) = -std::numeric_limits<float>::infinity();
    expect_error_mentioning<InvalidAction>([&] { env->step(Action::box(v)); }, {"inf"});
    EXPECT_THROW(env->step(Action::discrete(0)), InvalidAction);
    EXPECT_EQ(env->elapsed_steps(), 0);  // rejected actions do not step
    EXPECT_NO_THROW(env->step(Action::box(Vec::Zero(n))));
  }
}

TEST(MujocoEnv, StepAfterTerminationNeedsReset) {
  auto env = make_mj_env("Hopper-v4", {{"healthy_z_range", {1.3, "inf"}}});
  env->reset(0);
  ASSERT_TRUE(env->step(mj_box({0, 0, 0})).terminated);
  expect_error_mentioning<InvalidState>([&] { env->step(mj_box({0, 0, 0})); }, {"reset"});
  env->reset();
  EXPECT_NO_THROW(env->step(mj_box({0, 0, 0})));
}

TEST(MujocoEnv, BadOptionsNameTheKey) {
  expect_error_mentioning<ConfigError>(
      [] {
        make_env("Hopper-v4", {{"healthy_rewrd", 1.0}});
      },
      {"Hopper-v4", "healthy_rewrd", "healthy_reward"});
  expect_error_mentioning<ConfigError>(
      [] {
        make_env("InvertedDoublePendulum-v4", {{"frame_skip", 2}});
      },
      {"frame_skip"});
  expect_error_mentioning<ConfigError>(
      [] {
        make_env("HalfCheetah-v4", {{"ctrl_cost_weight", "high"}});
      },
      {"ctrl_cost_weight"});
  expect_error_mentioning<ConfigError>(
      [] {
        make_env("Hopper-v4", {{"terminate_when_unhealthy", 1}});
      },
      {"terminate_when_unhealthy"});
  for (const json& bad : {json{0.2, -0.2}, json{0.1}, json{"low", 1.0}, json(3.0)})
    expect_error_mentioning<ConfigError>(
        [&] {
          make_env("Hopper-v4", {{"healthy_angle_range", bad}});
        },
        {"healthy_angle_range"});
  expect_error_mentioning<ConfigError>(
      [] {
        make_env("Hopper-v4", {{"reset_noise_scale", -1.0}});
      },
      {"reset_noise_scale"});
}

TEST(MujocoEnv, BadReplayStartStatesNameTheField) {
  auto env = make_mj_env("Hopper-v4");
  json s = start_state(*env);
  json missing = s;
  missing.erase("initial_qpos");
  expect_error_mentioning<IoError>([&] { env->reset_replay(missing); }, {"initial_qpos", "6"});
  json shorter = s;
  shorter["initial_qvel"].erase(5);
  expect_error_mentioning<IoError>([&] { env->reset_replay(shorter); }, {"initial_qvel", "6"});
  json text = s;
  text["initial_qvel"][2] = "fast";
  expect_error_mentioning<IoError>([&] { env->reset_replay(text); }, {"initial_qvel[2]"});
  EXPECT_THROW(env->step(mj_box({0, 0, 0})), InvalidState);  // no episode was started
}

// ---------------------------------------------------------------------------------------------
// Scenes: capsule end points in the x–z plane, floor line, view box.

const Shape* find_shape(const Scene& s, const std::string& label) {
  for (const Shape& sh : s.shapes)
    if (sh.label == label) return &sh;
  return nullptr;
}

// The capsule's end points, in either order, within `tol`.
void expect_capsule(const Scene& s, const std::string& label, std::array<float, 2> p,
                    std::array<float, 2> q, float radius, float tol) {
  SCOPED_TRACE(label);
  const Shape* sh = find_shape(s, label);
  ASSERT_NE(sh, nullptr);
  ASSERT_EQ(sh->kind, Shape::Kind::kCapsule);
  EXPECT_FLOAT_EQ(sh->radius, radius);
  auto near = [&](std::array<float, 2> a, std::array<float, 2> b) {
    return std::abs(a[0] - b[0]) <= tol && std::abs(a[1] - b[1]) <= tol;
  };
  const auto& e = sh->points;
  EXPECT_TRUE((near(e[0], p) && near(e[1], q)) || (near(e[0], q) && near(e[1], p)))
      << "(" << e[0][0] << ", " << e[0][1] << ")–(" << e[1][0] << ", " << e[1][1] << ")";
}

TEST(MujocoScene, InvertedDoublePendulumUprightPose) {
  auto env = make_mj_env("InvertedDoublePendulum-v4");
  env->reset_replay(start_state(*env));
  const Scene s = env->scene();
  expect_capsule(s, "rail", {-1, 0}, {1, 0}, 0.02f, 1e-4f);
  expect_capsule(s, "cart", {-0.1f, 0}, {0.1f, 0}, 0.1f, 1e-4f);
  expect_capsule(s, "cpole", {0, 0}, {0, 0.6f}, 0.045f, 1e-6f);
  expect_capsule(s, "cpole2", {0, 0.6f}, {0, 1.2f}, 0.045f, 1e-6f);
  const Shape* floor = find_shape(s, "floor");
  ASSERT_NE(floor, nullptr);
  EXPECT_EQ(floor->kind, Shape::Kind::kLine);
  EXPECT_FLOAT_EQ(floor->points[0][1], -3.0f);
  EXPECT_LT(s.ymin, -3.0f);
  EXPECT_GT(s.ymax, 1.2f);

  // A tilted first pole: its end is at (x + 0.6 sin q1, 0.6 cos q1).
  json tilted = start_state(*env);
  tilted["initial_qpos"] = {0.5, 0.3, 0.0};
  env->reset_replay(tilted);
  expect_capsule(env->scene(), "cpole", {0.5f, 0},
                 {0.5f + 0.6f * std::sin(0.3f), 0.6f * std::cos(0.3f)}, 0.045f, 1e-6f);
}

TEST(MujocoScene, HalfCheetahInitialCapsules) {
  auto env = make_mj_env("HalfCheetah-v4");
  env->reset_replay(start_state(*env));
  const Scene s = env->scene();
  // environments.md 7.7 (four decimals).
  expect_capsule(s, "torso", {-0.5f, 0.7f}, {0.5f, 0.7f}, 0.046f, 1e-4f);
  expect_capsule(s, "head", {0.4854f, 0.7033f}, {0.7146f, 0.8967f}, 0.046f, 1e-4f);
  expect_capsule(s, "bthigh", {-0.4887f, 0.6847f}, {-0.3113f, 0.4553f}, 0.046f, 1e-4f);
  expect_capsule(s, "bshin", {-0.3455f, 0.4465f}, {-0.6145f, 0.3135f}, 0.046f, 1e-4f);
  expect_capsule(s, "bfoot", {-0.5649f, 0.1224f}, {-0.6151f, 0.3036f}, 0.046f, 1e-4f);
  expect_capsule(s, "fthigh", {0.3639f, 0.4646f}, {0.4961f, 0.6954f}, 0.046f, 1e-4f);
  expect_capsule(s, "fshin", {0.4849f, 0.2825f}, {0.3651f, 0.4575f}, 0.046f, 1e-4f);
  expect_capsule(s, "ffoot", {0.5745f, 0.1522f}, {0.4955f, 0.2678f}, 0.046f, 1e-4f);
  const Shape* bshin = find_shape(s, "bshin");
  EXPECT_FLOAT_EQ(bshin->fill.r, 0.9f);  // shins and feet are pinker than the thighs
  EXPECT_FLOAT_EQ(find_shape(s, "bthigh")->fill.r, 0.8f);
}

TEST(MujocoScene, HopperPoseAndViewFollowTheTorso) {
  auto env = make_mj_env("Hopper-v4");
  json s = start_state(*env);
  s["initial_qpos"][0] = 5.0;
  env->reset_replay(s);
  const Scene sc = env->scene();
  expect_capsule(sc, "torso_geom", {5, 1.05f}, {5, 1.45f}, 0.05f, 1e-5f);
  expect_capsule(sc, "thigh_geom", {5, 0.6f}, {5, 1.05f}, 0.05f, 1e-5f);
  expect_capsule(sc, "leg_geom", {5, 0.1f}, {5, 0.6f}, 0.04f, 1e-5f);
  expect_capsule(sc, "foot_geom", {4.87f, 0.1f}, {5.26f, 0.1f}, 0.06f, 1e-5f);
  EXPECT_FLOAT_EQ((sc.xmin + sc.xmax) / 2, 5.0f);
  EXPECT_LT(sc.ymin, 0.0f);
  EXPECT_GT(sc.ymax, 1.45f);
  const Shape* floor = find_shape(sc, "floor");
  ASSERT_NE(floor, nullptr);
  EXPECT_FLOAT_EQ(floor->points[0][0], sc.xmin);
  EXPECT_FLOAT_EQ(floor->points[1][0], sc.xmax);
  EXPECT_FLOAT_EQ(floor->points[0][1], 0.0f);
  EXPECT_EQ(env->scene().to_json()["shapes"].size(), 5u);
}

}  // namespace
}  // namespace gairl
