// `gairl train --algo gail|bc --env ID --demos DATASET`: the GAIL baseline agent and behavioural
// cloning from a Minari-layout demonstration dataset, writing the same run folder as every other
// algorithm (config.toml, monitor.csv, progress.csv, policy/, best_policy/, summary.json); GAIL
// also writes its discriminator (discriminator/) and D's accuracies per round (progress.csv
// columns disc/*, summary.json "discriminator").
//
// Configuration file (every key optional; unknown keys are errors naming the key):
//   algo = "gail"            # or "bc"; must match --algo
//   env = "CartPole-v1"
//   seed = 0
//   demos = "data/demos/CartPole-v1/optimal"   # --demos overrides
//   demo_episodes = 10       # the first N episodes (paper: 10); 0: all
//   [gail]  GailConfig (imitation/gail.h) with [gail.trpo], [gail.discriminator]   (gail)
//   [bc]    BcConfig (imitation/bc.h)                                              (bc)
//   [eval]  OnPolicyEvalConfig (rl/trpo_train.h)
//   [run]   OnPolicyRunSection (rl/trpo_train.h): checkpoints, which --resume continues from (gail)
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "gairl/core/setting_limits.h"
#include "gairl/imitation/bc.h"
#include "gairl/imitation/gail.h"
#include "gairl/rl/trainers.h"
#include "gairl/rl/trpo_train.h"

namespace gairl {

struct SettingsContext;

struct GailRunConfig {
  std::string algo = "gail";
  std::string env = "";    // task id (--env overrides); required somewhere
  int64_t seed = 0;        // the run's seed (--seed overrides)
  std::string demos = "";  // dataset folder (--demos overrides); required somewhere
  int demo_episodes = 10;  // use the dataset's first N episodes (paper: 10 demonstrations); 0: all
  GailConfig gail;         // gail.total_steps is the budget (--steps overrides)
  OnPolicyEvalConfig eval;
  OnPolicyRunSection run;

  template <class V>
  void visit(V& v) {
    v("algo", algo);
    v("env", env);
    v("seed", seed, limits::kSeed);
    v("demos", demos);
    v("demo_episodes", demo_episodes, limits::kEpisodesOrZero);
    v("gail", gail);
    v("eval", eval);
    v("run", run);
  }
  void validate(const SettingsContext& c) const;
};

struct BcRunConfig {
  std::string algo = "bc";
  std::string env = "";
  int64_t seed = 0;
  std::string demos = "";
  int demo_episodes = 10;
  BcConfig bc;
  OnPolicyEvalConfig eval;  // only eval_episodes and eval_seed matter: BC is evaluated once

  template <class V>
  void visit(V& v) {
    v("algo", algo);
    v("env", env);
    v("seed", seed, limits::kSeed);
    v("demos", demos);
    v("demo_episodes", demo_episodes, limits::kEpisodesOrZero);
    v("bc", bc);
    v("eval", eval);
  }
  void validate(const SettingsContext& c) const;
};

// Reads the dataset at `path` (a folder; a relative path not found from the working directory is
// also looked up among the data files, see core/paths.h) checked against `env`, keeps its first
// `episodes` episodes (0: all) and flattens them.
ExpertData load_demonstrations(const std::string& path, const Env& env, int episodes);

// The trainers registered as "gail" and "bc".
TrainResult train_gail(const TrainRequest& req);
TrainResult train_bc(const TrainRequest& req);

// Registers "trpo" (rl/trpo_train.h), "gail" and "bc" with the trainer registry (rl/trainers.h),
// as the command line (apps/train_gail.cc) and the Python module have them.
void register_imitation_trainers();

}  // namespace gairl
