// gairl sweep: expands a sweep config into `gairl run`s and runs them with local worker
// processes, or writes a Slurm job-array script for them (experiment/sweep_*.h, slurm.h).
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "apps/command.h"
#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/experiment/slurm.h"
#include "gairl/experiment/sweep_config.h"
#include "gairl/experiment/sweep_runner.h"
#include "gairl/pipeline/agent_jobs.h"
#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/pipeline/run_stages.h"
#include "gairl/rl/run_output.h"

namespace gairl::app {
namespace {

namespace fs = std::filesystem;

struct SweepArgs {
  std::string config;
  int jobs = 1;
  int threads_per_run = 0;  // 0: max(1, cores / jobs)
  int cores = 0;            // 0: the cores available to this process
  bool oversubscribe = false;
  std::string profile;
  std::string slurm;
  std::string out;
  std::vector<std::string> tasks;
  bool dry_run = false;
};

void dry_run(const SweepGrid& g, int threads) {
  int ready = 0;
  for (const RunSpec& r : g.runs) {
    std::string state = run_finished(r.dir) ? "finished" : fs::exists(r.dir) ? "unfinished" : "new";
    std::string check = "ready";
    try {
      (void)load_gairl_config(r.config, r.overrides);
      ++ready;
    } catch (const Error& e) {
      check = std::string("cannot run yet: ") + e.what();
    }
    if (state == "unfinished") check += " (" + run_progress(r.dir) + ")";
    std::printf("%-60s %-10s %s\n", r.name.c_str(), state.c_str(), check.c_str());
    std::string cmd = "gairl";
    for (const std::string& a : r.args(threads)) {
      cmd += ' ';  // (not `" " + s`: GCC 12's false -Wrestrict at -O3)
      cmd += shell_quote(a);
    }
    std::printf("    %s\n", cmd.c_str());
  }
  std::printf("%zu runs in %s; %d with a config that loads now\n", g.runs.size(),
              g.out.string().c_str(), ready);
}

void sweep_command(const SweepArgs& a) {
  const SweepConfig cfg = load_sweep_config(a.config);
  SweepGrid grid = expand_sweep(cfg, a.profile);
  if (!a.tasks.empty()) select_tasks(grid, a.tasks);
  if (!a.out.empty()) {
    grid.out = a.out;
    for (RunSpec& r : grid.runs) r.dir = grid.out / r.name;
  }
  if (!a.slurm.empty()) {
    if (a.threads_per_run != 0 || a.cores != 0 || a.jobs != 1)
      throw ConfigError(fmt::format(
          "--slurm: --jobs, --cores and --threads-per-run are for local runs; a Slurm task runs "
          "one run with --jobs = the sweep's slurm.cpus_per_task ({}, set in {})",
          cfg.settings.slurm.cpus_per_task, a.config));
    if (a.dry_run) return dry_run(grid, cfg.settings.slurm.cpus_per_task);
    // The script first: when it cannot be written, nothing is (no sweep folder, no sweep-*.json).
    const std::string text =
        slurm_script(grid, cfg.settings.slurm, self_executable(), fs::current_path());
    write_file_atomic(a.slurm, text);
    std::error_code ec;
    fs::permissions(a.slurm, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add,
                    ec);
    try {
      if (ec) throw IoError(a.slurm + ": cannot be made executable (" + ec.message() + ")");
      ensure_dir(grid.out);
      write_file_atomic(grid.out / ("sweep-" + grid.name + ".json"), grid.meta.dump(2) + "\n");
    } catch (...) {
      fs::remove(a.slurm, ec);  // a script for a sweep folder that could not be made
      throw;
    }
    std::printf("wrote %s: %zu array tasks into %s; submit with: sbatch %s\n", a.slurm.c_str(),
                grid.runs.size(), grid.out.string().c_str(), a.slurm.c_str());
    return;
  }
  SweepRunOptions opt;
  opt.plan = plan_sweep_cores(available_cores(), a.cores, a.jobs, a.threads_per_run,
                              a.oversubscribe);
  if (a.dry_run) return dry_run(grid, opt.plan.threads);
  std::printf("sweep %s: %s\n", grid.name.c_str(), describe_core_plan(opt.plan).c_str());
  std::fflush(stdout);
  const SweepRunResult r = run_sweep(grid, opt);
  std::printf("sweep %s: %d done, %d skipped (finished before), %d failed; results in %s\n",
              grid.name.c_str(), r.done, r.skipped, r.failed, grid.out.string().c_str());
  if (r.failed > 0) {
    std::string names;
    for (const RunReport& rep : r.runs)
      if (rep.outcome == RunOutcome::kFailed || rep.outcome == RunOutcome::kConflict)
        names += "\n  " + rep.name + ": " + rep.detail;
    throw Error(std::to_string(r.failed) + " run(s) failed:" + names);
  }
}

const CommandRegistrar kSweep(22, [](CLI::App& root) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* cmd = root.add_subcommand(
      "sweep",
      "run a grid of `gairl run`s (task × demonstration quality × α × seed) from a sweep config "
      "(configs/paper/*.toml): local worker processes, or a Slurm job-array script");
  cmd->add_option("config", args->config, "sweep config (TOML)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--jobs,-j", args->jobs, "runs (worker processes) at a time (default 1)");
  cmd->add_option("--threads-per-run", args->threads_per_run,
                  "each run's `gairl run --jobs` (default: max(1, cores / --jobs))");
  cmd->add_option("--cores", args->cores,
                  "the cores the sweep may use (default: those available to this process, "
                  "affinity and cgroup limits included); --jobs × --threads-per-run must fit");
  cmd->add_flag("--oversubscribe", args->oversubscribe,
                "allow --jobs × --threads-per-run (or --cores) beyond the available cores");
  cmd->add_option("--profile", args->profile, "\"fast\": the config's [fast] profile (smoke runs)");
  cmd->add_option("--slurm", args->slurm,
                  "write a Slurm job-array script to this file instead of running");
  cmd->add_option("--out", args->out, "folder of the run folders (default: the config's out)");
  cmd->add_option("--tasks", args->tasks,
                  "only the tasks with these labels, e.g. --tasks CO,MC (default: all)")
      ->delimiter(',');
  cmd->add_flag("--dry-run", args->dry_run,
                "list the runs, their state and whether their config loads; run nothing");
  cmd->callback([args] { sweep_command(*args); });
});

}  // namespace
}  // namespace gairl::app
