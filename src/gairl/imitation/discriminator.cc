// Discriminator: inputs, the BCE update with entropy bonus, c_gail, accuracies, RewardModel view.
#include "gairl/imitation/discriminator.h"

#include <fmt/format.h>

#include <cmath>

#include "gairl/core/error.h"
#include "gairl/core/settings.h"
#include "gairl/nn/losses.h"

namespace gairl {
namespace {

// Bernoulli entropy of σ(x) in nats, stable for any x: softplus(x) − x·σ(x).
float bernoulli_entropy(float x) {
  const float softplus = std::max(x, 0.0f) + std::log1p(std::exp(-std::abs(x)));
  return softplus - x * sigmoid(x);
}

}  // namespace

void DiscriminatorConfig::validate(const SettingsContext& c) const {
  c.require(!hidden.empty(), "hidden", "a non-empty list of widths", hidden);
  for (int h : hidden) c.require(h > 0, "hidden", "a list of widths > 0", hidden);
  c.require(lr > 0 && std::isfinite(lr), "lr", "> 0", lr);
  c.require(entropy_coef >= 0, "entropy_coef", ">= 0", entropy_coef);
}

Discriminator::Discriminator(const Space& observation_space, const Space& action_space,
                             const DiscriminatorConfig& config, Rng& rng)
    : config_(config),
      obs_space_(observation_space),
      act_space_(action_space),
      obs_rms_(observation_space.flat_dim()) {
  validate_settings(config_, SettingsContext{"discriminator settings", "", nullptr});
  MlpConfig mc;
  mc.sizes.push_back(observation_space.flat_dim() + action_space.flat_dim());
  for (int h : config.hidden) mc.sizes.push_back(h);
  mc.sizes.push_back(1);
  net_ = Mlp(mc, rng);
  AdamConfig ac;
  ac.lr = static_cast<float>(config.lr);
  adam_ = Adam(net_.num_params(), ac);
}

void Discriminator::update_obs_stats(const Mat& obs) {
  if (!config_.normalize_obs) return;
  if (obs.rows() != obs_space_.flat_dim())
    throw ShapeError(fmt::format("discriminator: observations have {} rows, {} has {}", obs.rows(),
                                 obs_space_.describe(), obs_space_.flat_dim()));
  obs_rms_.update(obs);
}

void Discriminator::check(const Mat& obs, const Mat& actions, const char* what) const {
  if (net_.num_layers() == 0) throw InvalidState("discriminator: not initialised");
  if (obs.rows() != obs_space_.flat_dim() || actions.rows() != act_space_.flat_dim() ||
      obs.cols() != actions.cols())
    throw ShapeError(fmt::format(
        "discriminator: {} are {}x{} observations and {}x{} actions; expected {} and {} rows "
        "(observation space {}, action space {}) and one column per pair in both",
        what, obs.rows(), obs.cols(), actions.rows(), actions.cols(), obs_space_.flat_dim(),
        act_space_.flat_dim(), obs_space_.describe(), act_space_.describe()));
}

void Discriminator::build_input(const Mat& obs, const Mat& actions, Mat& input) const {
  const Eigen::Index od = obs.rows(), ad = actions.rows(), B = obs.cols();
  input.resize(od + ad, B);
  if (config_.normalize_obs) {
    obs_rms_.normalize(obs, norm_);
    input.topRows(od) = norm_;
  } else {
    input.topRows(od) = obs;
  }
  input.bottomRows(ad) = actions;
}

DiscriminatorUpdateStats Discriminator::update(const Mat& gen_obs, const Mat& gen_actions,
                                               const Mat& exp_obs, const Mat& exp_actions) {
  check(gen_obs, gen_actions, "generator pairs");
  check(exp_obs, exp_actions, "expert pairs");
  const Eigen::Index B = gen_obs.cols();
  if (exp_obs.cols() != B || B == 0)
    throw ShapeError(
        fmt::format("discriminator: a balanced update needs as many expert as "
                    "generator pairs, at least one (got {} and {})",
                    exp_obs.cols(), B));
  DiscriminatorUpdateStats st;
  Mat gen_in, exp_in;
  build_input(gen_obs, gen_actions, gen_in);
  build_input(exp_obs, exp_actions, exp_in);
  const Mat gen_logits = net_.forward_batch(gen_in, gen_cache_);
  const Mat exp_logits = net_.forward_batch(exp_in, exp_cache_);
  Mat d_gen, d_exp;
  st.generator_loss = bce_with_logits_loss(gen_logits, Mat(Mat::Zero(1, B)), &d_gen);
  st.expert_loss = bce_with_logits_loss(exp_logits, Mat(Mat::Ones(1, B)), &d_exp);
  // Entropy bonus: loss −c·mean H over all 2B outputs; dH/dx = −x·σ(x)(1 − σ(x)).
  const float c = static_cast<float>(config_.entropy_coef);
  double h_sum = 0;
  int exp_right = 0, gen_right = 0;
  for (Eigen::Index j = 0; j < B; ++j) {
    const float xg = gen_logits(0, j), xe = exp_logits(0, j);
    h_sum += bernoulli_entropy(xg) + bernoulli_entropy(xe);
    const float sg = sigmoid(xg), se = sigmoid(xe);
    d_gen(0, j) += c * xg * sg * (1 - sg) / static_cast<float>(2 * B);
    d_exp(0, j) += c * xe * se * (1 - se) / static_cast<float>(2 * B);
    gen_right += xg < 0;
    exp_right += xe > 0;
  }
  st.entropy = h_sum / static_cast<double>(2 * B);
  st.loss = st.generator_loss + st.expert_loss - c * st.entropy;
  st.accuracy.generator = static_cast<double>(gen_right) / B;
  st.accuracy.expert = static_cast<double>(exp_right) / B;
  net_.backward(gen_cache_, d_gen, GradMode::kOverwrite);
  net_.backward(exp_cache_, d_exp, GradMode::kAccumulate);
  adam_.step(net_);
  return st;
}

void Discriminator::logits(const Mat& obs, const Mat& actions, RowVec& out) const {
  check(obs, actions, "pairs");
  build_input(obs, actions, input_);
  out = net_.forward_batch(input_, cache_).row(0);
}

void Discriminator::c_gail(const Mat& obs, const Mat& actions, Vec& out) const {
  RowVec d;
  logits(obs, actions, d);
  out.resize(d.size());
  if (config_.reward == GailReward::kLogit) {
    out = d.transpose();
  } else if (config_.reward == GailReward::kNegative) {
    for (Eigen::Index j = 0; j < d.size(); ++j) out[j] = std::log(sigmoid(d[j]) + 1e-8f);
  } else {
    for (Eigen::Index j = 0; j < d.size(); ++j) out[j] = -std::log(sigmoid(-d[j]) + 1e-8f);
  }
}

DiscriminatorAccuracy Discriminator::accuracy(const Mat& gen_obs, const Mat& gen_actions,
                                              const Mat& exp_obs, const Mat& exp_actions) const {
  DiscriminatorAccuracy a;
  RowVec d;
  if (gen_obs.cols() > 0) {
    logits(gen_obs, gen_actions, d);
    a.generator = (d.array() < 0).cast<double>().mean();
  }
  if (exp_obs.cols() > 0) {
    logits(exp_obs, exp_actions, d);
    a.expert = (d.array() > 0).cast<double>().mean();
  }
  return a;
}

DiscriminatorReward DiscriminatorReward::frozen(Discriminator d) {
  return DiscriminatorReward(std::make_shared<const Discriminator>(std::move(d)));
}

void DiscriminatorReward::reward(const RewardBatch& batch, Vec& out) const {
  d_->c_gail(batch.obs, batch.actions, out);
}

}  // namespace gairl
