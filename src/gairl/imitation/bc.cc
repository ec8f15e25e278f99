// Behavioural cloning: split, minibatch Adam on the likelihood of the expert's actions, early stop.
#include "gairl/imitation/bc.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <span>

#include "gairl/core/error.h"
#include "gairl/core/settings.h"
#include "gairl/nn/losses.h"
#include "gairl/nn/optim.h"

namespace gairl {

void BcConfig::validate(const SettingsContext& c) const {
  c.require(lr > 0 && std::isfinite(lr), "lr", "> 0", lr);
  c.require(batch_size > 0, "batch_size", "> 0", batch_size);
  c.require(max_epochs > 0, "max_epochs", "> 0", max_epochs);
  c.require(validation_fraction >= 0 && validation_fraction < 1, "validation_fraction", "in [0, 1)",
            validation_fraction);
  c.require(patience > 0, "patience", "> 0", patience);
}

Bc::Bc(const Space& observation_space, const Space& action_space, const BcConfig& config,
       uint64_t seed)
    : config_(config), rng_(seed) {
  validate_settings(config_, SettingsContext{"bc settings", "", nullptr});
  Rng init = rng_.split();
  pi_ = StochasticPolicy(observation_space, action_space, config_.policy, init);
}

double Bc::loss(const ExpertData& data, const std::vector<int>& idx, size_t begin, size_t end,
                Vec* grad) {
  const int B = static_cast<int>(end - begin);
  raw_.resize(data.obs.rows(), B);
  for (int k = 0; k < B; ++k) raw_.col(k) = data.obs.col(idx[begin + k]);
  pi_.preprocess(raw_, x_);
  const Mat& out = pi_.net().forward_batch(x_, cache_);
  const Eigen::Index P = pi_.net().num_params();
  double value = 0;
  if (pi_.discrete()) {
    labels_.resize(B);
    for (int k = 0; k < B; ++k) labels_[k] = data.action_index[idx[begin + k]];
    value = cross_entropy_loss(out, std::span<const int>(labels_), grad ? &dout_ : nullptr);
  } else {
    Mat target(out.rows(), B);
    for (int k = 0; k < B; ++k) target.col(k) = data.raw_actions.col(idx[begin + k]);
    if (config_.continuous_loss == BcContinuousLoss::kMse) {
      value = mse_loss(out, target, grad ? &dout_ : nullptr);
      if (grad) grad->tail(pi_.log_std().size()).setZero();  // log-std is not learnt by MSE
    } else {
      const Mat ls = pi_.log_std();
      RowVec logp;
      gaussian_log_prob(out, ls, target, logp);
      value = -logp.mean();
      if (grad) {
        Mat dls;
        const RowVec dlogp = RowVec::Constant(B, -1.0f / static_cast<float>(B));
        gaussian_log_prob_backward(out, ls, target, dlogp, &dout_, &dls);
        grad->tail(ls.rows()) = dls.col(0);
      }
    }
  }
  if (grad) pi_.net().backward_into(cache_, dout_, grad->head(P), GradMode::kOverwrite);
  return value;
}

BcResult Bc::fit(const ExpertData& data) {
  check_demonstrations(data);
  const int N = data.size();
  // A random held-out split: the first validation_fraction of a shuffled order.
  std::vector<int> order(N);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng_.engine());
  const int n_val = std::min(N - 1, static_cast<int>(N * config_.validation_fraction));
  const std::vector<int> val(order.begin(), order.begin() + n_val);
  std::vector<int> train(order.begin() + n_val, order.end());

  if (pi_.normalizes_obs()) fit_obs_statistics(data, train);
  BcResult res;
  res.train_pairs = static_cast<int>(train.size());
  res.validation_pairs = n_val;
  train_with_early_stopping(data, train, val, res);
  if (pi_.discrete() && n_val > 0) res.validation_accuracy = validation_accuracy(data, val);
  if (!pi_.discrete() && config_.continuous_loss == BcContinuousLoss::kMse) fit_residual_spread(data, train);
  return res;
}

void Bc::check_demonstrations(const ExpertData& data) const {
  const Space& os = pi_.observation_space();
  const Space& as = pi_.action_space();
  const bool ok_actions =
      as.is_discrete()
          ? static_cast<int>(data.action_index.size()) == data.size()
          : data.raw_actions.rows() == as.dim() && data.raw_actions.cols() == data.size();
  if (data.obs.rows() != os.flat_dim() || !ok_actions)
    throw ShapeError(fmt::format(
        "bc: demonstrations have {}-value observations and {} actions; the policy expects {} "
        "and {}",
        data.obs.rows(),
        as.is_discrete() ? "index" : std::to_string(data.raw_actions.rows()) + "-value",
        os.describe(), as.describe()));
  const int N = data.size();
  if (N < 2) throw ConfigError(fmt::format("bc: need at least 2 demonstrated pairs (got {})", N));
}

void Bc::fit_obs_statistics(const ExpertData& data, const std::vector<int>& train) {
  Mat obs(data.obs.rows(), train.size());
  for (size_t k = 0; k < train.size(); ++k) obs.col(k) = data.obs.col(train[k]);
  pi_.obs_rms() = RunningMeanStd(pi_.observation_space().flat_dim());
  pi_.obs_rms().update(obs);
}

void Bc::train_with_early_stopping(const ExpertData& data, std::vector<int>& train,
                                   const std::vector<int>& val, BcResult& res) {
  const int n_val = static_cast<int>(val.size());
  AdamConfig ac;
  ac.lr = static_cast<float>(config_.lr);
  Adam adam(pi_.num_params(), ac);
  Vec params, grad(pi_.num_params()), best_params;
  pi_.get_params(params);
  best_params = params;
  double best = std::numeric_limits<double>::infinity();
  int since_best = 0;
  const size_t bs = static_cast<size_t>(config_.batch_size);
  for (int epoch = 1; epoch <= config_.max_epochs; ++epoch) {
    std::shuffle(train.begin(), train.end(), rng_.engine());
    double sum = 0;
    size_t seen = 0;
    for (size_t start = 0; start < train.size(); start += bs) {
      const size_t end = std::min(train.size(), start + bs);
      sum += loss(data, train, start, end, &grad) * static_cast<double>(end - start);
      seen += end - start;
      adam.step(params, grad);
      pi_.set_params(params);
      ++res.updates;
    }
    const double train_loss = sum / static_cast<double>(seen);
    const double val_loss = n_val > 0 ? loss(data, val, 0, val.size(), nullptr) : train_loss;
    res.epochs = epoch;
    if (on_epoch_) on_epoch_(epoch, train_loss, val_loss);
    if (!std::isfinite(val_loss))
      throw InvalidState(
          fmt::format("bc: the held-out loss became {} at epoch {}", val_loss, epoch));
    if (val_loss < best) {
      best = val_loss;
      best_params = params;
      res.best_epoch = epoch;
      res.train_loss = train_loss;
      res.validation_loss = val_loss;
      since_best = 0;
    } else if (++since_best >= config_.patience) {
      break;
    }
  }
  pi_.set_params(best_params);
}

double Bc::validation_accuracy(const ExpertData& data, const std::vector<int>& val) {
  const int n_val = static_cast<int>(val.size());
  raw_.resize(data.obs.rows(), n_val);
  for (int k = 0; k < n_val; ++k) raw_.col(k) = data.obs.col(val[k]);
  pi_.preprocess(raw_, x_);
  const Mat& out = pi_.net().forward_batch(x_, cache_);
  int right = 0;
  for (int k = 0; k < n_val; ++k) {
    Eigen::Index best_a = 0;
    out.col(k).maxCoeff(&best_a);
    right += best_a == data.action_index[val[k]];
  }
  return static_cast<double>(right) / n_val;
}

void Bc::fit_residual_spread(const ExpertData& data, const std::vector<int>& train) {
  // Sampling from an MSE fit uses the spread of its training residuals as σ.
  Mat obs(data.obs.rows(), train.size()), target(pi_.action_space().dim(), train.size());
  for (size_t k = 0; k < train.size(); ++k) {
    obs.col(k) = data.obs.col(train[k]);
    target.col(k) = data.raw_actions.col(train[k]);
  }
  pi_.preprocess(obs, x_);
  const Mat res_m = pi_.net().forward_batch(x_, cache_) - target;
  const Vec rms = (res_m.array().square().rowwise().mean()).sqrt().matrix();
  pi_.log_std() = rms.array().max(1e-3f).log().matrix();
}

}  // namespace gairl
