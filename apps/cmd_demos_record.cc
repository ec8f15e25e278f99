// gairl demos record: runs a saved policy (its evaluation action) for N seeded episodes and
// writes them as a Minari-layout demonstration dataset (imitation/dataset.h).
#include <fmt/format.h>

#include <cstdio>
#include <memory>

#include "apps/command.h"
#include "gairl/core/error.h"
#include "gairl/envs/env.h"
#include "gairl/envs/registry.h"
#include "gairl/imitation/dataset.h"
#include "gairl/rl/policy.h"

namespace gairl::app {
namespace {

struct RecordArgs {
  std::string policy_dir;
  std::string out;
  int episodes = 10;
  uint64_t seed = 0;
  std::string quality;
  std::string dataset_id;
  int max_steps = 0;
};

// max_steps > 0 ends the episode there, marked truncated (the paper's ~200-pair demonstrations).
Episode record_episode(const Policy& p, Env& env, uint64_t seed, int max_steps) {
  const int obs_dim = env.observation_space().flat_dim();
  const Space& as = env.action_space();
  std::vector<Vec> obs = {env.reset(seed)};
  std::vector<Action> acts;
  Episode e;
  for (;;) {
    Action a = p.act(obs.back());
    StepResult s = env.step(a);
    acts.push_back(std::move(a));
    e.rewards.push_back(s.reward);
    e.terminations.push_back(s.terminated ? 1 : 0);
    const bool cut = max_steps > 0 && static_cast<int>(acts.size()) >= max_steps;
    e.truncations.push_back(s.truncated || (cut && !s.terminated) ? 1 : 0);
    obs.push_back(std::move(s.obs));
    if (s.terminated || s.truncated || cut) break;
  }
  const auto T = static_cast<Eigen::Index>(acts.size());
  e.observations.resize(obs_dim, T + 1);
  for (Eigen::Index t = 0; t <= T; ++t) e.observations.col(t) = obs[t];
  e.actions.resize(as.is_discrete() ? 1 : as.dim(), T);
  for (Eigen::Index t = 0; t < T; ++t) {
    if (as.is_discrete())
      e.actions(0, t) = static_cast<float>(acts[t].index);
    else
      e.actions.col(t) = acts[t].values;
  }
  return e;
}

void run_record(const RecordArgs& a) {
  const Policy p = Policy::load(a.policy_dir);
  std::unique_ptr<Env> env = make_env(p.env_id());
  if (!(env->observation_space() == p.observation_space()) ||
      !(env->action_space() == p.action_space()))
    throw ConfigError(fmt::format("{}: policy spaces do not match {}", a.policy_dir, p.env_id()));
  Dataset d;
  d.info = dataset_info_for(*env);
  const std::string quality =
      a.quality.empty() ? p.extra.value("quality", std::string("expert")) : a.quality;
  d.info.dataset_id =
      a.dataset_id.empty() ? fmt::format("gairl/{}/{}-v0", p.env_id(), quality) : a.dataset_id;
  d.info.algorithm_name = p.algo();
  d.info.author = "gairl";
  d.info.description = fmt::format(
      "{} episodes of the {} policy in {} ({} quality), its evaluation action (greedy / "
      "deterministic), episode i reset with seed {} + i; recorded by `gairl demos record`.",
      a.episodes, p.algo(), a.policy_dir, quality, a.seed);
  d.info.gairl = {{"quality", quality},
                  {"policy", a.policy_dir},
                  {"seed", a.seed},
                  {"max_steps", a.max_steps},
                  {"policy_extra", p.extra}};
  for (int i = 0; i < a.episodes; ++i)
    d.episodes.push_back(record_episode(p, *env, a.seed + static_cast<uint64_t>(i), a.max_steps));
  write_dataset(a.out, d);
  const ReturnStats r = episode_returns(d);
  const nlohmann::json line = {{"dataset", a.out},       {"env", p.env_id()},
                               {"episodes", r.episodes}, {"steps", d.total_steps()},
                               {"return_mean", r.mean},  {"return_std", r.std}};
  std::printf("%s\n", line.dump().c_str());
}

const CommandRegistrar kRecord(40, [](CLI::App& root) {
  CLI::App& demos = command_group(root, "demos", "demonstration datasets (Minari layout)");
  auto a = std::make_shared<RecordArgs>();
  CLI::App* cmd = demos.add_subcommand(
      "record", "record episodes of a policy folder into a demonstration dataset");
  cmd->add_option("POLICY_DIR", a->policy_dir, "policy folder")->required();
  cmd->add_option("--out", a->out, "dataset folder to write")->required();
  cmd->add_option("--episodes", a->episodes, "episodes (default 10)")->check(CLI::PositiveNumber);
  cmd->add_option("--seed", a->seed, "seed of the first episode; episode i uses seed + i");
  cmd->add_option("--quality", a->quality,
                  "optimal / suboptimal (default: the policy's extra.quality, else expert)");
  cmd->add_option("--max-steps", a->max_steps,
                  "end each episode after this many steps, marked truncated (default: none)");
  cmd->add_option("--id", a->dataset_id, "dataset id (default gairl/{env}/{quality}-v0)");
  cmd->callback([a] { run_record(*a); });
});

}  // namespace
}  // namespace gairl::app
