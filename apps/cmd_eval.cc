// gairl eval: the true return of a saved policy folder over N seeded episodes, as one JSON line;
// with --judge, also how the simulated trainer's judge rates its steps.
#include <cstdio>
#include <memory>

#include "apps/command.h"
#include "gairl/core/error.h"
#include "gairl/core/setting_limits.h"
#include "gairl/pipeline/expert_judge.h"
#include "gairl/rl/evaluate.h"
#include "gairl/rl/policy.h"

namespace gairl::app {
namespace {

struct EvalArgs {
  std::string policy_dir;
  int episodes = 10;
  uint64_t seed = 0;
  bool returns = false;
  std::string judge;  // "" = no judging; "optimal" = the task's optimal demonstrator
  double margin = -1;
  double noise = 0;
};

const CommandRegistrar kEval(31, [](CLI::App& root) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* cmd = root.add_subcommand(
      "eval",
      "evaluate a policy folder with the true reward; prints {policy, env, episodes, "
      "mean, std}");
  cmd->add_option("POLICY_DIR", a->policy_dir, "policy folder (policy.json + model.safetensors)")
      ->required();
  cmd->add_option("--episodes", a->episodes, "episodes (default 10)")
      ->check(CLI::Range(static_cast<int>(limits::kEpisodes.min),
                         static_cast<int>(limits::kEpisodes.max)));
  cmd->add_option("--seed", a->seed, "seed of the first episode; episode i uses seed + i");
  cmd->add_flag("--returns", a->returns, "also print every episode's return and length");
  cmd->add_option("--judge", a->judge,
                  "also rate every step as the simulated trainer would: \"optimal\" (the task's "
                  "optimal demonstrator), a policy folder, or \"controller\" (CartPole); adds "
                  "\"judged\": {good (share of good steps), advantage quantiles, …}");
  cmd->add_option("--margin", a->margin,
                  "with --judge: good iff advantage >= -margin (default: the trainer's, 0 for "
                  "discrete actions, 0.25 for continuous)");
  cmd->add_option("--noise", a->noise,
                  "with --judge: std of Gaussian noise added to continuous actions (TD3 explores "
                  "with 0.1)");
  cmd->callback([a] {
    const Policy p = Policy::load(a->policy_dir);
    if (!a->judge.empty()) {
      JudgeOptions o;
      o.expert = a->judge == "optimal" ? "" : a->judge;
      o.margin = a->margin;
      o.noise = a->noise;
      o.episodes = a->episodes;
      o.seed = a->seed;
      const JudgeResult j = judge_policy(p, o);
      nlohmann::json line = {{"policy", a->policy_dir},
                             {"env", p.env_id()},
                             {"judge", a->judge},
                             {"noise", a->noise},
                             {"judged", j.to_json()}};
      std::printf("%s\n", line.dump().c_str());
      return;
    }
    if (a->margin != -1 || a->noise != 0)
      throw ConfigError("gairl eval: --margin and --noise need --judge");
    const EvalResult r = evaluate(p, a->episodes, a->seed);
    nlohmann::json line = {{"policy", a->policy_dir},
                           {"env", p.env_id()},
                           {"episodes", r.episodes},
                           {"mean", r.mean},
                           {"std", r.std}};
    if (a->returns) {
      line["returns"] = r.returns;
      line["lengths"] = r.lengths;
    }
    std::printf("%s\n", line.dump().c_str());
  });
});

}  // namespace
}  // namespace gairl::app
