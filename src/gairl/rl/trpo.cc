// TRPO: batch collection, the natural-gradient step (conjugate gradient on Fisher-vector
// products, step scaled to max_kl, backtracking line search) and the value fit.
#include "gairl/rl/trpo.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <span>

#include "gairl/core/error.h"
#include "gairl/core/settings.h"
#include "gairl/nn/losses.h"

namespace gairl {
namespace {

void log_prob(const StochasticPolicy& pi, const TrpoBatch& b, const Mat& out, const Vec& log_std,
              RowVec& logp) {
  if (pi.discrete()) {
    categorical_log_prob(out, std::span<const int>(b.action_index), logp);
  } else {
    const Mat ls = log_std;
    gaussian_log_prob(out, ls, b.raw_actions, logp);
  }
}

void entropy(const StochasticPolicy& pi, const Mat& out, const Vec& log_std, RowVec& h) {
  if (pi.discrete()) {
    categorical_entropy(out, h);
  } else {
    const Mat ls = log_std;
    gaussian_entropy(ls, out.cols(), h);
  }
}

// Column-wise softmax.
Mat softmax(const Mat& logits) {
  Mat p = (logits.rowwise() - logits.colwise().maxCoeff()).array().exp().matrix();
  p.array().rowwise() /= p.colwise().sum().array();
  return p;
}

}  // namespace

void TrpoConfig::validate(const SettingsContext& c) const {
  c.require(timesteps_per_batch > 1, "timesteps_per_batch", "> 1", timesteps_per_batch);
  c.require(max_kl > 0 && std::isfinite(max_kl), "max_kl", "> 0 and finite", max_kl);
  c.require(cg_iters > 0, "cg_iters", "> 0", cg_iters);
  c.require(cg_damping >= 0, "cg_damping", ">= 0", cg_damping);
  c.require(gamma > 0 && gamma <= 1, "gamma", "in (0, 1]", gamma);
  c.require(lam >= 0 && lam <= 1, "lam", "in [0, 1]", lam);
  c.require(entropy_coef >= 0, "entropy_coef", ">= 0", entropy_coef);
  c.require(line_search_steps > 0, "line_search_steps", "> 0", line_search_steps);
  c.require(line_search_shrink > 0 && line_search_shrink < 1, "line_search_shrink", "in (0, 1)",
            line_search_shrink);
}

// ---- numerical pieces ----

Vec conjugate_gradient(const std::function<void(const Vec&, Vec&)>& Av, const Vec& b, int iters,
                       double residual_tol, int* calls) {
  Vec x = Vec::Zero(b.size());
  Vec r = b, p = b, Ap;
  double rr = r.squaredNorm();
  if (calls) *calls = 0;
  for (int i = 0; i < iters && rr >= residual_tol; ++i) {
    Av(p, Ap);
    if (calls) ++*calls;
    const double pAp = p.dot(Ap);
    if (!(pAp > 0)) break;  // not positive definite along p (or NaN): keep what we have
    const double alpha = rr / pAp;
    x += static_cast<float>(alpha) * p;
    r -= static_cast<float>(alpha) * Ap;
    const double rr_new = r.squaredNorm();
    p = r + static_cast<float>(rr_new / rr) * p;
    rr = rr_new;
  }
  return x;
}

LineSearchResult backtracking_line_search(
    const Vec& theta0, const Vec& fullstep, double surrogate0,
    const std::function<std::pair<double, double>(const Vec&)>& evaluate, double max_kl,
    int max_steps, double shrink, Vec& theta_out) {
  LineSearchResult res;
  double fraction = 1.0;
  for (int k = 0; k < max_steps; ++k, fraction *= shrink) {
    theta_out = theta0 + static_cast<float>(fraction) * fullstep;
    const auto [surrogate, kl] = evaluate(theta_out);
    const double improvement = surrogate - surrogate0;
    if (std::isfinite(surrogate) && std::isfinite(kl) && kl <= max_kl && improvement > 0) {
      res.accepted = true;
      res.step_fraction = fraction;
      res.backtracks = k;
      res.improvement = improvement;
      res.kl = kl;
      return res;
    }
  }
  theta_out = theta0;
  res.backtracks = max_steps;
  return res;
}

void fisher_vector_product(const StochasticPolicy& pi, MlpCache& cache, const Vec& v,
                           double damping, Vec& out) {
  const Mlp& net = pi.net();
  const Eigen::Index P = net.num_params();
  if (v.size() != pi.num_params())
    throw ShapeError(
        fmt::format("fisher_vector_product: direction has {} values, the policy has "
                    "{} parameters",
                    v.size(), pi.num_params()));
  Mat jv;
  net.jvp(cache, v.head(P), jv);
  const Mat& y = cache.output();
  const float inv_n = 1.0f / static_cast<float>(y.cols());
  Mat m;
  if (pi.discrete()) {
    // (diag(p) − ppᵀ)u per column: the Hessian of KL(p_old ‖ softmax(z)) at z = z_old.
    const Mat p = softmax(y);
    m = p.cwiseProduct(jv);
    m -= p * (p.cwiseProduct(jv).colwise().sum().asDiagonal());
    m *= inv_n;
  } else {
    const Vec inv_var = (-2.0f * pi.log_std().array()).exp().matrix();
    m = (jv.array().colwise() * inv_var.array()).matrix() * inv_n;
  }
  out.resize(v.size());
  net.backward_into(cache, m, out.head(P), GradMode::kOverwrite);
  // The log-std entries: ∂²KL/∂(log σ)² = 2 per dimension and sample, no cross terms with μ.
  if (!pi.discrete()) out.tail(pi.log_std().size()) = 2.0f * v.tail(pi.log_std().size());
  out += static_cast<float>(damping) * v;
}

double mean_kl(const StochasticPolicy& pi, const Mat& old_out, const Vec& old_log_std,
               const Mat& new_out, const Vec& new_log_std) {
  RowVec kl;
  if (pi.discrete()) {
    categorical_kl(old_out, new_out, kl);
  } else {
    const Mat ols = old_log_std, nls = new_log_std;
    gaussian_kl(old_out, ols, new_out, nls, kl);
  }
  return kl.mean();
}

// ---- the learner ----

Trpo::Trpo(std::unique_ptr<Env> env, const TrpoConfig& config, uint64_t seed)
    : config_(config), env_(std::move(env)) {
  if (!env_) throw ConfigError("Trpo: no environment given");
  validate_settings(config_, SettingsContext{"trpo settings", "", nullptr});
  Rng master(seed);
  Rng init_rng = master.split();
  rng_ = master.split();
  const uint64_t env_seed = master.next_u64();
  pi_ = StochasticPolicy(env_->observation_space(), env_->action_space(), config_.policy, init_rng);
  vf_ = ValueFunction(pi_.obs_dim(), config_.value, init_rng);
  env_->rng().reseed(env_seed);  // then reset(): the same as reset(env_seed)
  episode_rng_ = env_->rng();
  obs_ = env_->reset();
}

const TrpoBatch& Trpo::collect() {
  const int T = config_.timesteps_per_batch;
  const Space& as = env_->action_space();
  const int od = static_cast<int>(obs_.size());
  TrpoBatch& b = batch_;
  b.obs.resize(od, T);
  b.next_obs.resize(od, T);
  b.actions.setZero(as.flat_dim(), T);
  if (pi_.discrete()) {
    b.action_index.resize(T);
    b.raw_actions.resize(0, 0);
  } else {
    b.action_index.clear();
    b.raw_actions.resize(as.dim(), T);
  }
  b.env_reward.resize(T);
  b.terminated.assign(T, 0);
  b.truncated.assign(T, 0);
  b.reward.resize(0);
  Action action;
  for (int t = 0; t < T; ++t) {
    b.obs.col(t) = obs_;
    const int index = pi_.sample(obs_, rng_, raw_);
    if (pi_.discrete()) {
      action = Action::discrete(index);
      b.action_index[t] = index;
      b.actions(index, t) = 1.0f;
    } else {
      action.index = -1;
      action.values = raw_;
      b.raw_actions.col(t) = raw_;
      b.actions.col(t) = raw_.cwiseMax(as.low()).cwiseMin(as.high());
    }
    const StepResult r = env_->step(action);
    const size_t at = episode_actions_.size();
    episode_actions_.resize(at + static_cast<size_t>(as.flat_dim()));
    as.encode(action, episode_actions_.data() + at);
    b.next_obs.col(t) = r.obs;
    b.env_reward[t] = static_cast<float>(r.reward);
    b.terminated[t] = r.terminated;
    b.truncated[t] = r.truncated;
    episode_return_ += r.reward;
    if (hook_) hook_(GeneratedStep{total_steps_, episode_, episode_step_, obs_, action, r, *env_});
    ++total_steps_;
    ++episode_step_;
    if (r.terminated || r.truncated) {
      episodes_.push_back(TrpoEpisode{total_steps_, episode_step_, episode_return_});
      ++episode_;
      episode_step_ = 0;
      episode_return_ = 0;
      episode_rng_ = env_->rng();
      episode_actions_.clear();
      obs_ = env_->reset();
    } else {
      obs_ = r.obs;
    }
  }
  batch_fresh_ = true;
  return b;
}

TrpoUpdateStats Trpo::update(const RewardModel& reward) {
  if (!batch_fresh_)
    throw InvalidState("Trpo::update: no new batch (call collect() before each update)");
  batch_fresh_ = false;
  TrpoUpdateStats st;
  score_batch(reward, st);
  Vec ret;
  const RowVec a = advantages_and_returns(ret, st);

  // The old distribution; the surrogate is L(θ) = mean(π_θ/π_old · Â) + c·mean(H(π_θ)).
  const Mat old_out = pi_.net().forward_batch(x_, cache_);
  const Vec old_log_std = pi_.log_std();
  RowVec logp_old, h_old;
  log_prob(pi_, batch_, old_out, old_log_std, logp_old);
  entropy(pi_, old_out, old_log_std, h_old);
  st.entropy = h_old.mean();
  const double surrogate0 = a.mean() + config_.entropy_coef * st.entropy;
  const Vec g = surrogate_gradient(old_out, old_log_std, a);

  Vec theta0;
  pi_.get_params(theta0);
  if (g.allFinite() && g.squaredNorm() > 0)
    natural_gradient_step(g, theta0, OldPolicy{old_out, old_log_std, logp_old}, a, surrogate0, st);
  if (!st.accepted) pi_.set_params(theta0);

  st.value_loss = vf_.fit(x_, ret, rng_);
  // ValueFunction::fit: `epochs` passes of the full minibatches.
  const int n = batch_.size(), vbs = std::min(config_.value.batch_size, n);
  st.value_fit_samples = vbs > 0 ? static_cast<int64_t>(config_.value.epochs) * (n / vbs) * vbs : 0;
  ++updates_;
  ++work_.updates;
  work_.samples += n;
  work_.fisher_product_samples += static_cast<int64_t>(st.fisher_products) * n;
  work_.line_search_samples += static_cast<int64_t>(st.line_search_evals) * n;
  work_.value_fit_samples += st.value_fit_samples;
  return st;
}

void Trpo::score_batch(const RewardModel& reward, TrpoUpdateStats& st) {
  TrpoBatch& b = batch_;
  const int N = b.size();
  // Rewards of this batch from the model as it is now (a discriminator or human reward net
  // that keeps learning gives its current values).
  reward.reward(RewardBatch{b.obs, b.actions, b.next_obs, b.env_reward}, b.reward);
  if (b.reward.size() != N)
    throw ShapeError(fmt::format("reward model {} returned {} rewards for a batch of {}",
                                 reward.name(), b.reward.size(), N));
  if (!b.reward.allFinite())
    throw InvalidState(fmt::format("reward model {} returned a non-finite reward", reward.name()));
  st.reward_mean = b.reward.mean();
}

RowVec Trpo::advantages_and_returns(Vec& ret, TrpoUpdateStats& st) {
  const TrpoBatch& b = batch_;
  // GAE with the value net on the observations as the policy saw them.
  pi_.preprocess(b.obs, x_);
  pi_.preprocess(b.next_obs, next_x_);
  Vec values, next_values, adv;
  vf_.predict(x_, values);
  vf_.predict(next_x_, next_values);
  compute_gae(b.reward, values, next_values, b.terminated, b.truncated, config_.gamma, config_.lam,
              adv, ret);
  {
    const double var_ret = (ret.array() - ret.mean()).square().mean();
    const Vec res = ret - values;
    const double var_res = (res.array() - res.mean()).square().mean();
    st.explained_variance = var_ret > 0 ? 1.0 - var_res / var_ret : 0.0;
  }
  // The policy's inputs under the statistics updated with this batch; advantages standardised.
  if (pi_.normalizes_obs()) {
    pi_.obs_rms().update(b.obs);
    pi_.preprocess(b.obs, x_);
  }
  RowVec a = adv.transpose();
  const float mean = a.mean();
  const float sd = std::sqrt((a.array() - mean).square().mean());
  a = ((a.array() - mean) / (sd + 1e-8f)).matrix();
  return a;
}

Vec Trpo::surrogate_gradient(const Mat& old_out, const Vec& old_log_std, const RowVec& a) {
  // Gradient of L at θ_old (ratio 1): dL/dlog π_j = Â_j/N and dL/dH_j = c/N.
  const TrpoBatch& b = batch_;
  const int N = b.size();
  const double c = config_.entropy_coef;
  const Eigen::Index P = pi_.net().num_params();
  Vec g(pi_.num_params());
  const RowVec dlogp = a / static_cast<float>(N);
  const RowVec dh = RowVec::Constant(N, static_cast<float>(c / N));
  Mat dout, dtmp;
  if (pi_.discrete()) {
    categorical_log_prob_backward(old_out, std::span<const int>(b.action_index), dlogp, dout);
    categorical_entropy_backward(old_out, dh, dtmp);
    dout += dtmp;
  } else {
    const Mat ls = old_log_std;
    Mat dls, dls_h;
    gaussian_log_prob_backward(old_out, ls, b.raw_actions, dlogp, &dout, &dls);
    gaussian_entropy_backward(ls, dh, dls_h);
    g.tail(ls.rows()) = dls.col(0) + dls_h.col(0);
  }
  pi_.net().backward_into(cache_, dout, g.head(P), GradMode::kOverwrite);
  return g;
}

void Trpo::natural_gradient_step(const Vec& g, const Vec& theta0, const OldPolicy& old,
                                 const RowVec& a, double surrogate0, TrpoUpdateStats& st) {
  auto fvp = [&](const Vec& v, Vec& out) {
    fisher_vector_product(pi_, cache_, v, config_.cg_damping, out);
  };
  int cg_products = 0;
  const Vec x = conjugate_gradient(fvp, g, config_.cg_iters, kCgResidualTol, &cg_products);
  Vec fx;
  fvp(x, fx);
  st.fisher_products = cg_products + 1;
  const double shs = 0.5 * x.dot(fx);  // ½ xᵀFx: the KL of step x in the quadratic model
  if (!std::isfinite(shs) || shs <= 0) return;
  // Scale so that the quadratic model's KL equals max_kl.
  const Vec fullstep = x * static_cast<float>(std::sqrt(config_.max_kl / shs));
  st.expected_gain = g.dot(fullstep);
  const double c = config_.entropy_coef;
  RowVec logp, h;
  auto evaluate = [&](const Vec& theta) -> std::pair<double, double> {
    ++st.line_search_evals;
    pi_.set_params(theta);
    const Mat& out = pi_.net().forward_batch(x_, trial_cache_);
    log_prob(pi_, batch_, out, pi_.log_std(), logp);
    entropy(pi_, out, pi_.log_std(), h);
    const double surr = ((logp - old.logp).array().exp() * a.array()).mean() + c * h.mean();
    return {surr, mean_kl(pi_, old.out, old.log_std, out, pi_.log_std())};
  };
  Vec theta;
  const LineSearchResult ls =
      backtracking_line_search(theta0, fullstep, surrogate0, evaluate, config_.max_kl,
                               config_.line_search_steps, config_.line_search_shrink, theta);
  pi_.set_params(theta);
  st.accepted = ls.accepted;
  st.step_fraction = ls.step_fraction;
  st.backtracks = ls.backtracks;
  st.surrogate_gain = ls.improvement;
  st.kl = ls.kl;
}

}  // namespace gairl
