// Evaluation with the true reward: mean and standard deviation of the episode return of a policy
// over N episodes, each started from its own seed so that results do not depend on what ran
// before (episode i is reset with seed + i).
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "gairl/core/space.h"
#include "gairl/core/types.h"

namespace gairl {

class Env;
class Policy;

struct EvalResult {
  int episodes = 0;
  double mean = 0;  // mean true return
  double std = 0;   // population standard deviation (ddof = 0, as numpy.std and SB3)
  std::vector<double> returns;
  std::vector<int> lengths;

  // {"episodes", "mean", "std", "returns", "lengths"}; `with_episodes` = false leaves out the
  // per-episode arrays (summary lines).
  nlohmann::json to_json(bool with_episodes = true) const;
};

using ActFn = std::function<Action(const Vec& obs)>;

// Runs `episodes` episodes of `env` with `act` (which must not depend on anything but obs for the
// result to be reproducible). ConfigError for episodes < 1.
EvalResult evaluate(Env& env, const ActFn& act, int episodes, uint64_t seed);
// The policy's evaluation action (Policy::act) on `env`.
EvalResult evaluate(const Policy& policy, Env& env, int episodes, uint64_t seed);
// Makes the policy's own environment (policy.env_id()) and checks its spaces against the policy
// (ConfigError naming both when they differ).
EvalResult evaluate(const Policy& policy, int episodes, uint64_t seed);
// ConfigError naming both when env's spaces are not the policy's.
void check_policy_spaces(const Policy& policy, const Env& env);

// Population mean and std of `values` (0, 0 for none).
std::pair<double, double> mean_std(const std::vector<double>& values);

}  // namespace gairl
