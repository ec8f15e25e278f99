// The request-to-settings steps every `gairl train` trainer shares.
#include "gairl/rl/train_request.h"

#include <fmt/format.h>

#include <cstdio>
#include <tuple>

#include "gairl/core/error.h"
#include "gairl/rl/agent_state.h"
#include "gairl/rl/run_output.h"
#include "gairl/rl/tensor_file.h"

namespace gairl {
namespace fs = std::filesystem;

ConfigFile request_config_file(const TrainRequest& req) {
  ConfigFile doc;
  if (!req.config.empty()) doc = ConfigFile::load(req.config);
  doc.set_all(req.overrides);
  return doc;
}

void throw_no_environment(const std::string& file) {
  throw ConfigError(
      fmt::format("{}: no environment: give --env ID or env = \"ID\" in the file", file));
}

fs::path checkpoint_path(const fs::path& run_dir) { return run_dir / "checkpoint.safetensors"; }

ResumedRun read_resumed_run(const TrainRequest& req, const std::string& format, int version) {
  if (!req.config.empty() || !req.overrides.empty() || req.steps >= 0 || req.seed ||
      !req.env_id.empty() || !req.out_dir.empty() || req.checkpoint_every >= 0 ||
      !req.demos.empty())
    throw ConfigError(
        "--resume continues a run with its saved configuration; it cannot be combined with "
        "--config, --set, --steps, --seed, --env, --out, --demos or --checkpoint-every");
  const fs::path& dir = req.resume;
  if (!fs::exists(dir / "config.toml"))
    throw ConfigError(fmt::format(
        "--resume {}: nothing to resume (no config.toml, no {}); start a run with --out",
        dir.string(), checkpoint_path(dir).filename().string()));
  if (fs::exists(dir / "summary.json"))
    throw ConfigError(fmt::format("--resume {}: the run finished (summary.json); nothing to resume",
                                  dir.string()));
  ResumedRun r;
  r.doc = ConfigFile::load(dir / "config.toml");
  r.from_checkpoint = fs::exists(checkpoint_path(dir));
  if (r.from_checkpoint) {
    r.source = checkpoint_path(dir).string();
    std::tie(r.tensors, r.state) = load_state_file(checkpoint_path(dir));
    if (json_field<std::string>(r.state, "format", r.source) != format ||
        json_field<int>(r.state, "version", r.source) != version)
      throw IoError(fmt::format("{}: unsupported checkpoint format/version (expected {} {})",
                                r.source, format, version));
  } else if (req.progress) {
    std::fprintf(stderr,
                 "--resume %s: no checkpoint yet; starting the run afresh from its "
                 "config.toml\n",
                 dir.string().c_str());
  }
  return r;
}

fs::path new_run_folder(const TrainRequest& req, const std::string& env, const std::string& algo,
                        uint64_t seed) {
  const fs::path dir = req.out_dir.empty() ? default_run_dir(env, algo, seed) : req.out_dir;
  if (fs::exists(dir / "summary.json"))
    throw ConfigError(
        fmt::format("{} already holds a finished run; choose another --out", dir.string()));
  if (fs::exists(checkpoint_path(dir)))
    throw ConfigError(
        fmt::format("{} already holds a run; continue it with --resume {} or choose another --out",
                    dir.string(), dir.string()));
  ensure_dir(dir);
  return dir;
}

fs::path run_folder(const TrainRequest& req, const std::string& env, const std::string& algo,
                    uint64_t seed, const std::string& settings_toml) {
  if (!req.resume.empty()) return req.resume;
  const fs::path dir = new_run_folder(req, env, algo, seed);
  write_file_atomic(
      dir / "config.toml",
      "# Resolved configuration of this run (gairl train); --resume reads it.\n" + settings_toml);
  return dir;
}

}  // namespace gairl
