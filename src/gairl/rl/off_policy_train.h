// `gairl train --algo dqn|td3`: a configuration file (or the defaults) plus command-line values
// → a run folder with monitor.csv, progress.csv, checkpoints, the final policy and summary.json;
// and `--resume DIR`, which continues from DIR/checkpoint.safetensors to the same numbers an
// uninterrupted run gives.
//
// Configuration file (every key optional; unknown keys are errors naming the key):
//   algo = "dqn"            # must match --algo when given
//   env = "CartPole-v1"
//   seed = 0
//   [loop]  OffPolicyConfig (rl/off_policy.h)
//   [dqn] / [td3]  DqnConfig / Td3Config, with [dqn.net], [td3.actor], [td3.critic]
//   [run]   RunConfig below
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "gairl/core/setting_limits.h"
#include "gairl/rl/dqn.h"
#include "gairl/rl/off_policy.h"
#include "gairl/rl/td3.h"
#include "gairl/rl/trainers.h"

namespace gairl {

struct SettingsContext;

// How a run records itself.
struct RunConfig {
  int64_t checkpoint_freq = 50'000;  // env steps between training checkpoints; 0: at the end only
  bool keep_checkpoints = false;     // also keep every checkpoint as checkpoints/step_N.safetensors
  bool save_eval_policies = false;   // save the policy of every evaluation as evals/step_N/
  double progress_interval = 0.25;   // seconds between redraws of the progress line

  template <class V>
  void visit(V& v) {
    v("checkpoint_freq", checkpoint_freq, limits::kStepsOrZero);
    v("keep_checkpoints", keep_checkpoints);
    v("save_eval_policies", save_eval_policies);
    v("progress_interval", progress_interval);
  }
  void validate(const SettingsContext& c) const;
};

// The whole file of one off-policy algorithm; Agent is DqnConfig or Td3Config.
template <class Agent>
struct OffPolicyRunConfig {
  std::string algo = Agent::kSection;  // "dqn" / "td3"
  std::string env = "";                // task id (--env overrides); required somewhere
  int64_t seed = 0;                    // the run's seed (--seed overrides)
  OffPolicyConfig loop;
  Agent agent;
  RunConfig run;

  template <class V>
  void visit(V& v) {
    v("algo", algo);
    v("env", env);
    v("seed", seed, limits::kSeed);
    v("loop", loop);
    v(Agent::kSection, agent);
    v("run", run);
  }
  void validate(const SettingsContext& c) const;
};
using DqnRunConfig = OffPolicyRunConfig<DqnConfig>;
using Td3RunConfig = OffPolicyRunConfig<Td3Config>;

// The replay capacity for a run of `loop`: the agent's `buffer_size`, but never more slots than the
// run can fill (a 10^6 default need not be allocated for 10^5 steps). The numbers are those of the
// uncapped buffer: where the cap applies, the buffer never wraps. `gairl train` and the GAIRL
// run's Part 2 agents (pipeline/part2.cc) size their buffers with it.
int replay_capacity(int buffer_size, const OffPolicyConfig& loop);

// The trainers registered as "dqn" and "td3".
TrainResult train_dqn(const TrainRequest& req);
TrainResult train_td3(const TrainRequest& req);

}  // namespace gairl
