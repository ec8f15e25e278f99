// The GAIL discriminator D(s, a) (Ho & Ermon 2016; the paper's Algorithm 1, Part 1): an MLP on
// the (optionally running-normalised) observation concatenated with the action's flat encoding
// (one-hot for Discrete actions), trained with Adam on binary cross-entropy between balanced
// batches of generator and expert pairs; the reward c_gail it defines; its accuracies; and
// DiscriminatorReward, the RewardModel through which TRPO, DQN and TD3 optimise c_gail.
//
// Label convention (the one place it is stated): D(s, a) is a logit and σ(D(s, a)) is the
// probability that the pair came from the EXPERT; expert pairs have label 1, generator pairs
// label 0. The paper's D ∈ (0, 1) in Eq. (5) is the probability of "agent", i.e. σ(−D(s, a)), so
// its loss −(E_τi[log D] + E_τE[log(1 − D)]) is exactly this binary cross-entropy, and its cost
//   c_gail(s, a) = −log(σ(−D(s, a)) + 1e−8)        (paper, Eq. 7; DiscriminatorConfig::reward
//                                                   offers two other forms)
// is large where D believes the pair is expert-like (σ(−D) → 0) and near 0 where it is sure the
// pair is the generator's. Expert accuracy: share of expert pairs with σ(D) > ½; generator
// accuracy: share of generator pairs with σ(D) < ½ (as OpenAI baselines' GAIL logs them).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "gairl/core/rng.h"
#include "gairl/core/setting_limits.h"
#include "gairl/core/setting_names.h"
#include "gairl/core/space.h"
#include "gairl/nn/mlp.h"
#include "gairl/nn/optim.h"
#include "gairl/rl/reward_model.h"
#include "gairl/rl/running_mean_std.h"

namespace gairl {

struct SettingsContext;

// The reward c_gail D defines (docs/gairl.md, "GAIL's reward"):
//   "paper"     −log(σ(−D) + 1e−8) ≥ 0, Eq. 7 (a survival bonus);
//   "logit"     D = log σ(D) − log σ(−D), signed (AIRL's form);
//   "negative"  log(σ(D) + 1e−8) ≤ 0 (a survival penalty).
enum class GailReward { kPaper, kLogit, kNegative };
inline SettingNames<GailReward> setting_names(GailReward) {
  static constexpr SettingName<GailReward> names[] = {{GailReward::kPaper, "paper"},
                                                      {GailReward::kLogit, "logit"},
                                                      {GailReward::kNegative, "negative"}};
  return names;
}

struct DiscriminatorConfig {
  std::vector<int> hidden = {100, 100};  // tanh MLP, the policy's architecture (paper, Sec. IV-B)
  double lr = 3e-4;                      // Adam step size (baselines' GAIL d_stepsize)
  double entropy_coef = 1e-3;  // weight of the Bernoulli entropy bonus on D's outputs, which keeps
                               // D from becoming over-confident (baselines' adversary_entcoeff);
                               // 0 = off
  bool normalize_obs = true;   // running mean/std of the observations of both sources before the
                               // net (baselines' GAIL); actions are used as encoded
  GailReward reward = GailReward::kPaper;  // the reward c_gail D defines (see GailReward)

  template <class V>
  void visit(V& v) {
    v("hidden", hidden, limits::kWidth);
    v("lr", lr, limits::kRate);
    v("entropy_coef", entropy_coef);
    v("normalize_obs", normalize_obs);
    v("reward", reward);
  }
  void validate(const SettingsContext& c) const;
};

// Accuracies of D on one set of generator and expert pairs.
struct DiscriminatorAccuracy {
  double expert = 0;     // share of expert pairs classified expert (σ(D) > ½)
  double generator = 0;  // share of generator pairs classified generator (σ(D) < ½)
};

struct DiscriminatorUpdateStats {
  double loss = 0;  // BCE(generator → 0) + BCE(expert → 1) − entropy_coef·mean entropy
  double expert_loss = 0;  // mean BCE of the expert pairs
  double generator_loss = 0;
  double entropy = 0;              // mean Bernoulli entropy of σ(D) over both batches, nats
  DiscriminatorAccuracy accuracy;  // on this batch, before the step
};

class Discriminator {
 public:
  Discriminator() = default;
  // Throws ConfigError for bad settings.
  Discriminator(const Space& observation_space, const Space& action_space,
                const DiscriminatorConfig& config, Rng& rng);

  const Space& observation_space() const { return obs_space_; }
  const Space& action_space() const { return act_space_; }
  const DiscriminatorConfig& config() const { return config_; }
  const Mlp& net() const { return net_; }
  Mlp& net() { return net_; }
  const RunningMeanStd& obs_rms() const { return obs_rms_; }

  // Adds observations to the normalisation statistics (no-op when normalisation is off).
  void update_obs_stats(const Mat& obs);

  // One Adam step on a balanced batch: generator pairs (obs [obs_dim, B], actions [act_flat, B] as
  // Space::encode gives them) against as many expert pairs. ShapeError stating the shapes when
  // they do not fit the spaces or the two batch sizes differ.
  DiscriminatorUpdateStats update(const Mat& gen_obs, const Mat& gen_actions, const Mat& exp_obs,
                                  const Mat& exp_actions);

  // D(s, a) per column.
  void logits(const Mat& obs, const Mat& actions, RowVec& out) const;
  // c_gail(s, a) per column: −log(σ(−D(s, a)) + 1e−8) (the paper's), or the form that
  // DiscriminatorConfig::reward names.
  void c_gail(const Mat& obs, const Mat& actions, Vec& out) const;
  DiscriminatorAccuracy accuracy(const Mat& gen_obs, const Mat& gen_actions, const Mat& exp_obs,
                                 const Mat& exp_actions) const;

  // A folder with discriminator.json (spaces, settings, network shape) and
  // discriminator.safetensors (the network as an nn.Sequential, plus obs_mean, obs_var and
  // obs_count). Written under temporary names, then renamed.
  void save(const std::filesystem::path& dir) const;
  // Throws IoError naming the file and the field for a missing or malformed folder.
  static Discriminator load(const std::filesystem::path& dir);
  // Checkpoint state under `prefix`: the network, its Adam moments and the observation
  // statistics in full precision. load_state throws IoError naming `source` and the tensor when
  // one is missing or has another shape.
  void save_state(TensorMap& t, const std::string& prefix) const;
  void load_state(const TensorMap& t, const std::string& prefix, const std::string& source);

 private:
  void check(const Mat& obs, const Mat& actions, const char* what) const;
  // input_ = [normalised obs; actions].
  void build_input(const Mat& obs, const Mat& actions, Mat& input) const;

  DiscriminatorConfig config_;
  Space obs_space_ = Space::discrete(1), act_space_ = Space::discrete(1);
  Mlp net_;
  Adam adam_{0};
  RunningMeanStd obs_rms_;
  // Scratch (const evaluation reuses it: one thread at a time per discriminator).
  mutable Mat input_, norm_;
  mutable MlpCache cache_;
  MlpCache gen_cache_, exp_cache_;
};

// c_gail as a RewardModel. Either a live view of a discriminator that keeps training (GAIL's
// policy updates read D_{i+1}) or a frozen copy that it owns (GAIRL's Part 2).
class DiscriminatorReward : public RewardModel {
 public:
  explicit DiscriminatorReward(const Discriminator& live) : d_(&live) {}
  static DiscriminatorReward frozen(Discriminator d);

  void reward(const RewardBatch& batch, Vec& out) const override;
  std::string name() const override { return "c_gail"; }
  const Discriminator& discriminator() const { return *d_; }

 private:
  DiscriminatorReward(std::shared_ptr<const Discriminator> owned)
      : owned_(std::move(owned)), d_(owned_.get()) {}
  std::shared_ptr<const Discriminator> owned_;
  const Discriminator* d_;
};

}  // namespace gairl
