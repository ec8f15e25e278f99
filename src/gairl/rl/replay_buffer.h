// The replay buffer of the off-policy learners: a ring of transitions (obs, flat action, true
// reward, next_obs, terminated, truncated) with uniform sampling from the run's Rng, and its
// contents as named tensors for training checkpoints.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gairl/core/rng.h"
#include "gairl/core/types.h"
#include "gairl/nn/tensor.h"

namespace gairl {

// A sampled minibatch, one column per transition. `reward` is what the learner optimises: the
// loop fills it from its RewardModel after sampling (relabelling), so a reward model that keeps
// learning always gives its current values.
struct TransitionBatch {
  Mat obs;                   // [obs_dim, B]
  Mat actions;               // [act_flat_dim, B], Space::encode of the action taken
  Mat next_obs;              // [obs_dim, B], the observation the step returned (also at an end)
  Vec env_reward;            // [B] the true reward stored with the transition
  Vec terminated;            // [B] 1 where the MDP ended after the step: no bootstrap
  Vec truncated;             // [B] 1 where the time limit ended the episode: still bootstrap
  Vec reward;                // [B] the learner's reward (RewardModel output)
  std::vector<int> indices;  // buffer slots the columns came from

  int size() const { return static_cast<int>(obs.cols()); }
};

class ReplayBuffer {
 public:
  // Throws ConfigError for a capacity or a dimension < 1.
  ReplayBuffer(int capacity, int obs_dim, int act_dim);

  // Stores one transition, overwriting the oldest once full. `action` holds act_dim values.
  void add(const Vec& obs, const float* action, double env_reward, const Vec& next_obs,
           bool terminated, bool truncated);
  // Adds every transition `other` holds, oldest first (as if they were added here in the order
  // they were added there). ShapeError when its dimensions differ.
  void append(const ReplayBuffer& other);

  // `n` transitions drawn uniformly with replacement from the filled slots (as SB3 samples),
  // into `out` (resized on the first call only). InvalidState when the buffer is empty.
  void sample(int n, Rng& rng, TransitionBatch& out) const;
  // Copies the given slots into `out` (tests and diagnostics).
  void gather(const std::vector<int>& slots, TransitionBatch& out) const;

  int size() const { return size_; }
  int capacity() const { return capacity_; }
  int obs_dim() const { return static_cast<int>(obs_.rows()); }
  int act_dim() const { return static_cast<int>(act_.rows()); }
  int64_t total_added() const { return total_added_; }
  int next_slot() const { return next_; }

  // Adds prefix+"obs", "actions", "next_obs", "rewards", "terminated", "truncated" (the filled
  // slots only) and prefix+"cursor" (I64 [next, size, total_added]) to `out`.
  void save(TensorMap& out, const std::string& prefix) const;
  // Restores what save() wrote into a buffer of the same capacity and dimensions; IoError naming
  // `source` and the tensor for anything missing or misshapen.
  void load(const TensorMap& in, const std::string& prefix, const std::string& source);

 private:
  int capacity_;
  int size_ = 0;
  int next_ = 0;
  int64_t total_added_ = 0;
  Mat obs_, act_, next_obs_;  // one column per slot
  Vec reward_, terminated_, truncated_;
};

}  // namespace gairl
