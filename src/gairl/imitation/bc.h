// Behavioural cloning, the paper's fifth agent: supervised learning of the policy on the
// demonstrated state–action pairs (cross-entropy for Discrete actions; Gaussian negative
// log-likelihood or mean squared error for Box actions) with a held-out split and early stopping.
// The result is a StochasticPolicy saved in the same format as TRPO's, so `gairl eval` loads it.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "gairl/core/setting_limits.h"
#include "gairl/core/setting_names.h"
#include "gairl/imitation/expert_data.h"
#include "gairl/rl/stochastic_policy.h"

namespace gairl {

struct SettingsContext;

// Box actions: "nll" (Gaussian, log-std learnt) or "mse" (mean only; log-std then set to the
// residuals' spread).
enum class BcContinuousLoss { kNll, kMse };
inline SettingNames<BcContinuousLoss> setting_names(BcContinuousLoss) {
  static constexpr SettingName<BcContinuousLoss> names[] = {{BcContinuousLoss::kNll, "nll"},
                                                            {BcContinuousLoss::kMse, "mse"}};
  return names;
}

struct BcConfig {
  StochasticPolicyConfig policy;     // the paper's 2×100 tanh network; observation statistics are
                                     // those of the training pairs
  double lr = 1e-3;                  // Adam step size
  int batch_size = 64;               // pairs per Adam step
  int max_epochs = 300;              // passes over the training pairs at most
  double validation_fraction = 0.2;  // share of pairs held out (drawn at random) for early stopping
  int patience = 20;  // epochs without a better held-out loss before stopping; the best
                      // epoch's parameters are kept
  BcContinuousLoss continuous_loss = BcContinuousLoss::kNll;  // Box actions (see above)

  template <class V>
  void visit(V& v) {
    v("policy", policy);
    v("lr", lr, limits::kRate);
    v("batch_size", batch_size, limits::kBatch);
    v("max_epochs", max_epochs, limits::kEpochs);
    v("validation_fraction", validation_fraction);
    v("patience", patience, limits::kEpochs);
    v("continuous_loss", continuous_loss);
  }
  void validate(const SettingsContext& c) const;
};

struct BcResult {
  int epochs = 0;         // epochs run
  int best_epoch = 0;     // 1-based epoch whose parameters were kept
  double train_loss = 0;  // mean training loss of the best epoch
  double validation_loss =
      0;  // held-out loss of the best epoch (= train loss when nothing held out)
  double validation_accuracy = -1;  // Discrete: share of held-out actions predicted; −1 for Box
  int train_pairs = 0, validation_pairs = 0;
  int64_t updates = 0;  // Adam steps taken
};

class Bc {
 public:
  Bc(const Space& observation_space, const Space& action_space, const BcConfig& config,
     uint64_t seed);
  // Trains on `data` (checked against the spaces: ShapeError naming both). Can be called once.
  BcResult fit(const ExpertData& data);
  // Sees every epoch: (1-based epoch, mean training loss, held-out loss).
  void set_epoch_hook(std::function<void(int, double, double)> f) { on_epoch_ = std::move(f); }
  const StochasticPolicy& policy() const { return pi_; }
  StochasticPolicy& policy() { return pi_; }
  const BcConfig& config() const { return config_; }

 private:
  // fit()'s steps: demonstrations that fit the policy's spaces; observation statistics from the
  // training split; Adam epochs keeping the parameters of the best held-out loss (patience);
  // the held-out greedy accuracy (discrete); σ from the training residuals (continuous MSE).
  void check_demonstrations(const ExpertData& data) const;
  void fit_obs_statistics(const ExpertData& data, const std::vector<int>& train);
  void train_with_early_stopping(const ExpertData& data, std::vector<int>& train,
                                 const std::vector<int>& val, BcResult& res);
  double validation_accuracy(const ExpertData& data, const std::vector<int>& val);
  void fit_residual_spread(const ExpertData& data, const std::vector<int>& train);

  // Mean loss of the current parameters on columns `idx`; writes the gradient when `grad`.
  double loss(const ExpertData& data, const std::vector<int>& idx, size_t begin, size_t end,
              Vec* grad);

  BcConfig config_;
  Rng rng_;
  StochasticPolicy pi_;
  std::function<void(int, double, double)> on_epoch_;
  MlpCache cache_;
  Mat x_, raw_, dout_;
  std::vector<int> labels_;
};

}  // namespace gairl
