// Twin Delayed DDPG (Fujimoto et al. 2018) for continuous actions, on the shared off-policy loop:
// a deterministic tanh actor, twin critics with clipped double-Q targets, target-policy smoothing,
// delayed actor and target updates, Gaussian exploration noise and Polyak-averaged targets.
// Actions are handled in [-1, 1] and mapped to the Box bounds at the environment (as SB3 does);
// defaults are SB3's, except the networks: the paper's 2×100 tanh.
#pragma once

#include <string>

#include "gairl/core/setting_limits.h"
#include "gairl/nn/optim.h"
#include "gairl/rl/net_config.h"
#include "gairl/rl/off_policy.h"

namespace gairl {

struct Td3Config {
  static constexpr const char* kSection = "td3";

  double learning_rate = 1e-3;       // Adam step size of the actor and both critics (SB3)
  int buffer_size = 1'000'000;       // replay capacity, transitions (SB3)
  int batch_size = 256;              // transitions per gradient step (SB3 2.x)
  double gamma = 0.99;               // discount factor
  double tau = 0.005;                // Polyak factor of the target networks (paper, SB3)
  int policy_delay = 2;              // critic updates per actor and target update (paper)
  double target_policy_noise = 0.2;  // std of the smoothing noise on target actions, [-1,1] units
  double target_noise_clip = 0.5;    // smoothing noise clipped to ± this (paper)
  double exploration_noise = 0.1;    // std of the Gaussian exploration noise, [-1,1] units (zoo)
  NetConfig actor;                   // actor hidden layers (paper: 2×100 tanh); output tanh
  NetConfig critic;                  // each critic on [obs, action] (paper: 2×100 tanh)

  template <class V>
  void visit(V& v) {
    v("learning_rate", learning_rate, limits::kRate);
    v("buffer_size", buffer_size, limits::kBuffer);
    v("batch_size", batch_size, limits::kBatch);
    v("gamma", gamma);
    v("tau", tau);
    v("policy_delay", policy_delay, limits::kIterations);
    v("target_policy_noise", target_policy_noise);
    v("target_noise_clip", target_noise_clip);
    v("exploration_noise", exploration_noise);
    v("actor", actor);
    v("critic", critic);
  }
  void validate(const SettingsContext& c) const;
};

class Td3 : public OffPolicyAgent {
 public:
  // ConfigError unless both spaces are Box spaces with finite action bounds.
  Td3(const Td3Config& config, const Space& observation_space, const Space& action_space,
      std::string env_id, Rng& rng);

  std::string algo() const override { return "td3"; }
  int batch_size() const override { return config_.batch_size; }
  int buffer_size() const override { return config_.buffer_size; }
  Action explore(const Vec& obs, Rng& rng) override;
  Action act(const Vec& obs) const override;
  void on_env_step(int64_t, int64_t) override {}
  void update(const TransitionBatch& batch, Rng& rng) override;
  int64_t updates() const override { return updates_; }
  Policy policy() const override;
  // The first critic as "q1.0.weight", … and the second as "q2.…" (PyTorch nn.Sequential names).
  TensorMap extra_tensors() const override;
  std::vector<std::string> stat_names() const override;
  std::vector<double> take_stats() override;
  std::string non_finite() const override;
  void save_state(TensorMap& tensors, nlohmann::json& state) const override;
  void load_state(const TensorMap& tensors, const nlohmann::json& state,
                  const std::string& source) override;

  const Mlp& actor() const { return actor_; }
  const Mlp& critic1() const { return q1_; }
  const Mlp& critic2() const { return q2_; }
  const Mlp& actor_target() const { return actor_target_; }
  const Mlp& critic1_target() const { return q1_target_; }
  const Mlp& critic2_target() const { return q2_target_; }
  // Clipped double-Q targets y = r + γ·(1 − terminated)·min_i Q_i'(s', ã) with smoothed target
  // actions ã (draws noise from rng); y is [1, B].
  void targets(const TransitionBatch& batch, Rng& rng, Mat& y);
  // Env-space actions ↔ the actor's [-1, 1] (columns).
  void scale_actions(const Mat& env_actions, Mat& scaled) const;
  Vec unscale(const Vec& scaled) const;

 private:
  Td3Config config_;
  Space obs_space_, act_space_;
  std::string env_id_;
  Vec half_range_, mid_;  // env action = mid + half_range · scaled
  Mlp actor_, actor_target_, q1_, q2_, q1_target_, q2_target_;
  Adam actor_opt_, q1_opt_, q2_opt_;
  int64_t updates_ = 0;

  MlpCache actor_cache_, actor_next_cache_, q1_cache_, q2_cache_, q1_next_cache_, q2_next_cache_,
      q1_actor_cache_;
  Mat y_, scaled_, next_in_, in_, actor_in_, grad1_, grad2_, dq_, dx_, da_;
  double q1_loss_sum_ = 0, q2_loss_sum_ = 0, actor_loss_sum_ = 0, q_sum_ = 0;
  int critic_count_ = 0, actor_count_ = 0;
};

}  // namespace gairl
