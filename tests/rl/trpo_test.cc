// TRPO: GAE against a hand computation, conjugate gradient on a known SPD system, the analytic
// Fisher-vector product against a finite-difference Hessian-vector product of the mean KL (both
// distributions), the line search's KL bound, updates that respect it on real batches,
// determinism, misuse, and learning CartPole-v1 on the true reward (*Learns*).
#include "gairl/rl/trpo.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <span>

#include "gairl/core/error.h"
#include "gairl/envs/registry.h"
#include "gairl/nn/losses.h"

namespace gairl {
namespace {

// Box(1) actions: move a point towards a target; reward −|x − target|; 40-step episodes.
class TargetEnv final : public Env {
 public:
  TargetEnv() : Env({"Target-v0", 40, 0}, Space::box(2, -5.f, 5.f), Space::box(1, -1.f, 1.f)) {}
  Scene scene() const override { return Scene(); }

 protected:
  Vec reset_impl() override {
    x_ = static_cast<float>(rng().uniform(-1, 1));
    t_ = static_cast<float>(rng().uniform(-1, 1));
    return obs();
  }
  StepResult step_impl(const Action& a) override {
    x_ += 0.1f * std::clamp(a.values(0), -1.f, 1.f);
    StepResult r;
    r.obs = obs();
    r.reward = -std::abs(x_ - t_);
    return r;
  }

 private:
  Vec obs() const {
    Vec o(2);
    o << x_, t_;
    return o;
  }
  float x_ = 0, t_ = 0;
};

TEST(Gae, MatchesHandComputation) {
  // Steps 0,1 form an episode that terminates; 2,3 an episode truncated at 3 (bootstraps).
  Vec r(4), v(4), nv(4);
  r << 1, 2, 3, 4;
  v << 0.5, 0.25, 1, 2;
  nv << 0.25, 9, 2, 3;  // nv[1] belongs to a terminal step: must be ignored
  std::vector<uint8_t> term{0, 1, 0, 0}, trunc{0, 0, 0, 1};
  const double g = 0.9, l = 0.8;
  Vec adv, ret;
  compute_gae(r, v, nv, term, trunc, g, l, adv, ret);
  const double d1 = 2 - 0.25;
  const double d0 = 1 + g * 0.25 - 0.5;
  const double d3 = 4 + g * 3 - 2;
  const double d2 = 3 + g * 2 - 1;
  EXPECT_NEAR(adv[1], d1, 1e-6);
  EXPECT_NEAR(adv[0], d0 + g * l * d1, 1e-6);
  EXPECT_NEAR(adv[3], d3, 1e-6);
  EXPECT_NEAR(adv[2], d2 + g * l * d3, 1e-6);
  for (int t = 0; t < 4; ++t) EXPECT_NEAR(ret[t], adv[t] + v[t], 1e-6);
  std::vector<uint8_t> short_flags{0};
  EXPECT_THROW(compute_gae(r, v, nv, short_flags, trunc, g, l, adv, ret), ShapeError);
}

TEST(ConjugateGradient, SolvesKnownSpdSystem) {
  Rng rng(3);
  const int n = 6;
  Eigen::MatrixXf M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = static_cast<float>(rng.normal());
  const Eigen::MatrixXf A = M.transpose() * M + Eigen::MatrixXf::Identity(n, n);
  Vec x_true(n);
  for (int i = 0; i < n; ++i) x_true[i] = static_cast<float>(rng.normal());
  const Vec b = A * x_true;
  int calls = 0;
  auto Av = [&](const Vec& v, Vec& out) {
    ++calls;
    out = A * v;
  };
  // In exact arithmetic CG converges in n steps; allow a few more for float rounding.
  const Vec x = conjugate_gradient(Av, b, 2 * n, 1e-12);
  EXPECT_LT((x - x_true).norm() / x_true.norm(), 1e-3);
  EXPECT_LE(calls, 2 * n);
  // Fewer iterations than n give a worse, but still improving, answer.
  const Vec x2 = conjugate_gradient(Av, b, 2, 0);
  EXPECT_GT((x2 - x_true).norm(), (x - x_true).norm());
  EXPECT_LT((A * x2 - b).norm(), b.norm());
}

// The policy's parameters spread out so that outputs (and the Fisher) are far from trivial.
StochasticPolicy small_policy(const Space& act, uint64_t seed) {
  Rng rng(seed);
  StochasticPolicyConfig c;
  c.hidden = {5, 4};
  c.normalize_obs = false;
  StochasticPolicy pi(Space::box(3, -10, 10), act, c, rng);
  Vec p;
  pi.get_params(p);
  for (Eigen::Index i = 0; i < p.size(); ++i) p[i] = static_cast<float>(0.7 * rng.normal());
  pi.set_params(p);
  return pi;
}

// ∇_θ mean KL(π_old ‖ π_θ) in double precision, from the losses' KL gradients.
VecD kl_gradient(const StochasticPolicy& pi, const MatD& X, const MatD& old_out, const MatD& old_ls,
                 const VecD& theta) {
  MlpD net = pi.net().cast<double>();
  const Eigen::Index P = net.num_params();
  net.set_params(theta.head(P));
  MlpCacheD cache;
  const MatD out = net.forward_batch(X, cache);
  const Eigen::Index N = X.cols();
  const RowVecD dkl = RowVecD::Constant(N, 1.0 / N);
  VecD g(theta.size());
  MatD dout;
  if (pi.discrete()) {
    categorical_kl_backward(old_out, out, dkl, dout);
  } else {
    const MatD ls = theta.tail(old_ls.rows());
    MatD dls;
    gaussian_kl_backward(old_out, old_ls, out, ls, dkl, &dout, &dls);
    g.tail(old_ls.rows()) = dls.col(0);
  }
  net.backward_into(cache, dout, g.head(P), GradMode::kOverwrite);
  return g;
}

void expect_fvp_matches_hessian(const Space& act) {
  StochasticPolicy pi = small_policy(act, 11);
  Rng rng(5);
  const int N = 9;
  Mat X(3, N);
  for (Eigen::Index i = 0; i < X.size(); ++i) X(i) = static_cast<float>(rng.normal());
  MlpCache cache;
  const Mat out = pi.net().forward_batch(X, cache);
  Vec v(pi.num_params());
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = static_cast<float>(rng.normal());
  Vec fv;
  fisher_vector_product(pi, cache, v, 0.0, fv);
  Vec fv_damped;
  fisher_vector_product(pi, cache, v, 0.25, fv_damped);
  EXPECT_LT((fv_damped - fv - 0.25f * v).norm(), 1e-5 * fv_damped.norm());

  Vec theta_f;
  pi.get_params(theta_f);
  const VecD theta = theta_f.cast<double>();
  const MatD Xd = X.cast<double>();
  const MatD old_out = pi.net().cast<double>().predict(Xd);
  const MatD old_ls = pi.log_std().cast<double>();
  const double eps = 1e-5;
  const VecD vd = v.cast<double>();
  const VecD hv = (kl_gradient(pi, Xd, old_out, old_ls, theta + eps * vd) -
                   kl_gradient(pi, Xd, old_out, old_ls, theta - eps * vd)) /
                  (2 * eps);
  ASSERT_GT(hv.norm(), 1e-3);
  EXPECT_LT((fv.cast<double>() - hv).norm() / hv.norm(), 2e-4)
      << "analytic\n"
      << fv.transpose() << "\nfinite difference\n"
      << hv.transpose();
}

TEST(FisherVectorProduct, EqualsKlHessianCategorical) {
  expect_fvp_matches_hessian(Space::discrete(3));
}

TEST(FisherVectorProduct, EqualsKlHessianGaussian) {
  expect_fvp_matches_hessian(Space::box(2, -1, 1));
}

TEST(LineSearch, NeverAcceptsAStepOutsideTheKlBound) {
  // Surrogate improves linearly along the step; the KL grows quadratically. For many bounds and
  // step lengths the accepted step must satisfy both conditions; a bound no step meets leaves θ0.
  const Vec theta0 = Vec::Zero(2);
  Vec dir(2);
  dir << 1, 2;
  auto evaluate = [&](const Vec& th) -> std::pair<double, double> {
    return {th.dot(dir), 3.0 * th.squaredNorm()};
  };
  for (double scale : {0.01, 0.1, 1.0, 10.0}) {
    for (double max_kl : {1e-4, 1e-3, 1e-2, 0.1}) {
      Vec theta;
      const LineSearchResult r =
          backtracking_line_search(theta0, scale * dir, 0.0, evaluate, max_kl, 10, 0.8, theta);
      const auto [surr, kl] = evaluate(theta);
      if (r.accepted) {
        EXPECT_LE(kl, max_kl);
        EXPECT_GT(surr, 0.0);
        EXPECT_NEAR(r.kl, kl, 1e-9);
        EXPECT_NEAR(r.step_fraction, std::pow(0.8, r.backtracks), 1e-12);
      } else {
        EXPECT_EQ(theta, theta0);
        // Rejected only when even the smallest step tried breaks the bound.
        EXPECT_GT(3.0 * std::pow(std::pow(0.8, 9) * scale, 2) * dir.squaredNorm(), max_kl);
      }
    }
  }
  // A step that lowers the surrogate is never taken, however small its KL.
  Vec theta;
  const LineSearchResult r =
      backtracking_line_search(theta0, -0.001f * dir, 0.0, evaluate, 1.0, 10, 0.5, theta);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(theta, theta0);
  // Non-finite values are rejected.
  auto nan_eval = [](const Vec&) -> std::pair<double, double> { return {NAN, 0.0}; };
  EXPECT_FALSE(backtracking_line_search(theta0, dir, 0.0, nan_eval, 1.0, 3, 0.5, theta).accepted);
}

// After each update on real batches the mean KL between the old and the new policy, measured
// independently on the batch, is within max_kl.
void expect_updates_respect_kl(std::unique_ptr<Env> env, int updates) {
  TrpoConfig c;
  c.timesteps_per_batch = 256;
  Trpo trpo(std::move(env), c, 7);
  EnvReward reward;
  int accepted = 0;
  for (int i = 0; i < updates; ++i) {
    const TrpoBatch& b = trpo.collect();
    Mat x_old;
    // The update refreshes the observation statistics first; compare with the policy as it is
    // after that refresh, i.e. at the same normalisation as the new one.
    StochasticPolicy before = trpo.policy();
    if (before.normalizes_obs()) before.obs_rms().update(b.obs);
    before.preprocess(b.obs, x_old);
    const Mat old_out = before.net().predict(x_old);
    const TrpoUpdateStats st = trpo.update(reward);
    const Mat new_out = trpo.policy().net().predict(x_old);
    const double kl =
        mean_kl(trpo.policy(), old_out, before.log_std(), new_out, trpo.policy().log_std());
    EXPECT_LE(kl, c.max_kl * (1 + 1e-4)) << "update " << i;
    EXPECT_NEAR(kl, st.kl, 1e-4);
    if (st.accepted) {
      ++accepted;
      EXPECT_GT(st.surrogate_gain, 0);
      EXPECT_GT(kl, 0);
    }
  }
  EXPECT_GT(accepted, updates / 2);
}

TEST(Trpo, CategoricalUpdatesStayInsideTheTrustRegion) {
  expect_updates_respect_kl(make_env("CartPole-v1"), 6);
}

TEST(Trpo, GaussianUpdatesStayInsideTheTrustRegion) {
  expect_updates_respect_kl(std::make_unique<TargetEnv>(), 6);
}

TEST(Trpo, SameSeedSameParameters) {
  auto run = [](uint64_t seed) {
    TrpoConfig c;
    c.timesteps_per_batch = 200;
    Trpo t(make_env("CartPole-v1"), c, seed);
    EnvReward r;
    for (int i = 0; i < 3; ++i) t.iterate(r);
    Vec p;
    t.policy().get_params(p);
    return p;
  };
  const Vec a = run(1), b = run(1), c = run(2);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(Trpo, HookSeesEveryStepAndBatchesHaveTheirShapes) {
  TrpoConfig c;
  c.timesteps_per_batch = 300;
  Trpo t(make_env("CartPole-v1"), c, 3);
  int64_t seen = 0, last_global = -1;
  int episodes_ended = 0;
  t.set_step_hook([&](const GeneratedStep& s) {
    EXPECT_EQ(s.global_step, last_global + 1);
    last_global = s.global_step;
    ++seen;
    if (s.result.terminated || s.result.truncated) ++episodes_ended;
    EXPECT_EQ(s.env.elapsed_steps(), s.step + 1);
  });
  const TrpoBatch& b = t.collect();
  EXPECT_EQ(seen, 300);
  EXPECT_EQ(b.size(), 300);
  EXPECT_EQ(b.actions.rows(), 2);
  EXPECT_EQ(b.obs.rows(), 4);
  for (int j = 0; j < b.size(); ++j) {
    EXPECT_EQ(b.actions.col(j).sum(), 1.0f);
    EXPECT_EQ(b.actions(b.action_index[j], j), 1.0f);
  }
  EXPECT_EQ(static_cast<int>(t.episodes().size()), episodes_ended);
  EXPECT_GT(episodes_ended, 3);  // a random CartPole policy falls within ~20 steps
}

// A learner saved between updates and restored into a fresh one goes on exactly as the original:
// same parameters, same episodes, the same observation mid-episode (IDP: Gaussian actions,
// normalised observations, MuJoCo state rebuilt by replaying the unfinished episode).
void expect_checkpoint_continues(const std::string& env_id, int batch) {
  TrpoConfig c;
  c.timesteps_per_batch = batch;
  c.policy.normalize_obs = true;
  EnvReward r;
  Trpo a(make_env(env_id), c, 11);
  for (int i = 0; i < 2; ++i) a.iterate(r);
  TensorMap tensors;
  nlohmann::json state;
  a.save_state(tensors, state);
  EXPECT_GT(state["episode_step"].get<int>(), 0);  // saved mid-episode: the replay is exercised
  Trpo b(make_env(env_id), c, 99);  // another seed: everything must come from the checkpoint
  b.load_state(tensors, state, "ck");
  ASSERT_GT(a.episodes().size(), 0u);
  for (int i = 0; i < 3; ++i) {
    const TrpoUpdateStats sa = a.iterate(r), sb = b.iterate(r);
    EXPECT_EQ(sa.kl, sb.kl) << "update " << i;
    EXPECT_EQ(a.batch().obs, b.batch().obs) << "update " << i;
  }
  Vec pa, pb;
  a.policy().get_params(pa);
  b.policy().get_params(pb);
  EXPECT_EQ(pa, pb);
  EXPECT_EQ(a.value_function().net().params(), b.value_function().net().params());
  EXPECT_EQ(a.total_steps(), b.total_steps());
  EXPECT_EQ(a.updates(), b.updates());
  ASSERT_EQ(a.episodes().size(), b.episodes().size());
  EXPECT_EQ(a.episodes().back().env_return, b.episodes().back().env_return);
}

TEST(Trpo, ACheckpointContinuesAsTheUnbrokenLearnerCategorical) {
  expect_checkpoint_continues("CartPole-v1", 250);
}

TEST(Trpo, ACheckpointContinuesAsTheUnbrokenLearnerGaussian) {
  expect_checkpoint_continues("InvertedDoublePendulum-v4", 250);
}

TEST(Trpo, ACheckpointOfAnotherTaskOrAHalfDoneUpdateIsRefused) {
  TrpoConfig c;
  c.timesteps_per_batch = 64;
  EnvReward r;
  Trpo a(make_env("CartPole-v1"), c, 1);
  a.iterate(r);
  TensorMap tensors;
  nlohmann::json state;
  a.save_state(tensors, state);
  Trpo other(make_env("MountainCar-v0"), c, 1);
  try {
    other.load_state(tensors, state, "ck.safetensors");
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("ck.safetensors: TRPO state was written for CartPole-v1, "
                                         "not MountainCar-v0"),
              std::string::npos)
        << e.what();
  }
  Trpo pending(make_env("CartPole-v1"), c, 1);
  pending.collect();
  EXPECT_THROW(pending.load_state(tensors, state, "ck"), InvalidState);
  // A checkpoint whose counters do not fit its actions is refused before anything changes.
  nlohmann::json bad = state;
  bad["episode_step"] = bad["episode_step"].get<int>() + 1;
  Trpo untouched(make_env("CartPole-v1"), c, 5);
  Vec before, after;
  untouched.policy().get_params(before);
  try {
    untouched.load_state(tensors, bad, "ck.safetensors");
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("episode_step"), std::string::npos) << e.what();
  }
  untouched.policy().get_params(after);
  EXPECT_EQ(before, after);
  EXPECT_EQ(untouched.total_steps(), 0);
  tensors.erase("trpo/value/net");
  Trpo fresh(make_env("CartPole-v1"), c, 1);
  try {
    fresh.load_state(tensors, state, "ck.safetensors");
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("trpo/value/net"), std::string::npos) << e.what();
  }
}

TEST(Trpo, UpdateNeedsAFreshBatch) {
  Trpo t(make_env("CartPole-v1"), TrpoConfig{}, 1);
  EnvReward r;
  EXPECT_THROW(t.update(r), InvalidState);
  t.collect();
  t.update(r);
  EXPECT_THROW(t.update(r), InvalidState);
}

TEST(ConjugateGradient, CountsItsProducts) {
  auto twice = [](const Vec& v, Vec& out) { out = 2.0f * v; };
  const Vec b = Vec::Constant(3, 1.0f);
  int calls = -1;
  conjugate_gradient(twice, b, 10, kCgResidualTol, &calls);
  EXPECT_EQ(calls, 1);  // 2·I is solved by the first step, then the residual is 0
  Eigen::MatrixXf M(8, 8);
  for (int i = 0; i < 64; ++i) M(i % 8, i / 8) = static_cast<float>(std::sin(1.0 + i));
  const Eigen::MatrixXf A = M.transpose() * M + Eigen::MatrixXf::Identity(8, 8);
  auto product = [&](const Vec& v, Vec& out) { out = A * v; };
  conjugate_gradient(product, Vec(A.col(0)), 3, 0, &calls);
  EXPECT_EQ(calls, 3);  // the iteration cap
}

TEST(Trpo, CountsTheWorkOfEachUpdate) {
  TrpoConfig c;
  c.timesteps_per_batch = 200;
  c.cg_iters = 3;
  c.value.batch_size = 64;
  c.value.epochs = 2;
  Trpo t(make_env("CartPole-v1"), c, 3);
  EnvReward r;
  int64_t fvp = 0, ls = 0;
  for (int i = 0; i < 3; ++i) {
    const TrpoUpdateStats st = t.iterate(r);
    EXPECT_EQ(st.fisher_products, 4) << i;  // 3 CG iterations and the step's ½xᵀFx
    // Tries until the accepted one, or all of them.
    EXPECT_EQ(st.line_search_evals, st.accepted ? st.backtracks + 1 : c.line_search_steps) << i;
    EXPECT_EQ(st.value_fit_samples, 2 * 3 * 64) << i;  // 2 epochs of 3 full minibatches of 200
    fvp += st.fisher_products;
    ls += st.line_search_evals;
  }
  const TrpoWork& w = t.work();
  EXPECT_EQ(w.updates, 3);
  EXPECT_EQ(w.samples, 600);
  EXPECT_EQ(w.fisher_product_samples, fvp * 200);
  EXPECT_EQ(w.line_search_samples, ls * 200);
  EXPECT_EQ(w.value_fit_samples, 3 * 384);
}

TEST(Trpo, BadSettingsNameTheKey) {
  TrpoConfig c;
  c.max_kl = -1;
  try {
    Trpo t(make_env("CartPole-v1"), c, 1);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("max_kl"), std::string::npos) << e.what();
  }
}

// Mean return of the deterministic policy over `n` episodes with fixed seeds.
double evaluate(StochasticPolicy pi, Env& env, int n) {
  double total = 0;
  Vec raw;
  for (int e = 0; e < n; ++e) {
    Vec obs = env.reset(1000 + e);
    for (;;) {
      const int i = pi.mode(obs, raw);
      const StepResult r = env.step(pi.discrete() ? Action::discrete(i) : Action::box(raw));
      total += r.reward;
      if (r.terminated || r.truncated) break;
      obs = r.obs;
    }
  }
  return total / n;
}

TEST(TrpoLearns, CartPoleOnTheTrueReward) {
  Trpo t(make_env("CartPole-v1"), TrpoConfig{}, 0);
  EnvReward r;
  auto eval_env = make_env("CartPole-v1");
  double best = 0;
  // Budget: 150 batches of 1024 = 153,600 steps; checked every 10 updates.
  for (int i = 1; i <= 150 && best < 450; ++i) {
    t.iterate(r);
    if (i % 10 == 0) best = std::max(best, evaluate(t.policy(), *eval_env, 10));
  }
  EXPECT_GE(best, 450) << "after " << t.total_steps() << " steps";
}

}  // namespace
}  // namespace gairl
