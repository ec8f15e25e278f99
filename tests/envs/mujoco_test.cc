// InvertedDoublePendulum-v4, Hopper-v4 and HalfCheetah-v4 against the reference: compiled model
// facts, the recorded rollouts in tests/data/reference/mujoco/, the published numbers of
// environments.md sections 5.7, 6.9 and 7.8, determinism, options, scenes and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/core/rng.h"
#include "gairl/envs/mujoco/mujoco_env.h"
#include "gairl/envs/registry.h"

namespace gairl {
namespace {

using nlohmann::json;

// Each reference file is parsed once per test program (HalfCheetah's is 3 MB).
const json& reference(const std::string& id) {
  static std::map<std::string, json> cache;
  auto it = cache.find(id);
  if (it != cache.end()) return it->second;
  const std::string path = std::string(GAIRL_TEST_DATA_DIR) + "/reference/mujoco/" + id + ".json";
  std::ifstream in(path);
  if (!in) throw IoError("cannot open " + path);
  return cache.emplace(id, json::parse(in)).first->second;
}

std::unique_ptr<MujocoEnv> make_mujoco(const std::string& id,
                                       const json& options = json::object()) {
  std::unique_ptr<Env> env = make_env(id, options);
  auto* m = dynamic_cast<MujocoEnv*>(env.get());
  if (!m) throw Error(id + " is not a MujocoEnv");
  env.release();
  return std::unique_ptr<MujocoEnv>(m);
}

Action box_action(const json& a) {
  Vec v(static_cast<int>(a.size()));
  for (size_t i = 0; i < a.size(); ++i) v(static_cast<int>(i)) = a[i].get<float>();
  return Action::box(v);
}

double max_abs_diff(const VecD& ours, const json& ref) {
  EXPECT_EQ(static_cast<size_t>(ours.size()), ref.size());
  double m = 0;
  for (int i = 0; i < ours.size() && static_cast<size_t>(i) < ref.size(); ++i)
    m = std::max(m, std::abs(ours(i) - ref[i].get<double>()));
  return m;
}

// ---------------------------------------------------------------------------------------------
// Compiled model facts (environments.md 5.2, 6.2, 7.2; MuJoCo 2.2.2).

struct BodyFact {
  const char* name;
  double mass;
  std::vector<double> inertia;  // principal; empty where the reference gives none
};

struct ModelFacts {
  const char* id;
  int nq, nv, nu;
  double total_mass;
  std::vector<BodyFact> bodies;
  std::vector<double> qpos0;
};

const std::vector<ModelFacts>& model_facts() {
  static const std::vector<ModelFacts> facts = {
      {"InvertedDoublePendulum-v4",
       3,
       3,
       1,
       18.869453,
       {{"cart", 10.471976, {0.126711, 0.126711, 0.048171}},
        {"pole", 4.198739, {0.154971, 0.154971, 0.004174}},
        {"pole2", 4.198739, {0.154971, 0.154971, 0.004174}}},
       {0, 0, 0}},
      {"Hopper-v4",
       6,
       6,
       3,
       15.820013,
       {{"torso", 3.665191, {0.069246, 0.069246, 0.004451}},
        {"thigh", 4.057891, {0.093299, 0.093299, 0.004941}},
        {"leg", 2.781357, {0.072303, 0.072303, 0.002182}},
        {"foot", 5.315575, {0.103523, 0.103523, 0.009242}}},
       {0, 1.25, 0, 0, 0, 0}},
      {"HalfCheetah-v4",
       9,
       9,
       6,
       14.0,
       {{"torso", 6.250209, {0.897118, 0.885655, 0.017961}},
        {"bthigh", 1.543515, {}},
        {"bshin", 1.587448, {}},
        {"bfoot", 1.095397, {}},
        {"fthigh", 1.438075, {}},
        {"fshin", 1.200837, {}},
        {"ffoot", 0.884519, {}}},
       std::vector<double>(9, 0.0)},
  };
  return facts;
}

TEST(MujocoModel, CompiledFactsMatchTheReference) {
  // The reference prints six decimals, so 1e-6 covers its rounding (at most 5e-7).
  constexpr double kTol = 1e-6;
  for (const ModelFacts& f : model_facts()) {
    SCOPED_TRACE(f.id);
    auto env = make_mujoco(f.id);
    const mjModel* m = env->model();
    EXPECT_EQ(m->nq, f.nq);
    EXPECT_EQ(m->nv, f.nv);
    EXPECT_EQ(m->nu, f.nu);
    EXPECT_EQ(m->nbody, static_cast<int>(f.bodies.size()) + 1);  // + world
    double total = 0;
    for (int b = 0; b < m->nbody; ++b) total += m->body_mass[b];
    EXPECT_NEAR(total, f.total_mass, kTol);
    for (const BodyFact& b : f.bodies) {
      SCOPED_TRACE(b.name);
      const int id = mj_name2id(m, mjOBJ_BODY, b.name);
      ASSERT_GE(id, 0);
      EXPECT_NEAR(m->body_mass[id], b.mass, kTol);
      for (size_t k = 0; k < b.inertia.size(); ++k)
        EXPECT_NEAR(m->body_inertia[3 * id + k], b.inertia[k], kTol) << "inertia " << k;
    }
    for (int i = 0; i < m->nq; ++i) EXPECT_EQ(m->qpos0[i], f.qpos0[i]);
    for (int a = 0; a < m->nu; ++a) {
      EXPECT_TRUE(m->actuator_ctrllimited[a]);
      EXPECT_EQ(m->actuator_ctrlrange[2 * a], -1.0);
      EXPECT_EQ(m->actuator_ctrlrange[2 * a + 1], 1.0);
    }
  }
}

TEST(MujocoModel, TimingAndBodyDetails) {
  auto idp = make_mujoco("InvertedDoublePendulum-v4");
  EXPECT_EQ(idp->frame_skip(), 5);
  EXPECT_DOUBLE_EQ(idp->dt(), 0.05);
  EXPECT_EQ(idp->model()->opt.integrator, mjINT_RK4);
  EXPECT_EQ(idp->model()->opt.gravity[0], 1e-5);
  EXPECT_EQ(idp->model()->actuator_gear[0], 500);
  auto hopper = make_mujoco("Hopper-v4");
  EXPECT_EQ(hopper->frame_skip(), 4);
  EXPECT_DOUBLE_EQ(hopper->dt(), 0.008);
  EXPECT_EQ(hopper->model()->opt.integrator, mjINT_RK4);
  const mjModel* hm = hopper->model();
  const int foot = mj_name2id(hm, mjOBJ_BODY, "foot");
  EXPECT_NEAR(hm->body_ipos[3 * foot + 0], -0.065, 1e-12);
  EXPECT_NEAR(hm->body_ipos[3 * foot + 2], 0.1, 1e-12);
  EXPECT_NEAR(hm->geom_friction[3 * mj_name2id(hm, mjOBJ_GEOM, "foot_geom")], 2.0, 0);
  auto cheetah = make_mujoco("HalfCheetah-v4");
  EXPECT_EQ(cheetah->frame_skip(), 5);
  EXPECT_DOUBLE_EQ(cheetah->dt(), 0.05);
  EXPECT_EQ(cheetah->model()->opt.integrator, mjINT_EULER);
  const mjModel* cm = cheetah->model();
  const int torso = mj_name2id(cm, mjOBJ_BODY, "torso");
  EXPECT_NEAR(cm->body_ipos[3 * torso + 0], 0.15239, 1e-6);
  EXPECT_NEAR(cm->body_ipos[3 * torso + 2], 0.025398, 1e-6);
  const double gears[] = {120, 90, 60, 120, 60, 30};
  for (int a = 0; a < 6; ++a) EXPECT_EQ(cm->actuator_gear[6 * a], gears[a]);
}

TEST(MujocoModel, SpacesAndRegistry) {
  struct Row {
    const char* id;
    int obs, act;
    double threshold;
  };
  for (const Row& r : {Row{"InvertedDoublePendulum-v4", 11, 1, 9100}, Row{"Hopper-v4", 11, 3, 3800},
                       Row{"HalfCheetah-v4", 17, 6, 4800}}) {
    SCOPED_TRACE(r.id);
    auto env = make_env(r.id);
    EXPECT_EQ(env->spec().max_episode_steps, 1000);
    EXPECT_EQ(env->spec().reward_threshold, r.threshold);
    EXPECT_EQ(env->observation_space().dim(), r.obs);
    EXPECT_TRUE(std::isinf(env->observation_space().low()(0)));
    EXPECT_EQ(env->action_space(), Space::box(r.act, -1.f, 1.f));
  }
  EXPECT_EQ(make_env("Hopper-v4", {{"exclude_current_positions_from_observation", false}})
                ->observation_space()
                .dim(),
            12);
  EXPECT_EQ(make_env("HalfCheetah-v4", {{"exclude_current_positions_from_observation", false}})
                ->observation_space()
                .dim(),
            18);
}

// ---------------------------------------------------------------------------------------------
// The recorded rollouts, step by step.

struct Agreement {
  double obs100 = 0, reward100 = 0;    // max abs diff over the first 100 steps (and reset_obs)
  double obs_all = 0, reward_all = 0;  // over whole episodes
  double return_rel = 0;               // max |return − recorded| / |recorded|
};

Agreement replay_all(const std::string& id) {
  const json& doc = reference(id);
  EXPECT_EQ(doc["frame_skip"].get<int>(), make_mujoco(id)->frame_skip());
  Agreement a;
  auto env = make_mujoco(id);
  const auto& episodes = doc["episodes"];
  EXPECT_EQ(episodes.size(), 6u);
  for (size_t e = 0; e < episodes.size(); ++e) {
    SCOPED_TRACE(id + " episode " + std::to_string(e));
    const json& ep = episodes[e];
    Vec first = env->reset_replay(ep);
    a.obs100 = std::max(a.obs100, max_abs_diff(env->observation_f64(), ep["reset_obs"]));
    EXPECT_EQ(first, env->observation_f64().cast<float>());
    const size_t n = ep["actions"].size();
    double ret = 0;
    size_t k = 0;
    for (; k < n; ++k) {
      StepResult r = env->step(box_action(ep["actions"][k]));
      const double dobs = max_abs_diff(env->observation_f64(), ep["obs"][k]);
      const double drew = std::abs(r.reward - ep["rewards"][k].get<double>());
      EXPECT_EQ(r.obs, env->observation_f64().cast<float>());
      if (k < 100) {
        a.obs100 = std::max(a.obs100, dobs);
        a.reward100 = std::max(a.reward100, drew);
        EXPECT_EQ(r.terminated, ep["terminated"][k].get<bool>()) << "step " << k;
        EXPECT_EQ(r.truncated, ep["truncated"][k].get<bool>()) << "step " << k;
      }
      a.obs_all = std::max(a.obs_all, dobs);
      a.reward_all = std::max(a.reward_all, drew);
      ret += r.reward;
      if (r.terminated || r.truncated) break;
    }
    EXPECT_EQ(k + 1, n) << "episode length";
    EXPECT_EQ(ep["length"].get<size_t>(), n);
    const double ref = ep["episode_return"].get<double>();
    a.return_rel = std::max(a.return_rel, std::abs(ret - ref) / std::abs(ref));
  }
  std::printf(
      "[%s] max |obs diff| first 100 steps %.3g, whole episodes %.3g; max |reward diff| "
      "first 100 %.3g, whole %.3g; max relative return diff %.3g\n",
      id.c_str(), a.obs100, a.obs_all, a.reward100, a.reward_all, a.return_rel);
  return a;
}

void expect_agreement(const Agreement& a) {
  EXPECT_LE(a.obs100, 1e-6);
  EXPECT_LE(a.reward100, 1e-6);
  EXPECT_LE(a.return_rel, 0.005);
}

TEST(MujocoReplay, InvertedDoublePendulumReproducesTheReference) {
  expect_agreement(replay_all("InvertedDoublePendulum-v4"));
}
TEST(MujocoReplay, HopperReproducesTheReference) { expect_agreement(replay_all("Hopper-v4")); }
TEST(MujocoReplay, HalfCheetahReproducesTheReference) {
  expect_agreement(replay_all("HalfCheetah-v4"));
}

// ---------------------------------------------------------------------------------------------
// Published single-run numbers (environments.md 5.7, 6.9, 7.8): reset without noise, actions
// u_i(t) = 0.5 sin(0.1 t + i) from t = 0. Those runs fed double-precision controls; our Env takes
// float32 actions (Gymnasium's action dtype), which moves the published values by up to 2e-9. So
// the model with Gymnasium's call order and double controls must give the published digits
// (within half a unit of the last printed place), and the environment itself must agree to 5e-9.

constexpr double kFloatActionTol = 5e-9;

double sine(double t, int i) { return 0.5 * std::sin(0.1 * t + i); }

Action sine_action(int nu, double t) {
  Vec v(nu);
  for (int i = 0; i < nu; ++i) v(i) = static_cast<float>(sine(t, i));
  return Action::box(v);
}

// The published schedule with double controls straight on MuJoCo: mj_resetData, mj_forward, then
// per step ctrl, frame_skip × mj_step, mj_rnePostConstraint; `after_step(t, d)` sees each state.
template <typename F>
void raw_sine_run(const MujocoEnv& env, int steps, F after_step) {
  const mjModel* m = env.model();
  MjDataPtr d(mj_makeData(m));
  mj_resetData(m, d.get());
  mj_forward(m, d.get());
  for (int t = 0; t < steps; ++t) {
    for (int i = 0; i < m->nu; ++i) d->ctrl[i] = sine(t, i);
    for (int k = 0; k < env.frame_skip(); ++k) mj_step(m, d.get());
    mj_rnePostConstraint(m, d.get());
    after_step(t, d.get());
  }
}

TEST(MujocoPublished, InvertedDoublePendulumSection57) {
  auto env = make_mujoco("InvertedDoublePendulum-v4", {{"reset_noise_scale", 0.0}});
  const int tip = mj_name2id(env->model(), mjOBJ_SITE, "tip");
  const double q2[] = {0.002646855, -0.005452052, 0.006924277};
  raw_sine_run(*env, 2, [&](int t, const mjData* d) {
    if (t != 1) return;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(d->qpos[i], q2[i], 5e-10) << i;
    EXPECT_NEAR(d->site_xpos[3 * tip + 2], 1.199990430, 5e-10);
  });

  env->reset(0);
  int terminated_at = 0;
  for (int t = 0; t < 1000 && !terminated_at; ++t) {
    StepResult r = env->step(sine_action(1, t));
    if (t == 0) {
      EXPECT_NEAR(r.reward, 9.360000000, kFloatActionTol);
      for (int i = 0; i < 3; ++i) EXPECT_EQ(env->data()->qfrc_constraint[i], 0.0);
    }
    if (t == 1) {
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(env->data()->qpos[i], q2[i], kFloatActionTol) << i;
      EXPECT_NEAR(env->data()->site_xpos[3 * tip + 2], 1.199990430, kFloatActionTol);
    }
    if (r.terminated) terminated_at = t + 1;
  }
  EXPECT_EQ(terminated_at, 9);
}

TEST(MujocoPublished, HopperSection69) {
  auto env = make_mujoco("Hopper-v4", {{"reset_noise_scale", 0.0}});
  const double q1[] = {9.5773e-05, 1.249626175, 2.38797e-04, -8.6464e-05, 4.8892e-04, 2.578161e-03};
  const double printed[] = {5e-10, 5e-10, 5e-10, 5e-10, 5e-9, 5e-10};  // half the last place
  raw_sine_run(*env, 1, [&](int, const mjData* d) {
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(d->qpos[i], q1[i], printed[i]) << i;
    // reward = x velocity + healthy reward 1 − 1e-3 Σ u² (the first step starts at x = 0).
    double cost = 0;
    for (int i = 0; i < 3; ++i) cost += sine(0, i) * sine(0, i);
    EXPECT_NEAR(d->qpos[0] / 0.008 + 1.0 - 1e-3 * cost, 1.011587923, 5e-10);
  });

  env->reset(0);
  int terminated_at = 0;
  for (int t = 0; t < 1000 && !terminated_at; ++t) {
    StepResult r = env->step(sine_action(3, t));
    if (t == 0) {
      EXPECT_NEAR(r.reward, 1.011587923, kFloatActionTol);
      for (int i = 0; i < 6; ++i)
        EXPECT_NEAR(env->data()->qpos[i], q1[i], std::max(printed[i], kFloatActionTol)) << i;
    }
    if (r.terminated) terminated_at = t + 1;
  }
  EXPECT_EQ(terminated_at, 42);
}

TEST(MujocoPublished, HalfCheetahSection78) {
  auto env = make_mujoco("HalfCheetah-v4", {{"reset_noise_scale", 0.0}});
  raw_sine_run(*env, 1000, [&](int t, const mjData* d) {
    if (t == 0) {
      double cost = 0;
      for (int i = 0; i < 6; ++i) cost += sine(0, i) * sine(0, i);
      EXPECT_NEAR(d->qpos[0] / 0.05 - 0.1 * cost, -0.053442503, 5e-10);
    }
    if (t == 999) {
      EXPECT_NEAR(d->qpos[0], -1.209747585, 5e-10);
    }
  });

  env->reset(0);
  int steps = 0;
  for (int t = 0;; ++t) {
    StepResult r = env->step(sine_action(6, t));
    ++steps;
    if (t == 0) {
      EXPECT_NEAR(r.reward, -0.053442503, kFloatActionTol);
    }
    EXPECT_FALSE(r.terminated);
    if (r.truncated) break;
  }
  EXPECT_EQ(steps, 1000);
  EXPECT_NEAR(env->data()->qpos[0], -1.209747585, kFloatActionTol);
}

}  // namespace
}  // namespace gairl
