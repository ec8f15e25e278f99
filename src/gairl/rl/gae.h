// Generalised advantage estimation (Schulman et al. 2016) over one batch of consecutive steps, and
// the value network V(s) that TRPO fits to the λ-returns with Adam.
#pragma once

#include <cstdint>
#include <vector>

#include "gairl/core/rng.h"
#include "gairl/core/setting_limits.h"
#include "gairl/nn/mlp.h"
#include "gairl/nn/optim.h"

namespace gairl {

struct SettingsContext;

// A_t = Σ_k (γλ)^k δ_{t+k},  δ_t = r_t + γ·(1 − terminated_t)·V(s'_t) − V(s_t)   (GAE, eq. 16)
// The sum stops at the end of an episode (terminated or truncated) and at the end of the batch.
// A truncated episode and the batch's last step bootstrap from V(s'_t); a terminated one does not.
// values[t] = V(s_t), next_values[t] = V(s'_t). `returns` = advantages + values, the λ-returns
// the value net is fitted to. Throws ShapeError when the lengths differ.
void compute_gae(const Vec& rewards, const Vec& values, const Vec& next_values,
                 const std::vector<uint8_t>& terminated, const std::vector<uint8_t>& truncated,
                 double gamma, double lambda, Vec& advantages, Vec& returns);

struct ValueFunctionConfig {
  std::vector<int> hidden = {100, 100};  // tanh MLP, as the policy (paper; baselines' GAIL)
  double lr = 1e-3;                      // Adam step size (baselines' GAIL vf_stepsize)
  int epochs = 5;                        // passes over each batch (baselines' vf_iters)
  int batch_size = 64;                   // minibatch of each Adam step (baselines' TRPO)

  template <class V>
  void visit(V& v) {
    v("hidden", hidden, limits::kWidth);
    v("lr", lr, limits::kRate);
    v("epochs", epochs, limits::kIterationsOrZero);
    v("batch_size", batch_size, limits::kBatch);
  }
  void validate(const SettingsContext& c) const;
};

// V(s) on already-preprocessed (e.g. normalised) inputs, one column per state.
class ValueFunction {
 public:
  ValueFunction() = default;
  ValueFunction(int input_dim, const ValueFunctionConfig& config, Rng& rng);

  // out[j] = V(X.col(j)).
  void predict(const Mat& X, Vec& out) const;
  // `epochs` passes of shuffled minibatches of MSE regression onto `targets`; returns the mean
  // squared error of the last pass (before its steps, as it was measured).
  double fit(const Mat& X, const Vec& targets, Rng& rng);

  Mlp& net() { return net_; }
  const Mlp& net() const { return net_; }

  // Checkpoint state under `prefix` (the network and its Adam moments); load_state throws IoError
  // naming `source` and the tensor when one is missing or has another shape.
  void save_state(TensorMap& t, const std::string& prefix) const;
  void load_state(const TensorMap& t, const std::string& prefix, const std::string& source);

 private:
  ValueFunctionConfig config_;
  Mlp net_;
  Adam adam_{0};
  mutable MlpCache cache_;
  MlpCache fit_cache_;
  Mat mb_x_, mb_y_, pred_, grad_;
  std::vector<int> order_;
};

}  // namespace gairl
