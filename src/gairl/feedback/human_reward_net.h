// The human reward network H(s, a) of GAIRL (paper, Sec. III: "HRN"): a 2×100 ReLU MLP with an
// N·tanh output trained by RMSprop on the squared error to the human rewards R_h of labelled
// pairs, minibatches drawn from a replay buffer of labelled pairs (B1 in Part 1, B2 in Part 2,
// both seeded with every demonstration pair labelled +1, Algorithm 1 lines 1–2); and
// HumanRewardModel, the RewardModel through which learners read H.
//
// The RewardModel interface is a header-only class of the rl layer (rl/reward_model.h); this file
// uses it without linking the rl library.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gairl/core/rng.h"
#include "gairl/core/setting_limits.h"
#include "gairl/core/space.h"
#include "gairl/core/types.h"
#include "gairl/nn/mlp.h"
#include "gairl/nn/optim.h"
#include "gairl/nn/tensor.h"
#include "gairl/rl/reward_model.h"

namespace gairl {

struct SettingsContext;

struct HumanRewardNetConfig {
  std::vector<int> hidden = {100, 100};  // ReLU hidden widths (paper, Sec. IV-B: 2×100)
  double lr = 1e-3;     // RMSprop step size (the paper names RMSprop, not its rate)
  int batch_size = 64;  // labelled pairs per RMSprop step, drawn uniformly with replacement
  int updates_per_feedback = 20;  // RMSprop steps each time a batch of feedback arrives
  int buffer_size = 100'000;      // capacity of each labelled-pair buffer (B1, B2); oldest
                                  // feedback is overwritten, demonstrations are kept
  template <class V>
  void visit(V& v) {
    v("hidden", hidden, limits::kWidth);
    v("lr", lr, limits::kRate);
    v("batch_size", batch_size, limits::kBatch);
    v("updates_per_feedback", updates_per_feedback, limits::kUpdatesOrZero);
    v("buffer_size", buffer_size, limits::kBuffer);
  }
  void validate(const SettingsContext& c) const;
};

// A replay buffer of labelled pairs (s, flat a, R_h, weight). Demonstration pairs are kept for the
// whole run; feedback pairs live in a ring of `capacity` entries.
class LabelledPairs {
 public:
  LabelledPairs(int obs_dim, int act_dim, int capacity);
  // Every demonstrated pair (obs [obs_dim, N], actions [act_dim, N] as Space::encode gives them)
  // with R_h = +1 and weight 1 (Algorithm 1, lines 1–2). ShapeError on wrong rows.
  void add_demonstrations(const Mat& obs, const Mat& actions);
  // One feedback label; weight in (0, 1] is the credit-assignment share (FeedbackEvent::weight).
  // ShapeError on wrong lengths, ConfigError for a non-finite label or a weight outside (0, 1].
  void add(const Vec& obs, const Vec& action_flat, double label, double weight = 1.0);
  // `n` pairs drawn uniformly with replacement over all stored pairs.
  void sample(int n, Rng& rng, Mat& obs, Mat& actions, Vec& labels, Vec& weights) const;
  int size() const { return demos_ + feedback_size_; }
  int demonstrations() const { return demos_; }
  int feedback() const { return feedback_size_; }
  int obs_dim() const { return obs_dim_; }
  int act_dim() const { return act_dim_; }

  // The feedback pairs (not the demonstrations, which a resumed run adds again) as tensors
  // PREFIX{obs,act,label,weight} plus the ring position, for a checkpoint; load_state restores
  // them into a buffer of the same dimensions and capacity (IoError naming `source` otherwise).
  void save_state(TensorMap& tensors, nlohmann::json& state, const std::string& prefix) const;
  void load_state(const TensorMap& tensors, const nlohmann::json& state, const std::string& prefix,
                  const std::string& source);

 private:
  int obs_dim_, act_dim_, capacity_;
  int demos_ = 0;
  Mat demo_obs_, demo_act_;
  int feedback_size_ = 0, next_ = 0;
  Mat fb_obs_, fb_act_;
  Vec fb_label_, fb_weight_;
};

struct HumanRewardTrainStats {
  int updates = 0;  // RMSprop steps taken
  double loss = 0;  // weighted mean squared error of the last step's minibatch
};

class HumanRewardNet {
 public:
  // `scale` is N of the task (feedback_scale): outputs lie in (−N, N). ConfigError for bad
  // settings or scale < 1.
  HumanRewardNet(const Space& observation_space, const Space& action_space, int scale,
                 const HumanRewardNetConfig& config, uint64_t seed);

  // `updates` RMSprop steps (config.updates_per_feedback when < 0) on minibatches from `pairs`,
  // loss L = Σ w_i (H(s_i, a_i) − R_h,i)² / Σ w_i (the paper's L_hrn with credit weights).
  // InvalidState when `pairs` is empty, ShapeError when its dimensions do not fit.
  HumanRewardTrainStats train(const LabelledPairs& pairs, int updates = -1);

  // H(s, a) per column (actions flat-encoded).
  void predict(const Mat& obs, const Mat& actions, Vec& out) const;
  double predict(const Vec& obs, const Action& a) const;

  LabelledPairs make_buffer() const;  // an empty buffer of this net's dimensions and capacity

  const Mlp& net() const { return net_; }
  const Space& observation_space() const { return obs_space_; }
  const Space& action_space() const { return act_space_; }
  int scale() const { return scale_; }
  int64_t updates() const { return updates_; }
  const HumanRewardNetConfig& config() const { return config_; }

  // Weights, RMSprop state, minibatch RNG and update count, for a checkpoint (tensors under
  // PREFIX); load_state restores them into a net of the same shape (IoError naming `source`).
  void save_state(TensorMap& tensors, nlohmann::json& state, const std::string& prefix) const;
  void load_state(const TensorMap& tensors, const nlohmann::json& state, const std::string& prefix,
                  const std::string& source);

 private:
  void check(const Mat& obs, const Mat& actions, const char* what) const;

  HumanRewardNetConfig config_;
  Space obs_space_, act_space_;
  int scale_;
  Rng rng_;  // minibatch draws
  Mlp net_;
  Rmsprop opt_;
  int64_t updates_ = 0;
  // Scratch.
  mutable Mat x_;
  mutable MlpCache cache_;
  Mat b_obs_, b_act_, dy_, target_;
  Vec b_label_, b_weight_;
};

// H as a reward: a live view of a net that may keep learning (GAIRL's Part 2 reads its current
// values), optionally scaled by a weight (α of c_gairl).
class HumanRewardModel : public RewardModel {
 public:
  explicit HumanRewardModel(const HumanRewardNet& net) : net_(&net) {}
  void reward(const RewardBatch& batch, Vec& out) const override {
    net_->predict(batch.obs, batch.actions, out);
  }
  std::string name() const override { return "H"; }
  const HumanRewardNet& net() const { return *net_; }

 private:
  const HumanRewardNet* net_;
};

}  // namespace gairl
