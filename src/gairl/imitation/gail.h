// Generative adversarial imitation learning (Ho & Ermon 2016) with a TRPO generator: the loop of
// the paper's Algorithm 1, Part 1 (sample generator trajectories, update D with Adam on BCE
// against the demonstrations, update π with TRPO on c_gail) with Part 1's stopping rule (both of
// D's accuracies ≥ 0.99, or a step budget), and the GAIL baseline agent, which runs the same loop
// for its whole budget. Hooks let GAIRL add feedback and its reward to the same loop.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>

#include "gairl/core/setting_limits.h"
#include "gairl/imitation/discriminator.h"
#include "gairl/imitation/expert_data.h"
#include "gairl/rl/trpo.h"

namespace gairl {

struct SettingsContext;

struct GailConfig {
  int g_steps = 3;  // TRPO updates (each on a fresh batch) per round (baselines' GAIL g_step)
  int d_steps = 1;  // discriminator Adam steps per round, on consecutive 1/d_steps slices of the
                    // round's first generator batch, each against as many expert pairs drawn
                    // uniformly (baselines' GAIL d_step)
  double stop_expert_accuracy = 0.99;     // Part 1 stops when D's expert accuracy and ...
  double stop_generator_accuracy = 0.99;  // ... generator accuracy both reach these (paper)
  int64_t total_steps = 1'000'000;        // env steps: the GAIL agent's budget and Part 1's cap
                                          // (paper: 1M for the low-dimensional tasks, 2M otherwise)
  TrpoConfig trpo;                        // the generator
  DiscriminatorConfig discriminator;

  template <class V>
  void visit(V& v) {
    v("g_steps", g_steps, limits::kIterations);
    v("d_steps", d_steps, limits::kIterations);
    v("stop_expert_accuracy", stop_expert_accuracy);
    v("stop_generator_accuracy", stop_generator_accuracy);
    v("total_steps", total_steps, limits::kSteps);
    v("trpo", trpo);
    v("discriminator", discriminator);
  }
  void validate(const SettingsContext& c) const;
};

// What one round did; `accuracy` is of D_{i+1} (after its update) on the round's first generator
// batch and on every expert pair.
struct GailRound {
  int64_t round = 0;                       // 0-based
  int64_t total_steps = 0;                 // env steps generated after the round
  DiscriminatorUpdateStats discriminator;  // of the last D step (accuracy before that step)
  DiscriminatorAccuracy accuracy;
  double policy_reward_mean = 0;  // mean reward TRPO optimised (c_gail by default), per step
  TrpoUpdateStats last_policy_update;
  bool converged = false;  // both accuracies reached their thresholds (Part 1's rule)
};

class Gail {
 public:
  // The env is the generator's. Throws ConfigError for bad settings and for demonstrations that
  // do not fit the env (see expert_data()).
  Gail(std::unique_ptr<Env> env, ExpertData expert, const GailConfig& config, uint64_t seed);
  Gail(const Gail&) = delete;  // c_gail() views the member discriminator
  Gail& operator=(const Gail&) = delete;

  // One round: collect a batch; d_steps D updates against the expert; TRPO update on that batch
  // with the policy reward (c_gail of the updated D by default); then g_steps − 1 more
  // collect-and-update steps; D's accuracies.
  GailRound round();
  // Rounds until the step budget (config.total_steps or `max_steps` if ≥ 0) is spent; the GAIL
  // agent. `on_round` (optional) sees every round and may return false to stop early.
  void run(const std::function<bool(const GailRound&)>& on_round = {}, int64_t max_steps = -1);
  // Part 1: rounds until D's accuracies both reach their thresholds or the budget is spent.
  // Returns true when it stopped by the accuracies.
  bool run_part1(const std::function<bool(const GailRound&)>& on_round = {},
                 int64_t max_steps = -1);

  // The reward TRPO optimises. Default (nullptr): c_gail of the live discriminator. GAIRL's Part 1
  // passes c_gail + α·H here; the model must outlive its use.
  void set_policy_reward(const RewardModel* reward) { policy_reward_ = reward; }
  // Sees every generated step (a feedback source watching the generator).
  void set_step_hook(StepHook hook) { trpo_.set_step_hook(std::move(hook)); }
  // Called after each D update phase, before the policy update (e.g. GAIRL's HRN updates).
  void set_before_policy_update(std::function<void(const TrpoBatch&)> f) {
    before_policy_ = std::move(f);
  }

  Trpo& generator() { return trpo_; }
  const Trpo& generator() const { return trpo_; }
  Discriminator& discriminator() { return d_; }
  const Discriminator& discriminator() const { return d_; }
  // c_gail of the live discriminator.
  const DiscriminatorReward& c_gail() const { return c_gail_; }
  // A frozen copy of D as a reward model (Part 2).
  DiscriminatorReward frozen_reward() const { return DiscriminatorReward::frozen(d_); }
  const ExpertData& expert() const { return expert_; }
  const GailConfig& config() const { return config_; }
  int64_t rounds() const { return rounds_; }
  int64_t total_steps() const { return trpo_.total_steps(); }

  // Checkpoint state between rounds: the generator (Trpo::save_state), D, the expert-minibatch
  // RNG and the round count (tensors under "trpo/" and "gail/", state["trpo"], state["gail"]).
  // Restored into a Gail built with the same settings, demonstrations and env id, it goes on as
  // the saved one would. IoError naming `source` and the entry when one is missing or does not
  // fit.
  void save_state(TensorMap& tensors, nlohmann::json& state) const;
  void load_state(const TensorMap& tensors, const nlohmann::json& state, const std::string& source);

 private:
  GailConfig config_;
  ExpertData expert_;
  Trpo trpo_;
  Discriminator d_;
  DiscriminatorReward c_gail_;
  const RewardModel* policy_reward_ = nullptr;
  std::function<void(const TrpoBatch&)> before_policy_;
  Rng rng_;  // expert minibatches
  int64_t rounds_ = 0;
  Mat exp_obs_, exp_act_;
};

}  // namespace gairl
