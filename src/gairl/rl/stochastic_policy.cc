// StochasticPolicy: construction, flat parameters, preprocessing and per-step sampling.
#include "gairl/rl/stochastic_policy.h"

#include <fmt/format.h>

#include <cmath>

#include "gairl/core/error.h"
#include "gairl/core/settings.h"

namespace gairl {

void StochasticPolicyConfig::validate(const SettingsContext& c) const {
  c.require(!hidden.empty(), "hidden", "a non-empty list of widths", hidden);
  for (int h : hidden) c.require(h > 0, "hidden", "a list of widths > 0", hidden);
  c.require(std::isfinite(init_log_std), "init_log_std", "finite", init_log_std);
  c.require(output_gain > 0, "output_gain", "> 0", output_gain);
}

StochasticPolicy::StochasticPolicy(const Space& observation_space, const Space& action_space,
                                   const StochasticPolicyConfig& config, Rng& rng)
    : kind_(action_space.is_discrete() ? PolicyKind::kCategorical : PolicyKind::kGaussian),
      obs_space_(observation_space),
      act_space_(action_space),
      normalize_obs_(config.normalize_obs),
      obs_rms_(observation_space.flat_dim()) {
  validate_settings(config, SettingsContext{"policy settings", "", nullptr});
  MlpConfig mc;
  mc.sizes.push_back(observation_space.flat_dim());
  for (int h : config.hidden) mc.sizes.push_back(h);
  mc.sizes.push_back(discrete() ? action_space.n() : action_space.dim());
  mc.hidden = Activation::kTanh;
  mc.output = Activation::kIdentity;
  net_ = Mlp(mc, rng);
  net_.init_layer(net_.num_layers() - 1, InitScheme::kOrthogonal, config.output_gain, rng);
  if (!discrete()) log_std_ = Vec::Constant(out_dim(), static_cast<float>(config.init_log_std));
  x_.resize(obs_dim());
}

void StochasticPolicy::get_params(Vec& out) const {
  out.resize(num_params());
  out.head(net_.num_params()) = net_.params();
  out.tail(log_std_.size()) = log_std_;
}

void StochasticPolicy::set_params(const Vec& p) {
  if (p.size() != num_params())
    throw ShapeError(fmt::format("StochasticPolicy: set_params got {} values, the policy has {}",
                                 p.size(), num_params()));
  net_.params() = p.head(net_.num_params());
  log_std_ = p.tail(log_std_.size());
}

void StochasticPolicy::preprocess(const Mat& X, Mat& out) const {
  if (normalize_obs_)
    obs_rms_.normalize(X, out);
  else
    out = X;
}

const Vec& StochasticPolicy::forward_one(const Vec& obs) {
  if (obs.size() != obs_dim())
    throw ShapeError(fmt::format("StochasticPolicy: observation has {} values, {} expects {}",
                                 obs.size(), obs_space_.describe(), obs_dim()));
  if (normalize_obs_) {
    x_ = (obs - obs_rms_.mean()).cwiseQuotient(obs_rms_.std());
  } else {
    x_ = obs;
  }
  return net_.forward(x_, ws_);
}

int StochasticPolicy::sample(const Vec& obs, Rng& rng, Vec& raw) {
  const Vec& out = forward_one(obs);
  if (discrete()) {
    // Inverse-CDF sampling of softmax(out), max subtracted for stability.
    const float m = out.maxCoeff();
    double total = 0;
    for (Eigen::Index i = 0; i < out.size(); ++i) total += std::exp(double(out[i]) - m);
    const double u = rng.uniform() * total;
    double acc = 0;
    for (Eigen::Index i = 0; i < out.size(); ++i) {
      acc += std::exp(double(out[i]) - m);
      if (u < acc) return static_cast<int>(i);
    }
    return static_cast<int>(out.size() - 1);
  }
  raw.resize(out.size());
  for (Eigen::Index i = 0; i < out.size(); ++i)
    raw[i] = out[i] + std::exp(log_std_[i]) * static_cast<float>(rng.normal());
  return -1;
}

int StochasticPolicy::mode(const Vec& obs, Vec& raw) {
  const Vec& out = forward_one(obs);
  if (discrete()) {
    Eigen::Index best = 0;
    out.maxCoeff(&best);
    return static_cast<int>(best);
  }
  raw = out;
  return -1;
}

}  // namespace gairl
