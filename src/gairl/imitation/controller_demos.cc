// The CartPole-v1 controller and its demonstrations.
#include "gairl/imitation/controller_demos.h"

#include <vector>

#include "gairl/envs/registry.h"

namespace gairl {

int cartpole_controller_action(const Vec& o) {
  const float u = 1.0f * o[0] + 1.5f * o[1] + 18.0f * o[2] + 3.0f * o[3];
  return u > 0 ? 1 : 0;
}

void record_discrete_episodes(Env& env, int episodes, uint64_t seed,
                              const std::function<int(const Vec&)>& choose, Dataset& d) {
  for (int e = 0; e < episodes; ++e) {
    Episode ep;
    std::vector<Vec> obs{env.reset(seed + e)};
    std::vector<int> acts;
    for (;;) {
      const int a = choose(obs.back());
      const StepResult r = env.step(Action::discrete(a));
      acts.push_back(a);
      obs.push_back(r.obs);
      ep.rewards.push_back(r.reward);
      ep.terminations.push_back(r.terminated);
      ep.truncations.push_back(r.truncated);
      if (r.terminated || r.truncated) break;
    }
    ep.observations.resize(env.observation_space().flat_dim(), obs.size());
    for (size_t t = 0; t < obs.size(); ++t) ep.observations.col(t) = obs[t];
    ep.actions.resize(1, acts.size());
    for (size_t t = 0; t < acts.size(); ++t) ep.actions(0, t) = static_cast<float>(acts[t]);
    d.episodes.push_back(std::move(ep));
  }
}

Dataset cartpole_controller_demos(int episodes, uint64_t seed) {
  auto env = make_env("CartPole-v1");
  Dataset d;
  d.info.dataset_id = "gairl/CartPole-v1/controller-v0";
  d.info.env_id = env->id();
  d.info.max_episode_steps = env->spec().max_episode_steps;
  d.info.reward_threshold = env->spec().reward_threshold;
  d.info.observation_space = env->observation_space();
  d.info.action_space = env->action_space();
  d.info.algorithm_name = "linear state feedback (hand-written)";
  d.info.description =
      "Hand-written CartPole-v1 controller: push right when x + 1.5 x_dot + 18 theta + 3 "
      "theta_dot > 0.";
  record_discrete_episodes(*env, episodes, seed, cartpole_controller_action, d);
  return d;
}

}  // namespace gairl
