// The trainer registry behind `gairl train --algo NAME`: every algorithm (dqn, td3 here; trpo,
// gail, bc elsewhere) registers one function taking a TrainRequest, so the command line needs no
// edit when an algorithm is added.
//
// Registering from another layer: a static TrainerRegistrar in a file under apps/ (object files
// there are always linked), e.g. apps/train_trpo.cc:
//   static gairl::TrainerRegistrar trpo("trpo", "TRPO on the true reward", gairl::train_trpo);
// A registrar inside a static library (src/gairl/...) is dropped by the linker unless something
// else in its object file is used, so do not rely on that. DQN and TD3 are built in.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace gairl {

// What `gairl train` was asked to do; every field but `algo` may be left empty.
struct TrainRequest {
  std::string algo;                    // "dqn", "td3", "trpo", "gail", "bc"
  std::string env_id;                  // --env; empty: the config file's `env`
  std::filesystem::path config;        // --config TOML file; empty: built-in defaults
  std::vector<std::string> overrides;  // --set key=value, applied after the file, in order
  int64_t steps = -1;                  // --steps: total environment steps; < 0: the config's
  std::optional<uint64_t> seed;        // --seed; empty: the config's `seed`
  std::filesystem::path out_dir;       // --out; empty: runs/{env}__{algo}__{seed}__{time}
  std::filesystem::path demos;         // --demos: demonstration dataset (gail, bc)
  std::filesystem::path resume;        // --resume DIR: continue the killed run in DIR
  int64_t checkpoint_every = -1;       // --checkpoint-every: env steps between checkpoints
                                       // (dqn, td3: run.checkpoint_freq; trpo, gail:
                                       // checkpoint_freq); < 0: the config's
  bool progress = true;                // the one-line progress display on stderr
};

// What a trainer hands back: where it wrote, and the summary.json it wrote there.
struct TrainResult {
  std::filesystem::path run_dir;
  nlohmann::json summary;
};

using TrainerFn = std::function<TrainResult(const TrainRequest&)>;

struct TrainerInfo {
  std::string algo;         // the --algo name
  std::string description;  // one line for `gairl train --help`
  TrainerFn run;
};

// Adds (or replaces) the trainer for `algo`.
void register_trainer(const std::string& algo, const std::string& description, TrainerFn fn);
// nullptr when none is registered under that name.
const TrainerInfo* find_trainer(const std::string& algo);
// Every registered trainer, sorted by name (dqn and td3 always among them).
std::vector<TrainerInfo> trainers();
// Runs the trainer named by req.algo; ConfigError listing the known names when there is none.
TrainResult run_training(const TrainRequest& req);

struct TrainerRegistrar {
  TrainerRegistrar(const std::string& algo, const std::string& description, TrainerFn fn) {
    register_trainer(algo, description, std::move(fn));
  }
};

}  // namespace gairl
