// Deep Q-Network (Mnih et al. 2013, 2015) for discrete actions, on the shared off-policy loop:
// a Q network with a target network (hard copies every K environment steps, or Polyak), ε-greedy
// exploration with a linear schedule, Huber or MSE loss, gradient clipping by global norm and
// optional Double-DQN targets (van Hasselt et al. 2016). Defaults are Stable-Baselines3's, except
// the network: the paper's 2×100 tanh.
#pragma once

#include <string>

#include "gairl/core/setting_limits.h"
#include "gairl/core/setting_names.h"
#include "gairl/nn/optim.h"
#include "gairl/rl/net_config.h"
#include "gairl/rl/off_policy.h"

namespace gairl {

enum class DqnLoss { kHuber, kMse };  // "huber" (smooth L1, δ = 1, as SB3) or "mse"
inline SettingNames<DqnLoss> setting_names(DqnLoss) {
  static constexpr SettingName<DqnLoss> names[] = {{DqnLoss::kHuber, "huber"},
                                                   {DqnLoss::kMse, "mse"}};
  return names;
}

struct DqnConfig {
  static constexpr const char* kSection = "dqn";

  double learning_rate = 1e-4;              // Adam step size (SB3)
  int buffer_size = 1'000'000;              // replay capacity, transitions (SB3)
  int batch_size = 32;                      // transitions per gradient step (SB3)
  double gamma = 0.99;                      // discount factor
  int64_t target_update_interval = 10'000;  // environment steps between target updates (SB3)
  double tau = 1.0;                   // target ← (1−τ)·target + τ·Q at each update; 1: copy
  double exploration_fraction = 0.1;  // share of total_steps over which ε decays (SB3)
  double exploration_initial_eps = 1.0;  // ε at the start
  double exploration_final_eps = 0.05;   // ε after the decay (SB3)
  DqnLoss loss = DqnLoss::kHuber;        // "huber" (smooth L1, δ = 1, as SB3) or "mse"
  double max_grad_norm = 10;             // clip of the global gradient norm; 0: none (SB3: 10)
  bool double_dqn = false;               // Double-DQN targets: argmax by Q, value by target
  NetConfig net;                         // Q network (paper: 2×100 tanh)

  template <class V>
  void visit(V& v) {
    v("learning_rate", learning_rate, limits::kRate);
    v("buffer_size", buffer_size, limits::kBuffer);
    v("batch_size", batch_size, limits::kBatch);
    v("gamma", gamma);
    v("target_update_interval", target_update_interval, limits::kSteps);
    v("tau", tau);
    v("exploration_fraction", exploration_fraction);
    v("exploration_initial_eps", exploration_initial_eps);
    v("exploration_final_eps", exploration_final_eps);
    v("loss", loss);
    v("max_grad_norm", max_grad_norm);
    v("double_dqn", double_dqn);
    v("net", net);
  }
  void validate(const SettingsContext& c) const;
};

class Dqn : public OffPolicyAgent {
 public:
  // ConfigError unless the action space is Discrete and the observation space a Box.
  Dqn(const DqnConfig& config, const Space& observation_space, const Space& action_space,
      std::string env_id, Rng& rng);

  std::string algo() const override { return "dqn"; }
  int batch_size() const override { return config_.batch_size; }
  int buffer_size() const override { return config_.buffer_size; }
  Action explore(const Vec& obs, Rng& rng) override;
  Action act(const Vec& obs) const override;
  void on_env_step(int64_t env_steps, int64_t total_steps) override;
  void update(const TransitionBatch& batch, Rng& rng) override;
  int64_t updates() const override { return updates_; }
  Policy policy() const override;
  std::vector<std::string> stat_names() const override;
  std::vector<double> take_stats() override;
  std::string non_finite() const override;
  void save_state(TensorMap& tensors, nlohmann::json& state) const override;
  void load_state(const TensorMap& tensors, const nlohmann::json& state,
                  const std::string& source) override;

  double epsilon() const { return epsilon_; }
  const Mlp& q() const { return q_; }
  const Mlp& q_target() const { return q_target_; }
  // Bellman targets y = r + γ·(1 − terminated)·Q_target(s', a*) of a batch (what update() fits).
  void targets(const TransitionBatch& batch, Mat& y);  // y is [1, B]

 private:
  DqnConfig config_;
  Space obs_space_, act_space_;
  std::string env_id_;
  Mlp q_, q_target_;
  Adam opt_;
  double epsilon_;
  int64_t updates_ = 0;

  MlpCache cache_, next_cache_, target_cache_;
  Mat y_, q_taken_, grad_taken_, dq_;  // [1, B] except dq_ [n, B]
  std::vector<int> taken_;
  double loss_sum_ = 0, q_sum_ = 0;
  int stat_count_ = 0;
};

}  // namespace gairl
