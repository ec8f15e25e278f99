// StochasticPolicy: the policy TRPO trains and BC fits — a categorical distribution over the
// logits of an MLP for Discrete actions, or a diagonal Gaussian around the MLP's output with a
// state-independent learnt log-std for Box actions — on optionally running-normalised
// observations; per-step sampling without allocation, and conversion to the saved Policy format.
#pragma once

#include <string>
#include <vector>

#include "gairl/core/rng.h"
#include "gairl/core/setting_limits.h"
#include "gairl/core/space.h"
#include "gairl/nn/mlp.h"
#include "gairl/rl/policy.h"
#include "gairl/rl/running_mean_std.h"

namespace gairl {

struct SettingsContext;

struct StochasticPolicyConfig {
  std::vector<int> hidden = {100, 100};  // hidden widths, tanh between (paper, Sec. IV-B)
  bool normalize_obs = true;  // running mean/std of observations before the net (baselines'
                              // MlpPolicy does this); saved with the policy
  double init_log_std = 0.0;  // Gaussian: initial log σ of every action dimension (σ = 1)
  double output_gain = 0.01;  // orthogonal-init gain of the output layer: near-uniform logits /
                              // near-zero means at the start, so early exploration is unbiased

  template <class V>
  void visit(V& v) {
    v("hidden", hidden, limits::kWidth);
    v("normalize_obs", normalize_obs);
    v("init_log_std", init_log_std);
    v("output_gain", output_gain);
  }
  void validate(const SettingsContext& c) const;
};

class StochasticPolicy {
 public:
  StochasticPolicy() = default;
  // Throws ConfigError for an empty or non-positive hidden width.
  StochasticPolicy(const Space& observation_space, const Space& action_space,
                   const StochasticPolicyConfig& config, Rng& rng);

  PolicyKind kind() const { return kind_; }
  bool discrete() const { return kind_ == PolicyKind::kCategorical; }
  const Space& observation_space() const { return obs_space_; }
  const Space& action_space() const { return act_space_; }
  int obs_dim() const { return obs_space_.dim(); }
  // Width of the network's output: classes (categorical) or action dimensions (Gaussian).
  int out_dim() const { return net_.output_size(); }

  Mlp& net() { return net_; }
  const Mlp& net() const { return net_; }
  // Gaussian: log σ per action dimension ([out_dim]); empty for categorical.
  Vec& log_std() { return log_std_; }
  const Vec& log_std() const { return log_std_; }
  bool normalizes_obs() const { return normalize_obs_; }
  RunningMeanStd& obs_rms() { return obs_rms_; }
  const RunningMeanStd& obs_rms() const { return obs_rms_; }

  // The trainable parameters as one flat vector: the network's params() then log_std (Gaussian).
  Eigen::Index num_params() const { return net_.num_params() + log_std_.size(); }
  void get_params(Vec& out) const;
  void set_params(const Vec& p);  // ShapeError stating both sizes on a wrong length

  // out = the network input for raw observations X (normalised when enabled).
  void preprocess(const Mat& X, Mat& out) const;

  // Per step, allocation-free after the first call. Categorical: returns the sampled index and
  // leaves `raw` untouched. Gaussian: writes the unclipped sample (what log-probabilities are of)
  // into `raw` ([out_dim]) and returns -1.
  int sample(const Vec& obs, Rng& rng, Vec& raw);
  // The evaluation action: argmax of the logits, or the Gaussian mean.
  int mode(const Vec& obs, Vec& raw);

  // The saved form (policy.h). `algo` and `env_id` are recorded in policy.json.
  Policy to_policy(const std::string& algo, const std::string& env_id) const;
  // Checkpoint state under `prefix`: parameters, log-std and the observation statistics in full
  // precision. load_state throws IoError naming `source` and the tensor on a missing or
  // misshapen one.
  void save_state(TensorMap& t, const std::string& prefix) const;
  void load_state(const TensorMap& t, const std::string& prefix, const std::string& source);
  // Inverse of to_policy for categorical and Gaussian policies (ConfigError for other kinds).
  static StochasticPolicy from_policy(const Policy& p);

 private:
  const Vec& forward_one(const Vec& obs);

  PolicyKind kind_ = PolicyKind::kCategorical;
  Space obs_space_ = Space::discrete(1), act_space_ = Space::discrete(1);
  Mlp net_;
  Vec log_std_;
  bool normalize_obs_ = false;
  RunningMeanStd obs_rms_;
  // Per-step scratch.
  MlpWorkspace ws_;
  Vec x_;
};

}  // namespace gairl
