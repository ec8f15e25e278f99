// From a `gairl train` request to a run's settings, the same for every trainer (dqn, td3, trpo,
// gail, bc): the --config file (or the built-in defaults) with the --set overrides, bound onto
// the trainer's run config, then the flags that name a setting directly (--env, --seed, and the
// trainer's own such as --steps), then checked.
#pragma once

#include <cstdint>
#include <string>

#include "gairl/core/settings.h"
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

}  // namespace gairl
