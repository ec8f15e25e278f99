// The expert oracle of the simulated trainer, and rating a policy with it.
#include "gairl/pipeline/expert_judge.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/core/paths.h"
#include "gairl/core/rng.h"
#include "gairl/envs/registry.h"
#include "gairl/envs/task_profile.h"
#include "gairl/imitation/controller_demos.h"
#include "gairl/rl/evaluate.h"
#include "gairl/rl/policy.h"

namespace gairl {

namespace fs = std::filesystem;

std::shared_ptr<Oracle> make_expert_oracle(const std::string& env_id, const std::string& expert) {
  if (expert == "controller") {
    // The hand-written CartPole controller as the expert: good iff the action is its action.
    if (env_id != "CartPole-v1")
      throw ConfigError(
          fmt::format("feedback: expert = \"controller\" is CartPole-v1's, not {}'s", env_id));
    return std::make_shared<ActionDistanceOracle>(
        [](const Vec& obs) { return Action::discrete(cartpole_controller_action(obs)); });
  }
  // The optimal demonstrator (docs/gairl.md): its Q-values when it is a DQN, else its action.
  std::string dir = expert.empty() ? fmt::format("data/demonstrators/{}/optimal", env_id) : expert;
  if (!fs::exists(dir)) dir = find_data(dir).string();
  auto policy = std::make_shared<Policy>(Policy::load(dir));
  if (policy->env_id() != env_id)
    throw ConfigError(fmt::format("feedback: expert {} was trained on {}, not {}", dir,
                                  policy->env_id(), env_id));
  if (policy->kind() == PolicyKind::kQGreedy)
    return std::make_shared<QAdvantageOracle>(QAdvantageOracle::from_q_values(
        [policy](const Vec& obs) -> Vec { return policy->net().forward(policy->net_input(obs)); }));
  return std::make_shared<ActionDistanceOracle>(
      [policy](const Vec& obs) { return policy->act(obs); });
}

double default_judgement_margin(const std::string& env_id) {
  return task_profile(env_id, "feedback.margin").judgement_margin;
}

nlohmann::json JudgeResult::to_json() const {
  return {{"episodes", episodes},
          {"steps", steps},
          {"mean_return", mean_return},
          {"margin", margin},
          {"good", good},
          {"advantage", {{"p10", p10}, {"p50", p50}, {"p90", p90}}}};
}

JudgeResult judge_policy(const Policy& policy, const JudgeOptions& o) {
  if (!(o.margin >= 0 || o.margin == -1))
    throw ConfigError(
        fmt::format("judge: margin must be >= 0 (or -1: the task's default), got {}", o.margin));
  if (!(std::isfinite(o.noise) && o.noise >= 0))
    throw ConfigError(fmt::format("judge: noise must be a finite number >= 0, got {}", o.noise));
  const Space& space = policy.action_space();
  if (o.noise > 0 && space.is_discrete())
    throw ConfigError(fmt::format(
        "judge: noise applies to continuous actions; {} has discrete ones", policy.env_id()));
  auto env = make_env(policy.env_id());
  std::shared_ptr<Oracle> oracle = make_expert_oracle(policy.env_id(), o.expert);
  JudgeResult r;
  r.margin = o.margin >= 0 ? o.margin : default_judgement_margin(policy.env_id());
  std::vector<double> adv;
  Rng rng(o.seed);
  auto act = [&](const Vec& obs) {
    Action a = policy.act(obs);
    if (o.noise > 0)
      for (Eigen::Index i = 0; i < a.values.size(); ++i)
        a.values(i) = static_cast<float>(std::clamp(
            a.values(i) + o.noise * rng.normal(), double(space.low()(i)), double(space.high()(i))));
    adv.push_back(oracle->advantage(obs, a));
    return a;
  };
  const EvalResult e = evaluate(*env, act, o.episodes, o.seed);
  r.episodes = e.episodes;
  r.mean_return = e.mean;
  r.steps = static_cast<long>(adv.size());
  if (adv.empty()) return r;
  r.good = static_cast<double>(
               std::count_if(adv.begin(), adv.end(), [&](double x) { return x >= -r.margin; })) /
           static_cast<double>(adv.size());
  std::sort(adv.begin(), adv.end());
  auto q = [&](double p) {
    return adv[static_cast<size_t>(p * static_cast<double>(adv.size() - 1))];
  };
  r.p10 = q(0.1);
  r.p50 = q(0.5);
  r.p90 = q(0.9);
  return r;
}

}  // namespace gairl
