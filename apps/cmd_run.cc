// gairl run: the whole GAIRL experiment of one config — Part 1, Part 2 and the four comparison
// agents — with the results table, summary.json and learning curves (pipeline/gairl_trainer.h).
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/command.h"
#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/pipeline/agent_jobs.h"
#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/rl/run_output.h"

namespace gairl::app {
namespace {

struct RunArgs {
  std::string config;
  std::vector<std::string> overrides;
  std::string out;
  bool quiet = false;
  bool resume = false;
  bool gairl_only = false;
  int64_t checkpoint_every = 100'000;
  int jobs = available_cores();
};

// Everything after the folder lock.
void run_locked(const RunArgs& a, const GairlRunConfig& cfg, const std::filesystem::path& dir) {
  if (!a.resume && std::filesystem::exists(dir / "feedback.jsonl"))
    throw ConfigError("--out " + dir.string() +
                      ": already holds a run (feedback.jsonl); --resume continues it");
  if (a.resume && std::filesystem::exists(dir / "summary.json")) {
    // A finished run: nothing to do but show its table.
    const nlohmann::json s = read_json_file_or_null(dir / "summary.json");
    if (s.is_object() && s.contains("agents") && s.contains("feedback")) {
      check_resumed_settings(dir, cfg, "--resume " + dir.string());  // as for an unfinished run
      std::printf("%s", format_gairl_table(s).c_str());
      std::printf("run folder %s: finished already, nothing to resume\n", dir.string().c_str());
      return;
    }
  }
  GairlRunOptions opt;
  opt.out_dir = dir;
  opt.progress = !a.quiet;
  opt.resume = a.resume;
  opt.checkpoint_every = a.checkpoint_every;
  opt.gairl_only = a.gairl_only;
  opt.jobs = a.jobs;
  const GairlRunResult r = run_gairl(cfg, opt);
  std::printf("%s", format_gairl_table(r.summary).c_str());
  std::printf("feedback events %lld (+%lld / -%lld); run folder %s\n",
              static_cast<long long>(r.summary["feedback"]["events"].get<int64_t>()),
              static_cast<long long>(r.summary["feedback"]["positive"].get<int64_t>()),
              static_cast<long long>(r.summary["feedback"]["negative"].get<int64_t>()),
              dir.string().c_str());
}

void run_gairl_command(const RunArgs& a) {
  // Everything is checked before any training starts.
  const GairlRunConfig cfg = load_gairl_config(a.config, a.overrides);
  const std::filesystem::path dir =
      a.out.empty() ? default_run_dir(cfg.env, "gairl", static_cast<uint64_t>(cfg.seed))
                    : std::filesystem::path(a.out);
  if (a.resume && a.out.empty())
    throw ConfigError("--resume needs --out DIR, the folder of the run to continue");
  RunFolderLock lock(dir);  // one process per run folder (two sweeps over one folder)
  try {
    run_locked(a, cfg, dir);
  } catch (...) {
    lock.release_if_unused();  // a run refused before it wrote anything leaves no folder behind
    throw;
  }
}

const CommandRegistrar kRun(20, [](CLI::App& root) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = root.add_subcommand(
      "run",
      "GAIRL (Algorithm 1) and its comparison agents GAIL, DQND/TD3D, DQNH/TD3H, BC on one "
      "task; prints the results table, writes summary.json, feedback.jsonl, curves/");
  cmd->add_option("config", args->config,
                  "TOML settings (default: built-in CartPole-v1, suboptimal demonstrations, "
                  "simulated trainer; see configs/gairl/cartpole.toml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", args->overrides,
                  "override a setting, e.g. --set alpha=0.5 --set part2.total_steps=20000");
  cmd->add_option("--out", args->out, "run folder (default: runs/{env}__gairl__{seed}__{time})");
  cmd->add_flag("--quiet,-q", args->quiet, "no progress on stderr");
  cmd->add_flag(
      "--resume", args->resume,
      "continue the run in --out DIR if it was killed (finished agents are kept, the "
      "GAIRL, DQND/TD3D and DQNH/TD3H agents continue from their last checkpoint; Part 1 is "
      "computed again); starts it if DIR holds none");
  cmd->add_flag("--gairl-only", args->gairl_only,
                "train Part 1 and the GAIRL agent only (no BC, GAIL, DQND/TD3D, DQNH/TD3H): "
                "what an α sweep needs at the α values whose other agents ran already");
  cmd->add_option("--checkpoint-every", args->checkpoint_every,
                  "env steps between checkpoints inside the GAIRL (simulated trainer only), "
                  "DQND/TD3D and DQNH/TD3H agents' training (default 100000; 0 = none)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--jobs,-j", args->jobs,
                  "threads the agents after Part 1 train on, one agent each (default: the cores "
                  "available to this process; every N gives the same results; 1: one agent after "
                  "the other)")
      ->check(CLI::Range(1, 1024));
  cmd->callback([args] { run_gairl_command(*args); });
});

}  // namespace
}  // namespace gairl::app
