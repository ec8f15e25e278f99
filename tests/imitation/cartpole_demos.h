// Test helpers: the CartPole controller's demonstrations (imitation/controller_demos.h), the
// shipped datasets, and a deterministic evaluation of a StochasticPolicy.
#pragma once

#include <string>

#include "gairl/core/paths.h"
#include "gairl/envs/registry.h"
#include "gairl/imitation/dataset.h"
#include "gairl/imitation/controller_demos.h"
#include "gairl/rl/stochastic_policy.h"

namespace gairl::testing {

inline Dataset cartpole_demos(int episodes, uint64_t seed) {
  return cartpole_controller_demos(episodes, seed);
}

// The shipped demonstrations data/demos/<env>/<quality> (scripts/make-demonstrators.sh).
inline Dataset shipped_demos(const std::string& env_id, const std::string& quality) {
  auto env = make_env(env_id);
  return read_dataset(find_data("data/demos/" + env_id + "/" + quality), *env);
}

// Mean true return of the policy's evaluation action over n episodes with seeds 1000, 1001, ….
inline double evaluate_mode(StochasticPolicy pi, const std::string& env_id, int n) {
  auto env = make_env(env_id);
  double total = 0;
  Vec raw;
  for (int e = 0; e < n; ++e) {
    Vec obs = env->reset(1000 + e);
    for (;;) {
      const int i = pi.mode(obs, raw);
      const StepResult r = env->step(pi.discrete() ? Action::discrete(i) : Action::box(raw));
      total += r.reward;
      if (r.terminated || r.truncated) break;
      obs = r.obs;
    }
  }
  return total / n;
}

}  // namespace gairl::testing
