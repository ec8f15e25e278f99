// The expert's state–action pairs as GAIL's discriminator and BC consume them: observations and
// the actions' flat encoding (one-hot for Discrete), after checking that the demonstrations were
// recorded on the environment being trained and fit its spaces.
#pragma once

#include <string>

#include "gairl/core/rng.h"
#include "gairl/core/space.h"
#include "gairl/core/types.h"
#include "gairl/imitation/dataset.h"

namespace gairl {

class Env;

struct ExpertData {
  Mat obs;      // [obs_dim, N] observation before each demonstrated step
  Mat actions;  // [act_flat_dim, N] Space::encode of each action (one-hot for Discrete)
  std::vector<int> action_index;  // Discrete: [N] the indices; empty for Box
  Mat raw_actions;                // Box: [act_dim, N] the values as recorded; empty for Discrete
  int episodes = 0;
  double return_mean = 0;  // mean true return of the demonstrated episodes

  int size() const { return static_cast<int>(obs.cols()); }
  // B pairs drawn uniformly with replacement, into obs/actions (resized).
  void sample(int B, Rng& rng, Mat& obs_out, Mat& actions_out) const;
};

// Checks `d` against `env` and flattens it. `source` (the dataset folder or a name) starts every
// message. Refused with a ConfigError naming both sides: another environment ("demos/x: recorded
// on CartPole-v1, not Hopper-v4"), other spaces, observations or actions of the wrong length
// ("observation has 11 values, Hopper-v4 expects 17"), a Discrete action outside 0 … n−1,
// non-finite values, or no steps at all.
ExpertData expert_data(const Dataset& d, const Env& env, const std::string& source);

}  // namespace gairl
