// gairl eval: the true return of a saved policy folder over N seeded episodes, as one JSON line.
#include <cstdio>
#include <memory>

#include "apps/command.h"
#include "gairl/rl/evaluate.h"
#include "gairl/rl/policy.h"

namespace gairl::app {
namespace {

struct EvalArgs {
  std::string policy_dir;
  int episodes = 10;
  uint64_t seed = 0;
  bool returns = false;
};

const CommandRegistrar kEval(31, [](CLI::App& root) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* cmd = root.add_subcommand(
      "eval",
      "evaluate a policy folder with the true reward; prints {policy, env, episodes, "
      "mean, std}");
  cmd->add_option("POLICY_DIR", a->policy_dir, "policy folder (policy.json + model.safetensors)")
      ->required();
  cmd->add_option("--episodes", a->episodes, "episodes (default 10)")->check(CLI::PositiveNumber);
  cmd->add_option("--seed", a->seed, "seed of the first episode; episode i uses seed + i");
  cmd->add_flag("--returns", a->returns, "also print every episode's return and length");
  cmd->callback([a] {
    const Policy p = Policy::load(a->policy_dir);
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
