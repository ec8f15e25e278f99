// DQN: ε-greedy acting, target-network schedule and the update of Mnih et al. (2015).
#include "gairl/rl/dqn.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "gairl/core/error.h"
#include "gairl/core/settings.h"
#include "gairl/nn/losses.h"
#include "gairl/rl/agent_state.h"

namespace gairl {

void DqnConfig::validate(const SettingsContext& c) const {
  c.require(learning_rate > 0, "learning_rate", "> 0", learning_rate);
  c.require(buffer_size >= 1, "buffer_size", ">= 1", buffer_size);
  c.require(batch_size >= 1, "batch_size", ">= 1", batch_size);
  c.require(gamma >= 0 && gamma <= 1, "gamma", "in [0, 1]", gamma);
  c.require(target_update_interval >= 1, "target_update_interval", ">= 1", target_update_interval);
  c.require(tau > 0 && tau <= 1, "tau", "in (0, 1]", tau);
  c.require(exploration_fraction >= 0 && exploration_fraction <= 1, "exploration_fraction",
            "in [0, 1]", exploration_fraction);
  c.require(exploration_initial_eps >= 0 && exploration_initial_eps <= 1, "exploration_initial_eps",
            "in [0, 1]", exploration_initial_eps);
  c.require(exploration_final_eps >= 0 && exploration_final_eps <= 1, "exploration_final_eps",
            "in [0, 1]", exploration_final_eps);
  c.require(max_grad_norm >= 0, "max_grad_norm", ">= 0", max_grad_norm);
}

Dqn::Dqn(const DqnConfig& config, const Space& observation_space, const Space& action_space,
         std::string env_id, Rng& rng)
    : config_(config),
      obs_space_(observation_space),
      act_space_(action_space),
      env_id_(std::move(env_id)),
      opt_(0),
      epsilon_(config.exploration_initial_eps) {
  validate_settings(config_, SettingsContext{"DQN settings", "dqn"});
  if (!action_space.is_discrete())
    throw ConfigError(fmt::format("DQN needs a Discrete action space; {} has {} (use td3)", env_id_,
                                  action_space.describe()));
  if (observation_space.is_discrete())
    throw ConfigError(fmt::format("DQN here needs a Box observation space; {} has {}", env_id_,
                                  observation_space.describe()));
  q_ = Mlp(config_.net.mlp(observation_space.flat_dim(), action_space.n()), rng);
  q_target_ = q_;
  opt_ = Adam(q_.num_params(), adam_with_lr(config_.learning_rate));
}

Action Dqn::act(const Vec& obs) const {
  const Vec& q = q_.forward(obs);
  Eigen::Index best;
  q.maxCoeff(&best);
  return Action::discrete(static_cast<int>(best));
}

Action Dqn::explore(const Vec& obs, Rng& rng) {
  if (rng.uniform() < epsilon_) return Action::discrete(rng.integer(act_space_.n()));
  return act(obs);
}

void Dqn::on_env_step(int64_t env_steps, int64_t total_steps) {
  // Linear ε schedule over the first exploration_fraction of training (SB3's get_linear_fn).
  const double progress = static_cast<double>(env_steps) / static_cast<double>(total_steps);
  const double e0 = config_.exploration_initial_eps, e1 = config_.exploration_final_eps;
  epsilon_ = progress >= config_.exploration_fraction
                 ? e1
                 : e0 + progress * (e1 - e0) / config_.exploration_fraction;
  // The target network follows on environment steps, as in SB3: with train_freq 256 and an
  // interval of 10 it is fixed during each phase's updates and caught up after.
  if (env_steps % config_.target_update_interval == 0) {
    if (config_.tau >= 1.0)
      hard_copy(q_target_, q_);
    else
      polyak_update(q_target_, q_, static_cast<float>(config_.tau));
  }
}

void Dqn::targets(const TransitionBatch& b, Mat& y) {
  const Eigen::Index B = b.size();
  const Mat& q_next_target = q_target_.forward_batch(b.next_obs, target_cache_);
  const Mat* q_next_online = nullptr;
  if (config_.double_dqn) q_next_online = &q_.forward_batch(b.next_obs, next_cache_);
  y.resize(1, B);
  const float gamma = static_cast<float>(config_.gamma);
  for (Eigen::Index j = 0; j < B; ++j) {
    float next_value;
    if (q_next_online) {
      Eigen::Index a_star;
      q_next_online->col(j).maxCoeff(&a_star);
      next_value = q_next_target(a_star, j);
    } else {
      next_value = q_next_target.col(j).maxCoeff();
    }
    y(0, j) = b.reward[j] + gamma * (1.0f - b.terminated[j]) * next_value;
  }
}

void Dqn::update(const TransitionBatch& b, Rng&) {
  const Eigen::Index B = b.size();
  // 1. Bellman targets from the target network; no bootstrap after a termination, but after a
  //    truncation (time limit) the episode could have gone on, so Q_target(s') stays.
  targets(b, y_);

  // 2. Q(s, a) of the actions that were taken (the buffer holds them one-hot).
  const Mat& q = q_.forward_batch(b.obs, cache_);
  taken_.resize(B);
  q_taken_.resize(1, B);
  for (Eigen::Index j = 0; j < B; ++j) {
    Eigen::Index a;
    b.actions.col(j).maxCoeff(&a);
    taken_[j] = static_cast<int>(a);
    q_taken_(0, j) = q(a, j);
  }

  // 3. Regression of Q(s, a) on y: the gradient reaches only the taken action's output.
  const float loss = config_.loss == DqnLoss::kHuber ? huber_loss(q_taken_, y_, &grad_taken_)
                                                     : mse_loss(q_taken_, y_, &grad_taken_);
  dq_.setZero(q.rows(), B);
  for (Eigen::Index j = 0; j < B; ++j) dq_(taken_[j], j) = grad_taken_(0, j);
  q_.backward(cache_, dq_);

  // 4. Clipped Adam step.
  if (config_.max_grad_norm > 0)
    clip_grad_norm(q_.grads(), static_cast<float>(config_.max_grad_norm));
  opt_.step(q_);
  ++updates_;

  loss_sum_ += loss;
  q_sum_ += q_taken_.mean();
  ++stat_count_;
}

Policy Dqn::policy() const {
  Policy p(PolicyKind::kQGreedy, q_, obs_space_, act_space_, "dqn", env_id_);
  p.extra["updates"] = updates_;
  p.extra["q_network"] = "model.safetensors: the policy network outputs Q(s, ·)";
  return p;
}

std::vector<std::string> Dqn::stat_names() const {
  return {"losses/q_loss", "train/q_mean", "train/epsilon"};
}

std::vector<double> Dqn::take_stats() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> s = {stat_count_ ? loss_sum_ / stat_count_ : nan,
                           stat_count_ ? q_sum_ / stat_count_ : nan, epsilon_};
  loss_sum_ = q_sum_ = 0;
  stat_count_ = 0;
  return s;
}

std::string Dqn::non_finite() const {
  if (!std::isfinite(loss_sum_)) return "losses/q_loss is";
  if (!q_.params().allFinite()) return "the Q network's weights are";
  return "";
}

void Dqn::save_state(TensorMap& t, nlohmann::json& state) const {
  save_net(t, "dqn/q", q_);
  save_net(t, "dqn/q_target", q_target_);
  opt_.save_state(t, "dqn/adam/");
  state["updates"] = updates_;
  state["epsilon"] = epsilon_;
  state["stats"] = {loss_sum_, q_sum_, stat_count_};
}

void Dqn::load_state(const TensorMap& t, const nlohmann::json& state, const std::string& source) {
  load_net(t, "dqn/q", q_, source);
  load_net(t, "dqn/q_target", q_target_, source);
  opt_.load_state(t, "dqn/adam/", source);
  updates_ = json_field<int64_t>(state, "updates", source);
  epsilon_ = json_field<double>(state, "epsilon", source);
  const auto stats = json_field<std::vector<double>>(state, "stats", source);
  if (stats.size() != 3) throw IoError(source + ": dqn state 'stats' must hold 3 numbers");
  loss_sum_ = stats[0];
  q_sum_ = stats[1];
  stat_count_ = static_cast<int>(stats[2]);
}

}  // namespace gairl
