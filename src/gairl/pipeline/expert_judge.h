// The simulated trainer's judge built from a task's optimal demonstrator (or CartPole's
// controller), and a measurement of how that judge rates a policy: the share of its steps the
// trainer would call good. `gairl eval --judge` prints it, to choose `feedback.margin` for a task.
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "gairl/feedback/oracle.h"

namespace gairl {

class Policy;

// The oracle the simulated trainer of `env_id` uses. `expert` = "" (the task's optimal
// demonstrator, data/demonstrators/<env>/optimal), a policy folder, or "controller" (CartPole-v1's
// hand-written controller). A DQN expert judges by Q-advantage, any other by action distance.
// ConfigError when the expert belongs to another task.
std::shared_ptr<Oracle> make_expert_oracle(const std::string& env_id, const std::string& expert);

// feedback.margin's default (-1 in the config): the task's judgement_margin in
// envs/task_profile.cc (0 for discrete actions: only the expert's choice is good; 0.25 RMS action
// units for continuous ones). Unknown id: ConfigError.
double default_judgement_margin(const std::string& env_id);

struct JudgeOptions {
  std::string expert;  // as make_expert_oracle
  double margin = -1;  // >= 0, or -1: default_judgement_margin
  double noise = 0;    // std of Gaussian noise added to continuous actions (clipped to the box)
  int episodes = 10;
  uint64_t seed = 0;  // episode i resets with seed + i; the noise draws from Rng(seed)
};

struct JudgeResult {
  int episodes = 0;
  long steps = 0;
  double mean_return = 0;
  double margin = 0;
  double good = 0;  // share of steps with advantage >= -margin
  // Quantiles of the oracle's advantage over the steps (for the distance oracle −RMS distance).
  double p10 = 0, p50 = 0, p90 = 0;
  nlohmann::json to_json() const;
};

// Runs the policy (its evaluation action, plus `noise`) and judges every step as the simulated
// trainer would, without mistakes. ConfigError for noise < 0, noise with discrete actions, a
// negative margin other than -1, or episodes < 1.
JudgeResult judge_policy(const Policy& policy, const JudgeOptions& o);

}  // namespace gairl
