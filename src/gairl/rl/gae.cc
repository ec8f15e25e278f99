// GAE over a batch and the value network's Adam regression.
#include "gairl/rl/gae.h"

#include <fmt/format.h>

#include <algorithm>

#include "gairl/core/error.h"
#include "gairl/core/settings.h"
#include "gairl/nn/losses.h"

namespace gairl {

void compute_gae(const Vec& rewards, const Vec& values, const Vec& next_values,
                 const std::vector<uint8_t>& terminated, const std::vector<uint8_t>& truncated,
                 double gamma, double lambda, Vec& advantages, Vec& returns) {
  const Eigen::Index T = rewards.size();
  if (values.size() != T || next_values.size() != T ||
      static_cast<Eigen::Index>(terminated.size()) != T ||
      static_cast<Eigen::Index>(truncated.size()) != T)
    throw ShapeError(
        fmt::format("compute_gae: {} rewards, {} values, {} next values, {} "
                    "terminated and {} truncated flags; all must be equal",
                    T, values.size(), next_values.size(), terminated.size(), truncated.size()));
  advantages.resize(T);
  double next_adv = 0;
  for (Eigen::Index t = T - 1; t >= 0; --t) {
    const bool term = terminated[t] != 0;
    const bool episode_end = term || truncated[t] != 0 || t == T - 1;
    const double delta =
        rewards[t] + (term ? 0.0 : gamma * next_values[t]) - static_cast<double>(values[t]);
    const double adv = delta + (episode_end ? 0.0 : gamma * lambda * next_adv);
    advantages[t] = static_cast<float>(adv);
    next_adv = adv;
  }
  returns = advantages + values;
}

void ValueFunctionConfig::validate(const SettingsContext& c) const {
  c.require(!hidden.empty(), "hidden", "a non-empty list of widths", hidden);
  for (int h : hidden) c.require(h > 0, "hidden", "a list of widths > 0", hidden);
  c.require(lr > 0, "lr", "> 0", lr);
  c.require(epochs >= 0, "epochs", ">= 0", epochs);
  c.require(batch_size > 0, "batch_size", "> 0", batch_size);
}

ValueFunction::ValueFunction(int input_dim, const ValueFunctionConfig& config, Rng& rng)
    : config_(config) {
  validate_settings(config, SettingsContext{"value function settings", "", nullptr});
  MlpConfig mc;
  mc.sizes.push_back(input_dim);
  for (int h : config.hidden) mc.sizes.push_back(h);
  mc.sizes.push_back(1);
  net_ = Mlp(mc, rng);
  AdamConfig ac;
  ac.lr = static_cast<float>(config.lr);
  adam_ = Adam(net_.num_params(), ac);
}

void ValueFunction::predict(const Mat& X, Vec& out) const {
  out = net_.forward_batch(X, cache_).row(0).transpose();
}

double ValueFunction::fit(const Mat& X, const Vec& targets, Rng& rng) {
  const int n = static_cast<int>(X.cols());
  if (targets.size() != n)
    throw ShapeError(
        fmt::format("ValueFunction::fit: {} inputs but {} targets", n, targets.size()));
  if (n == 0 || config_.epochs == 0) return 0.0;
  order_.resize(n);
  for (int i = 0; i < n; ++i) order_[i] = i;
  const int bs = std::min(config_.batch_size, n);
  double last = 0;
  for (int epoch = 0; epoch < config_.epochs; ++epoch) {
    std::shuffle(order_.begin(), order_.end(), rng.engine());
    double sum = 0;
    int batches = 0;
    // Full minibatches only (a short remainder would weigh its few samples more).
    for (int start = 0; start + bs <= n; start += bs) {
      mb_x_.resize(X.rows(), bs);
      mb_y_.resize(1, bs);
      for (int k = 0; k < bs; ++k) {
        mb_x_.col(k) = X.col(order_[start + k]);
        mb_y_(0, k) = targets[order_[start + k]];
      }
      pred_ = net_.forward_batch(mb_x_, fit_cache_);
      sum += mse_loss(pred_, mb_y_, &grad_);
      ++batches;
      net_.backward(fit_cache_, grad_);
      adam_.step(net_);
    }
    last = batches ? sum / batches : 0.0;
  }
  return last;
}

}  // namespace gairl
