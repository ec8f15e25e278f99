// Evaluation episodes with the true reward.
#include "gairl/rl/evaluate.h"

#include <fmt/format.h>

#include <cmath>

#include "gairl/core/error.h"
#include "gairl/envs/env.h"
#include "gairl/envs/registry.h"
#include "gairl/rl/policy.h"

namespace gairl {

nlohmann::json EvalResult::to_json(bool with_episodes) const {
  nlohmann::json j = {{"episodes", episodes}, {"mean", mean}, {"std", std}};
  if (with_episodes) {
    j["returns"] = returns;
    j["lengths"] = lengths;
  }
  return j;
}

std::pair<double, double> mean_std(const std::vector<double>& values) {
  if (values.empty()) return {0.0, 0.0};
  double sum = 0;
  for (double v : values) sum += v;
  const double mean = sum / static_cast<double>(values.size());
  double sq = 0;
  for (double v : values) sq += (v - mean) * (v - mean);
  return {mean, std::sqrt(sq / static_cast<double>(values.size()))};
}

EvalResult evaluate(Env& env, const ActFn& act, int episodes, uint64_t seed) {
  if (episodes < 1)
    throw ConfigError(fmt::format("evaluation needs at least one episode (got {})", episodes));
  EvalResult r;
  r.episodes = episodes;
  for (int e = 0; e < episodes; ++e) {
    Vec obs = env.reset(seed + static_cast<uint64_t>(e));
    double ret = 0;
    int len = 0;
    for (;;) {
      StepResult s = env.step(act(obs));
      ret += s.reward;
      ++len;
      if (s.terminated || s.truncated) break;
      obs = std::move(s.obs);
    }
    r.returns.push_back(ret);
    r.lengths.push_back(len);
  }
  std::tie(r.mean, r.std) = mean_std(r.returns);
  return r;
}

EvalResult evaluate(const Policy& policy, Env& env, int episodes, uint64_t seed) {
  return evaluate(
      env, [&](const Vec& obs) { return policy.act(obs); }, episodes, seed);
}

void check_policy_spaces(const Policy& policy, const Env& env) {
  if (!(env.observation_space() == policy.observation_space()) ||
      !(env.action_space() == policy.action_space()))
    throw ConfigError(fmt::format(
        "policy spaces {} → {} do not match {}'s {} → {}", policy.observation_space().describe(),
        policy.action_space().describe(), env.id(), env.observation_space().describe(),
        env.action_space().describe()));
}

EvalResult evaluate(const Policy& policy, int episodes, uint64_t seed) {
  std::unique_ptr<Env> env = make_env(policy.env_id());
  check_policy_spaces(policy, *env);
  return evaluate(policy, *env, episodes, seed);
}

}  // namespace gairl
