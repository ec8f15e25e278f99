// gairl train: every algorithm of the trainer registry (rl/trainers.h) behind one command.
#include <toml++/toml.h>

#include <cstdio>
#include <memory>

#include "apps/command.h"
#include "gairl/core/error.h"
#include "gairl/core/setting_limits.h"
#include "gairl/core/settings.h"
#include "gairl/rl/trainers.h"

namespace gairl::app {
namespace {

struct TrainArgs {
  TrainRequest req;
  int64_t seed = -1;
  bool quiet = false;
};

// --resume DIR without --algo: the algorithm the run was started with.
std::string algo_of_run(const std::filesystem::path& dir) {
  const toml::table t = parse_toml_file(dir / "config.toml");
  if (auto a = t["algo"].value<std::string>()) return *a;
  throw ConfigError((dir / "config.toml").string() + ": has no `algo`; give --algo");
}

// --config FILE without --algo: the file's top-level `algo`, when it has one.
std::string algo_of_config(const std::filesystem::path& file) {
  const toml::table t = parse_toml_file(file);
  if (auto a = t["algo"].value<std::string>()) return *a;
  throw ConfigError(file.string() + ": has no top-level `algo`; give --algo");
}

void run_train(TrainArgs& a) {
  if (a.seed >= 0) a.req.seed = static_cast<uint64_t>(a.seed);
  a.req.progress = !a.quiet;
  if (a.req.algo.empty()) {
    if (!a.req.resume.empty())
      a.req.algo = algo_of_run(a.req.resume);
    else if (!a.req.config.empty())
      a.req.algo = algo_of_config(a.req.config);
    else
      throw ConfigError("--algo is required (or --config FILE with `algo`, or --resume DIR)");
  }
  const TrainResult r = run_training(a.req);
  nlohmann::json line = {{"run_dir", r.run_dir.string()}};
  for (const char* k : {"algo", "env", "seed", "env_steps", "updates", "wall_s"})
    if (r.summary.contains(k)) line[k] = r.summary[k];
  if (r.summary.contains("eval")) {
    const auto& e = r.summary["eval"];
    line["eval"] = {{"episodes", e.value("episodes", 0)},
                    {"mean", e.value("mean", 0.0)},
                    {"std", e.value("std", 0.0)}};
  }
  std::printf("%s\n", line.dump().c_str());
}

const CommandRegistrar kTrain(30, [](CLI::App& root) {
  auto args = std::make_shared<TrainArgs>();
  std::string algos;
  for (const TrainerInfo& t : trainers()) algos += (algos.empty() ? "" : ", ") + t.algo;
  CLI::App* cmd =
      root.add_subcommand("train",
                          "train an agent on the true reward; writes a run folder (summary.json, "
                          "monitor.csv, progress.csv, policy/, checkpoint.safetensors)");
  cmd->add_option("--algo", args->req.algo,
                  "algorithm: " + algos + " (default: the --config file's `algo`)");
  cmd->add_option("--env", args->req.env_id,
                  "environment id, e.g. CartPole-v1 (default: the "
                  "config file's env)");
  cmd->add_option("--config", args->req.config,
                  "TOML settings file, e.g. configs/dqn/CartPole-v1.toml")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", args->req.overrides,
                  "override a setting, e.g. --set dqn.learning_rate=1e-3 (repeatable)");
  // Without a check, a negative value meant "the config's" (the defaults below are -1).
  cmd->add_option("--steps", args->req.steps, "total environment steps (default: the config's)")
      ->check(CLI::Range(static_cast<int64_t>(limits::kSteps.min),
                         static_cast<int64_t>(limits::kSteps.max)));
  cmd->add_option("--seed", args->seed, "the run's seed (default: the config's, 0)")
      ->check(CLI::Range(static_cast<int64_t>(limits::kSeed.min),
                         static_cast<int64_t>(limits::kSeed.max)));
  cmd->add_option("--out", args->req.out_dir,
                  "run folder (default: runs/{env}__{algo}__{seed}__{YYYYmmdd-HHMMSS})");
  cmd->add_option("--demos", args->req.demos, "demonstration dataset (gail, bc)");
  cmd->add_option("--resume", args->req.resume,
                  "continue the killed run in this folder from its last checkpoint (dqn, td3, trpo, "
                  "gail); "
                  "a run killed before its first checkpoint starts afresh from its config.toml")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--checkpoint-every", args->req.checkpoint_every,
                  "env steps between checkpoints, what --resume continues from (dqn, td3: "
                  "run.checkpoint_freq; trpo, gail: checkpoint_freq; default 50000; 0 = at the end "
                  "only)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--quiet,-q", args->quiet, "no progress line on stderr");
  cmd->callback([args] { run_train(*args); });
});

}  // namespace
}  // namespace gairl::app
