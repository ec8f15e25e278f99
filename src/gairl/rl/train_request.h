// From a `gairl train` request to a run's settings, the same for every trainer (dqn, td3, trpo,
// gail, bc): the --config file (or the built-in defaults) with the --set overrides, bound onto
// the trainer's run config, then the flags that name a setting directly (--env, --seed, and the
// trainer's own such as --steps), then checked.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "gairl/core/settings.h"
#include "gairl/nn/tensor.h"
#include "gairl/rl/trainers.h"

namespace gairl {

// The --config file (empty: no file, every key takes its default) with the --set overrides.
ConfigFile request_config_file(const TrainRequest& req);

// ConfigError "<file>: no environment: give --env ID or env = "ID" in the file".
[[noreturn]] void throw_no_environment(const std::string& file);

// `doc`'s top level bound onto Cfg's defaults; --env and --seed of `req` over it; then
// `apply(cfg)`, the trainer's own flags (e.g. --steps into its step budget); ConfigError when no
// environment is given anywhere; then every setting checked ("command line" in messages, as the
// flags may have set it). Cfg has `env` (std::string) and `seed` (int64_t).
template <class Cfg, class Apply>
Cfg request_settings(const TrainRequest& req, const ConfigFile& doc, Apply&& apply) {
  Cfg cfg;
  doc.section("", cfg);
  if (!req.env_id.empty()) cfg.env = req.env_id;
  if (req.seed) cfg.seed = static_cast<int64_t>(*req.seed);
  apply(cfg);
  if (cfg.env.empty()) throw_no_environment(doc.name());
  validate_settings(cfg, SettingsContext{"command line", "", nullptr});
  return cfg;
}

// The checkpoint file of a `gairl train` run folder (every trainer that writes checkpoints).
std::filesystem::path checkpoint_path(const std::filesystem::path& run_dir);

// What --resume reads from a run folder: its resolved settings and, when it got that far, its
// last checkpoint. A run killed before its first checkpoint is started afresh from its
// config.toml (the same numbers as if it had never been killed: the file holds the resolved
// settings).
struct ResumedRun {
  ConfigFile doc;
  bool from_checkpoint = false;
  nlohmann::json state;
  TensorMap tensors;
  std::string source;  // the checkpoint file, for error messages
};

// ConfigError when --resume is combined with a flag that would change the run, or the folder
// holds nothing to resume; IoError when its checkpoint is not of `format`/`version` (the
// trainer's own checkpoint kind).
ResumedRun read_resumed_run(const TrainRequest& req, const std::string& format, int version);

// A new run's folder (--out, or the default under runs/): ConfigError when it holds a finished
// run (summary.json) or a killed one (a checkpoint: continue it with --resume).
std::filesystem::path new_run_folder(const TrainRequest& req, const std::string& env,
                                     const std::string& algo, uint64_t seed);

// The folder a trainer writes to: --resume's as it is, or a new one (new_run_folder) holding
// `settings_toml` (the resolved settings) as config.toml, which --resume reads back.
std::filesystem::path run_folder(const TrainRequest& req, const std::string& env,
                                 const std::string& algo, uint64_t seed,
                                 const std::string& settings_toml);

}  // namespace gairl
