// Trust Region Policy Optimization (Schulman et al. 2015) as GAIL's generator (Ho & Ermon 2016)
// and as a true-reward learner: batches of consecutive steps from one environment, rewards from
// any RewardModel, GAE(γ, λ) advantages, the natural gradient by conjugate gradient on analytic
// Fisher-vector products, a step scaled to the KL bound and a backtracking line search that
// keeps the mean KL inside it. Step-wise (collect(), update()) so that GAIL and GAIRL's Part 1
// can put discriminator updates and feedback between the collection and the policy step.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "gairl/core/setting_limits.h"
#include "gairl/envs/env.h"
#include "gairl/rl/gae.h"
#include "gairl/rl/reward_model.h"
#include "gairl/rl/stochastic_policy.h"

namespace gairl {

struct SettingsContext;

// Defaults are those OpenAI baselines' GAIL ran TRPO with (baselines/gail/run_mujoco.py).
struct TrpoConfig {
  int timesteps_per_batch = 1024;   // env steps per policy update (baselines' GAIL)
  double max_kl = 0.01;             // trust region: bound on the mean KL(π_old ‖ π_new)
  int cg_iters = 10;                // conjugate-gradient iterations for F⁻¹g
  double cg_damping = 0.1;          // δ of (F + δI)x = g: keeps the solve well conditioned
  double gamma = 0.995;             // discount factor
  double lam = 0.97;                // GAE λ
  double entropy_coef = 1e-3;       // weight of the entropy bonus, the paper's λ (Sec. IV-B)
  int line_search_steps = 10;       // step sizes tried before the update is rejected
  double line_search_shrink = 0.8;  // step-size factor between tries (sb3-contrib; baselines
                                    // halves, but with a KL tolerance of 1.5·max_kl, not 1)
  StochasticPolicyConfig policy;    // network and observation normalisation
  ValueFunctionConfig value;        // V(s): lr 1e-3, 5 epochs (baselines' vf_stepsize, vf_iters)

  template <class V>
  void visit(V& v) {
    v("timesteps_per_batch", timesteps_per_batch, limits::kRolloutSteps);
    v("max_kl", max_kl);
    v("cg_iters", cg_iters, limits::kIterations);
    v("cg_damping", cg_damping);
    v("gamma", gamma);
    v("lam", lam);
    v("entropy_coef", entropy_coef);
    v("line_search_steps", line_search_steps, limits::kIterations);
    v("line_search_shrink", line_search_shrink);
    v("policy", policy);
    v("value", value);
  }
  void validate(const SettingsContext& c) const;
};

// One batch of consecutive steps, column per step (episodes run on across batch boundaries).
struct TrpoBatch {
  Mat obs;          // [obs_dim, T] observation the action was chosen in
  Mat next_obs;     // [obs_dim, T] observation after the step (the final one at an episode's end)
  Mat actions;      // [act_flat_dim, T] Space::encode of what the env executed (one-hot; Box values
                    // clipped to the bounds): what RewardModels and the discriminator see
  Mat raw_actions;  // Gaussian: [act_dim, T] the samples as drawn (log π is of these)
  std::vector<int> action_index;               // categorical: [T] the action indices
  Vec env_reward;                              // [T] the true reward
  std::vector<uint8_t> terminated, truncated;  // [T] Gymnasium's flags
  Vec reward;  // [T] the RewardModel's values, filled by Trpo::update()

  int size() const { return static_cast<int>(obs.cols()); }
};

// A finished episode of the generator, scored with the true reward.
struct TrpoEpisode {
  int64_t end_step = 0;  // total steps generated when it ended
  int length = 0;
  double env_return = 0;
};

// What the hook sees for every generated step, right after env.step().
struct GeneratedStep {
  int64_t global_step;   // 0-based over all steps this learner generated
  int episode;           // 0-based episode index
  int step;              // 0-based step inside the episode
  const Vec& obs;        // observation the action was chosen in
  const Action& action;  // what the env executed (before its own clipping)
  const StepResult& result;
  const Env& env;  // after the step (scene() shows the new state)
};
using StepHook = std::function<void(const GeneratedStep&)>;

struct TrpoUpdateStats {
  double reward_mean = 0;     // mean RewardModel value over the batch
  double entropy = 0;         // mean policy entropy before the step
  double expected_gain = 0;   // g·Δθ of the full step (linear model of the surrogate)
  double surrogate_gain = 0;  // measured surrogate improvement of the accepted step (0 if none)
  double kl = 0;              // mean KL(π_old ‖ π_new) of the accepted step (0 if none)
  double step_fraction = 0;   // fraction of the full step taken (0: rejected)
  int backtracks = 0;         // line-search shrinks before acceptance
  bool accepted = false;
  double value_loss = 0;          // MSE of V on the λ-returns, last epoch
  double explained_variance = 0;  // 1 − Var(R − V)/Var(R), before the value fit
  // The work the update did, counted as it ran (rl/update_flops.h turns it into FLOP):
  int fisher_products = 0;        // Fisher-vector products: the CG iterations run, plus one
  int line_search_evals = 0;      // policy forwards of the line search (tries)
  int64_t value_fit_samples = 0;  // samples through V's forward and backward in the value fit
};

// Every update's work added up, in samples through a network (Trpo::work()): what `gairl bench
// gail` counts its FLOP from (rl/update_flops.h).
struct TrpoWork {
  int64_t updates = 0;
  int64_t samples = 0;                 // batch columns updated on (each collected by a forward)
  int64_t fisher_product_samples = 0;  // Σ fisher_products · batch
  int64_t line_search_samples = 0;     // Σ line_search_evals · batch
  int64_t value_fit_samples = 0;       // Σ value_fit_samples
};

// ---- the numerical pieces (exposed for tests) ----

constexpr double kCgResidualTol = 1e-10;  // conjugate_gradient's default stopping residual

// Solves A x = b for symmetric positive definite A given as a product Av(v, out); stops after
// `iters` iterations or when the squared residual falls below residual_tol. `*calls` (when given)
// is set to the number of products Av computed.
Vec conjugate_gradient(const std::function<void(const Vec&, Vec&)>& Av, const Vec& b, int iters,
                       double residual_tol = kCgResidualTol, int* calls = nullptr);

struct LineSearchResult {
  bool accepted = false;
  double step_fraction = 0;  // θ = θ0 + fraction·fullstep
  int backtracks = 0;
  double improvement = 0;  // surrogate(θ) − surrogate(θ0)
  double kl = 0;           // mean KL at θ
};
// Tries θ0 + s·fullstep for s = 1, shrink, shrink², … (max_steps tries); `evaluate(θ)` returns
// (surrogate, mean KL). Accepts the first finite θ whose surrogate improves on surrogate0 and
// whose KL is ≤ max_kl, and writes it to theta_out; otherwise theta_out = θ0.
LineSearchResult backtracking_line_search(
    const Vec& theta0, const Vec& fullstep, double surrogate0,
    const std::function<std::pair<double, double>(const Vec&)>& evaluate, double max_kl,
    int max_steps, double shrink, Vec& theta_out);

// Fisher-vector product of the mean KL(π_old ‖ π_θ) over a batch, at θ = θ_old, plus damping·v:
//   F v = (1/N) Σ_j J_jᵀ M_j J_j v,
// J_j the Jacobian of sample j's network output w.r.t. the parameters (Mlp::jvp forwards, then
// Mlp::backward as the VJP), M_j the distribution's Fisher in output coordinates: diag(p) − ppᵀ
// of the softmax for categorical logits; diag(1/σ²) on a Gaussian mean and 2 per log-std entry.
// `cache` holds the forward pass of the batch at θ_old; `v` and `out` are laid out as
// StochasticPolicy::get_params.
void fisher_vector_product(const StochasticPolicy& pi, MlpCache& cache, const Vec& v,
                           double damping, Vec& out);

// Mean KL(π_old ‖ π_new) between two network outputs of the same batch (and log-stds).
double mean_kl(const StochasticPolicy& pi, const Mat& old_out, const Vec& old_log_std,
               const Mat& new_out, const Vec& new_log_std);

// ---- the learner ----

class Trpo {
 public:
  // The env is reset with `seed`; the networks and the sampling draw from streams split off it.
  Trpo(std::unique_ptr<Env> env, const TrpoConfig& config, uint64_t seed);

  // Runs timesteps_per_batch steps with the current policy (sampling); calls the step hook.
  const TrpoBatch& collect();
  // One TRPO update on the last collected batch, its rewards computed by `reward` now:
  // GAE, observation statistics, natural-gradient step with line search, value fit.
  // Throws InvalidState when no batch was collected since the last update.
  TrpoUpdateStats update(const RewardModel& reward);
  // collect() then update(reward).
  TrpoUpdateStats iterate(const RewardModel& reward) {
    collect();
    return update(reward);
  }

  void set_step_hook(StepHook hook) { hook_ = std::move(hook); }

  const TrpoConfig& config() const { return config_; }
  Env& env() { return *env_; }
  const Env& env() const { return *env_; }
  StochasticPolicy& policy() { return pi_; }
  const StochasticPolicy& policy() const { return pi_; }
  const ValueFunction& value_function() const { return vf_; }
  const TrpoBatch& batch() const { return batch_; }
  int64_t total_steps() const { return total_steps_; }
  int64_t updates() const { return updates_; }
  // The work of the updates this object ran (not of those before a load_state).
  const TrpoWork& work() const { return work_; }
  // Every episode finished so far, in order.
  const std::vector<TrpoEpisode>& episodes() const { return episodes_; }

  // Checkpoint state between updates (tensors under "trpo/", state: counters and RNGs): policy,
  // value function, sampling RNG, episode bookkeeping and the unfinished episode's actions, which
  // load_state replays from the episode's saved env RNG so the env is where it was (the step hook
  // is not called for them). A learner restored into an object built with the same config and env
  // id generates the same numbers as the one saved. load_state throws IoError naming `source` and
  // the entry when one is missing or does not fit, InvalidState when a batch is pending.
  void save_state(TensorMap& tensors, nlohmann::json& state) const;
  void load_state(const TensorMap& tensors, const nlohmann::json& state, const std::string& source);

 private:
  // The policy the batch was collected with: its outputs, log-std and log-probabilities.
  struct OldPolicy {
    const Mat& out;
    const Vec& log_std;
    const RowVec& logp;
  };
  // update()'s steps, in order: the reward model's values for the batch; GAE advantages
  // (standardised, returned) and value targets `ret`; the surrogate's gradient at θ_old; the
  // conjugate-gradient natural step scaled to max_kl with its line search (sets the policy).
  void score_batch(const RewardModel& reward, TrpoUpdateStats& st);
  RowVec advantages_and_returns(Vec& ret, TrpoUpdateStats& st);
  Vec surrogate_gradient(const Mat& old_out, const Vec& old_log_std, const RowVec& a);
  void natural_gradient_step(const Vec& g, const Vec& theta0, const OldPolicy& old, const RowVec& a,
                             double surrogate0, TrpoUpdateStats& st);

  TrpoConfig config_;
  std::unique_ptr<Env> env_;
  Rng rng_;  // sampling, minibatch order
  StochasticPolicy pi_;
  ValueFunction vf_;
  StepHook hook_;
  TrpoBatch batch_;
  bool batch_fresh_ = false;
  Vec obs_;  // current observation
  int episode_ = 0, episode_step_ = 0;
  double episode_return_ = 0;
  int64_t total_steps_ = 0, updates_ = 0;
  TrpoWork work_;
  std::vector<TrpoEpisode> episodes_;
  // The env RNG before the current episode's reset and what was sent to the env since (Space::
  // encode form): a checkpoint replays them (load_state).
  Rng episode_rng_;
  std::vector<float> episode_actions_;
  // update() scratch
  Mat x_, next_x_;
  MlpCache cache_, trial_cache_;
  Vec raw_;
};

}  // namespace gairl
