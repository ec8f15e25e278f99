// TD3: noisy acting, and the update in the order of Fujimoto et al. (2018), Algorithm 1.
#include "gairl/rl/td3.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "gairl/core/error.h"
#include "gairl/core/settings.h"
#include "gairl/nn/losses.h"
#include "gairl/nn/safetensors.h"
#include "gairl/rl/agent_state.h"

namespace gairl {

void Td3Config::validate(const SettingsContext& c) const {
  c.require(learning_rate > 0, "learning_rate", "> 0", learning_rate);
  c.require(buffer_size >= 1, "buffer_size", ">= 1", buffer_size);
  c.require(batch_size >= 1, "batch_size", ">= 1", batch_size);
  c.require(gamma >= 0 && gamma <= 1, "gamma", "in [0, 1]", gamma);
  c.require(tau > 0 && tau <= 1, "tau", "in (0, 1]", tau);
  c.require(policy_delay >= 1, "policy_delay", ">= 1", policy_delay);
  c.require(target_policy_noise >= 0, "target_policy_noise", ">= 0", target_policy_noise);
  c.require(target_noise_clip >= 0, "target_noise_clip", ">= 0", target_noise_clip);
  c.require(exploration_noise >= 0, "exploration_noise", ">= 0", exploration_noise);
}

Td3::Td3(const Td3Config& config, const Space& observation_space, const Space& action_space,
         std::string env_id, Rng& rng)
    : config_(config),
      obs_space_(observation_space),
      act_space_(action_space),
      env_id_(std::move(env_id)),
      actor_opt_(0),
      q1_opt_(0),
      q2_opt_(0) {
  validate_settings(config_, SettingsContext{"TD3 settings", "td3"});
  if (action_space.is_discrete())
    throw ConfigError(fmt::format("TD3 needs a Box action space; {} has {} (use dqn)", env_id_,
                                  action_space.describe()));
  if (observation_space.is_discrete())
    throw ConfigError(fmt::format("TD3 needs a Box observation space; {} has {}", env_id_,
                                  observation_space.describe()));
  if (!action_space.low().allFinite() || !action_space.high().allFinite())
    throw ConfigError(
        fmt::format("TD3 needs finite action bounds; {} has {}", env_id_, action_space.describe()));
  mid_ = (action_space.high() + action_space.low()) / 2;
  half_range_ = (action_space.high() - action_space.low()) / 2;
  const int obs = observation_space.flat_dim(), act = action_space.flat_dim();
  actor_ = Mlp(config_.actor.mlp(obs, act, Activation::kTanh), rng);
  q1_ = Mlp(config_.critic.mlp(obs + act, 1), rng);
  q2_ = Mlp(config_.critic.mlp(obs + act, 1), rng);
  actor_target_ = actor_;
  q1_target_ = q1_;
  q2_target_ = q2_;
  actor_opt_ = Adam(actor_.num_params(), adam_with_lr(config_.learning_rate));
  q1_opt_ = Adam(q1_.num_params(), adam_with_lr(config_.learning_rate));
  q2_opt_ = Adam(q2_.num_params(), adam_with_lr(config_.learning_rate));
}

Vec Td3::unscale(const Vec& scaled) const { return mid_ + half_range_.cwiseProduct(scaled); }

void Td3::scale_actions(const Mat& env_actions, Mat& scaled) const {
  scaled = ((env_actions.colwise() - mid_).array().colwise() / half_range_.array()).matrix();
}

Action Td3::act(const Vec& obs) const { return Action::box(unscale(actor_.forward(obs))); }

Action Td3::explore(const Vec& obs, Rng& rng) {
  Vec a = actor_.forward(obs);
  for (Eigen::Index i = 0; i < a.size(); ++i)
    a[i] = std::clamp(a[i] + static_cast<float>(rng.normal(0.0, config_.exploration_noise)), -1.0f,
                      1.0f);
  return Action::box(unscale(a));
}

void Td3::targets(const TransitionBatch& b, Rng& rng, Mat& y) {
  const Eigen::Index B = b.size(), obs = b.obs.rows();
  const float c = static_cast<float>(config_.target_noise_clip);
  // Target-policy smoothing: ã = clip(π'(s') + clip(ε, −c, c), −1, 1), ε ~ N(0, σ̃).
  const Mat& mu_next = actor_target_.forward_batch(b.next_obs, actor_next_cache_);
  next_in_.resize(obs + mu_next.rows(), B);
  next_in_.topRows(obs) = b.next_obs;
  for (Eigen::Index j = 0; j < B; ++j)
    for (Eigen::Index i = 0; i < mu_next.rows(); ++i) {
      const float eps =
          std::clamp(static_cast<float>(rng.normal(0.0, config_.target_policy_noise)), -c, c);
      next_in_(obs + i, j) = std::clamp(mu_next(i, j) + eps, -1.0f, 1.0f);
    }
  // Clipped double-Q: the smaller of the two target critics.
  const Mat& q1n = q1_target_.forward_batch(next_in_, q1_next_cache_);
  const Mat& q2n = q2_target_.forward_batch(next_in_, q2_next_cache_);
  const float gamma = static_cast<float>(config_.gamma);
  y.resize(1, B);
  for (Eigen::Index j = 0; j < B; ++j)
    y(0, j) = b.reward[j] + gamma * (1.0f - b.terminated[j]) * std::min(q1n(0, j), q2n(0, j));
}

void Td3::update(const TransitionBatch& b, Rng& rng) {
  ++updates_;
  const Eigen::Index B = b.size(), obs = b.obs.rows();

  // 1. Critic targets (no bootstrap after a termination; after a truncation there is).
  targets(b, rng, y_);

  // 2. Both critics regress Q_i(s, a) on y.
  scale_actions(b.actions, scaled_);
  in_.resize(obs + scaled_.rows(), B);
  in_.topRows(obs) = b.obs;
  in_.bottomRows(scaled_.rows()) = scaled_;
  const float q1_loss = mse_loss(q1_.forward_batch(in_, q1_cache_), y_, &grad1_);
  q1_.backward(q1_cache_, grad1_);
  q1_opt_.step(q1_);
  const float q2_loss = mse_loss(q2_.forward_batch(in_, q2_cache_), y_, &grad2_);
  q2_.backward(q2_cache_, grad2_);
  q2_opt_.step(q2_);
  q1_loss_sum_ += q1_loss;
  q2_loss_sum_ += q2_loss;
  q_sum_ += q1_cache_.output().mean();
  ++critic_count_;

  // 3. Every policy_delay updates: the actor ascends Q1(s, π(s)) (deterministic policy
  //    gradient through the critic's input), then every target moves towards its network.
  if (updates_ % config_.policy_delay != 0) return;
  const Mat& mu = actor_.forward_batch(b.obs, actor_cache_);
  actor_in_.resize(obs + mu.rows(), B);
  actor_in_.topRows(obs) = b.obs;
  actor_in_.bottomRows(mu.rows()) = mu;
  const Mat& q = q1_.forward_batch(actor_in_, q1_actor_cache_);
  actor_loss_sum_ += -q.mean();
  ++actor_count_;
  dq_.setConstant(1, B, -1.0f / static_cast<float>(B));  // d(−mean Q)/dQ
  q1_.input_gradient(q1_actor_cache_, dq_, dx_);
  da_ = dx_.bottomRows(mu.rows());
  actor_.backward(actor_cache_, da_);
  actor_opt_.step(actor_);

  const float tau = static_cast<float>(config_.tau);
  polyak_update(q1_target_, q1_, tau);
  polyak_update(q2_target_, q2_, tau);
  polyak_update(actor_target_, actor_, tau);
}

Policy Td3::policy() const {
  Policy p(PolicyKind::kDeterministic, actor_, obs_space_, act_space_, "td3", env_id_);
  p.extra["updates"] = updates_;
  // The demonstrators' oracle: Q_i(s, a) on [obs, action scaled to [-1, 1]].
  p.extra["critic"] = {{"file", "critic.safetensors"},
                       {"q1", mlp_shape_json(q1_)},
                       {"q2", mlp_shape_json(q2_)},
                       {"input", "concat(obs, (a - mid) / half_range), a in env units"}};
  return p;
}

TensorMap Td3::extra_tensors() const {
  TensorMap t;
  TensorMetadata unused;
  mlp_to_tensors(q1_, t, unused, "q1.");
  mlp_to_tensors(q2_, t, unused, "q2.");
  return t;
}

std::vector<std::string> Td3::stat_names() const {
  return {"losses/critic1_loss", "losses/critic2_loss", "losses/actor_loss", "train/q_mean"};
}

std::vector<double> Td3::take_stats() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> s = {critic_count_ ? q1_loss_sum_ / critic_count_ : nan,
                           critic_count_ ? q2_loss_sum_ / critic_count_ : nan,
                           actor_count_ ? actor_loss_sum_ / actor_count_ : nan,
                           critic_count_ ? q_sum_ / critic_count_ : nan};
  q1_loss_sum_ = q2_loss_sum_ = actor_loss_sum_ = q_sum_ = 0;
  critic_count_ = actor_count_ = 0;
  return s;
}

std::string Td3::non_finite() const {
  if (!std::isfinite(q1_loss_sum_)) return "losses/critic1_loss is";
  if (!std::isfinite(q2_loss_sum_)) return "losses/critic2_loss is";
  if (!std::isfinite(actor_loss_sum_)) return "losses/actor_loss is";
  if (!actor_.params().allFinite()) return "the actor's weights are";
  if (!q1_.params().allFinite() || !q2_.params().allFinite()) return "the critics' weights are";
  return "";
}

void Td3::save_state(TensorMap& t, nlohmann::json& state) const {
  save_net(t, "td3/actor", actor_);
  save_net(t, "td3/actor_target", actor_target_);
  save_net(t, "td3/q1", q1_);
  save_net(t, "td3/q2", q2_);
  save_net(t, "td3/q1_target", q1_target_);
  save_net(t, "td3/q2_target", q2_target_);
  actor_opt_.save_state(t, "td3/actor_adam/");
  q1_opt_.save_state(t, "td3/q1_adam/");
  q2_opt_.save_state(t, "td3/q2_adam/");
  state["updates"] = updates_;
  state["stats"] = {q1_loss_sum_, q2_loss_sum_,  actor_loss_sum_,
                    q_sum_,       critic_count_, actor_count_};
}

void Td3::load_state(const TensorMap& t, const nlohmann::json& state, const std::string& source) {
  load_net(t, "td3/actor", actor_, source);
  load_net(t, "td3/actor_target", actor_target_, source);
  load_net(t, "td3/q1", q1_, source);
  load_net(t, "td3/q2", q2_, source);
  load_net(t, "td3/q1_target", q1_target_, source);
  load_net(t, "td3/q2_target", q2_target_, source);
  actor_opt_.load_state(t, "td3/actor_adam/", source);
  q1_opt_.load_state(t, "td3/q1_adam/", source);
  q2_opt_.load_state(t, "td3/q2_adam/", source);
  updates_ = json_field<int64_t>(state, "updates", source);
  const auto stats = json_field<std::vector<double>>(state, "stats", source);
  if (stats.size() != 6) throw IoError(source + ": td3 state 'stats' must hold 6 numbers");
  q1_loss_sum_ = stats[0];
  q2_loss_sum_ = stats[1];
  actor_loss_sum_ = stats[2];
  q_sum_ = stats[3];
  critic_count_ = static_cast<int>(stats[4]);
  actor_count_ = static_cast<int>(stats[5]);
}

}  // namespace gairl
