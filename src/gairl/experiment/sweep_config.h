// Sweep configs: a grid of `gairl run` invocations (task × demonstration quality × α × seed) over
// base run configs, with a `fast` profile for smoke runs and the resources of a Slurm job array.
//
//   name = "fig2-cartpole-optimal"   # the sweep's name (runs/<name>/ by default)
//   out = "runs/paper/curves"        # folder of the run folders; "" = runs/<name>
//   seeds = [0, 1, 2]                # the paper: 3 seeds
//   alphas = []                      # α values; [] = each task's own (its `alphas` or the
//                                    # paper's per-task α)
//   set = ["eval.final_episodes=100"]  # `--set` overrides for every run
//   [[tasks]]                        # one per task of the figure
//   label = "CO"                     # the paper's short name; first part of every run name
//   config = "../gairl/cartpole.toml"  # base `gairl run` config, relative to this file
//   qualities = ["optimal"]          # demonstration qualities (each sets demo_quality)
//   demos = ""                       # dataset folder, "{quality}" replaced; "" = the config's
//   optimal = 500.0                  # return normalized to 1 (gairl report)
//   low = 0.0                        # return normalized to 0
//   [fast]  set = [...]  seeds = [0]  alphas = []  out = ""   # `--profile fast`
//   [slurm] cpus_per_task, mem, time, partition, max_parallel, extra
//
// Unknown keys anywhere are errors naming the file and key.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gairl/core/settings.h"

namespace gairl {

// One task of a sweep (a [[tasks]] entry).
struct SweepTask {
  std::string label;                   // short name (CO, CS, MC, LL, IDP, HP, HC): run names
  std::string config;                  // base `gairl run` config, relative to the sweep file
  std::vector<std::string> qualities;  // demonstration qualities; [] = the config's demo_quality
  std::string demos;                   // dataset folder template ("{quality}"); "" = config's
  std::vector<double> alphas;          // α values of this task; [] = the sweep's
  std::vector<std::string> set;        // `--set` overrides of this task's runs
  double optimal = std::numeric_limits<double>::quiet_NaN();  // return normalized to 1; nan =
                                                              // the report's built-in reference
  double low = std::numeric_limits<double>::quiet_NaN();      // return normalized to 0 (nan:
                                                              // built-in)
  std::string optimal_source;  // how `optimal` was measured (shown in the report)
  template <class V>
  void visit(V& v) {
    v("label", label);
    v("config", config);
    v("qualities", qualities);
    v("demos", demos);
    v("alphas", alphas);
    v("set", set);
    v("optimal", optimal, limits::kOptional);
    v("low", low, limits::kOptional);
    v("optimal_source", optimal_source);
  }
  void validate(const SettingsContext& c) const;
};

// A profile overriding the sweep for smoke runs (`--profile fast`).
struct SweepProfile {
  std::vector<std::string> set;  // extra overrides after the sweep's and the task's
  std::vector<int> seeds;        // [] = the sweep's seeds
  std::vector<double> alphas;    // [] = unchanged
  std::string out;               // "" = runs/<name>-<profile>
  template <class V>
  void visit(V& v) {
    v("set", set);
    v("seeds", seeds, limits::kSeed);
    v("alphas", alphas);
    v("out", out);
  }
};

// Resources of one Slurm array task (one run); see `gairl sweep --slurm`.
struct SlurmSettings {
  int cpus_per_task = 1;           // CPUs of a task = its run's --jobs (agents' threads)
  std::string mem = "4G";          // --mem per task
  std::string time = "48:00:00";   // --time per task (1M steps of all five agents)
  std::string partition = "";      // --partition; "" = the cluster's default
  int max_parallel = 0;            // --array …%N; 0 = no limit
  std::vector<std::string> extra;  // further "#SBATCH" options, e.g. "--account=abc"
  template <class V>
  void visit(V& v) {
    v("cpus_per_task", cpus_per_task, Limit{1, 1024});
    v("mem", mem);
    v("time", time);
    v("partition", partition);
    v("max_parallel", max_parallel, Limit{0, 100'000});
    v("extra", extra);
  }
  void validate(const SettingsContext& c) const;
};

// The figure a sweep is for.
enum class SweepFigure { kAlpha, kCurves, kVariance };
inline SettingNames<SweepFigure> setting_names(SweepFigure) {
  static constexpr SettingName<SweepFigure> names[] = {{SweepFigure::kAlpha, "alpha"},
                                                       {SweepFigure::kCurves, "curves"},
                                                       {SweepFigure::kVariance, "variance"}};
  return names;
}

// The top-level keys (the [[tasks]] array is read separately).
struct SweepSettings {
  std::string name;                    // sweep name: letters, digits, '-', '_'
  std::string out;                     // run folders' parent; "" = runs/<name>
  SweepFigure figure = SweepFigure::kCurves;  // "alpha", "curves" or "variance"
  std::vector<std::string> agents;     // agents the figure shows; [] = all five
  std::vector<int> seeds = {0, 1, 2};  // the paper's three seeds
  std::vector<double> alphas;          // [] = per task
  std::vector<std::string> set;        // overrides of every run
  // An α sweep whose agents other than GAIRL run once: BC, GAIL, DQND/TD3D and DQNH/TD3H do not
  // depend on α (Part 1 uses alpha1, and their random streams are the seed's), so they run only
  // at the task's paper α when the list has it (else its first α), and the runs of the other α
  // values train Part 1 and GAIRL only (`gairl run --gairl-only`); `gairl report` takes their
  // other agents from that run of the same task, quality and seed.
  bool baselines_once = false;
  SweepProfile fast;
  SlurmSettings slurm;
  template <class V>
  void visit(V& v) {
    v("name", name);
    v("out", out);
    v("figure", figure);
    v("agents", agents);
    v("seeds", seeds, limits::kSeed);
    v("alphas", alphas);
    v("set", set);
    v("baselines_once", baselines_once);
    v("fast", fast);
    v("slurm", slurm);
  }
  void validate(const SettingsContext& c) const;
};

struct SweepConfig {
  std::filesystem::path file;  // where it was read from
  SweepSettings settings;
  std::vector<SweepTask> tasks;
};

// Reads and checks a sweep file (ConfigError naming file and key: unknown keys, wrong types,
// empty grids, bad labels, a base config that is missing or has unknown keys).
SweepConfig load_sweep_config(const std::filesystem::path& file);
SweepConfig parse_sweep_config(std::string_view text, const std::string& name,
                               const std::filesystem::path& dir);

// One `gairl run` of the grid.
struct RunSpec {
  std::string name;                    // stable: <label>__<env>__<quality>__alpha<α>__seed<s>
  std::filesystem::path dir;           // <out>/<name>
  std::filesystem::path config;        // base run config
  std::vector<std::string> overrides;  // `--set` assignments, in order
  std::string label, env, quality;
  double alpha = 0;
  int seed = 0;
  bool gairl_only = false;  // `--gairl-only` (SweepSettings::baselines_once)
  // `gairl` arguments: run CONFIG --set … --jobs THREADS --out DIR [--gairl-only] --resume.
  // THREADS is the run's share of the sweep's cores (plan_sweep_cores, or a Slurm task's
  // cpus_per_task); a run's results do not depend on it.
  std::vector<std::string> args(int threads) const;
  nlohmann::json to_json(int threads) const;  // what run.json holds
};

// A run's arguments as they decide its results: `args` (a JSON array, e.g. run.json's "args")
// without its `--jobs N` pairs (gairl run's results are the same for every N). Anything else is
// returned as it is. Two runs with equal run_identity_args are the same run.
nlohmann::json run_identity_args(const nlohmann::json& args);

struct SweepGrid {
  std::string name;
  std::filesystem::path out;  // folder of the run folders
  std::vector<RunSpec> runs;
  nlohmann::json meta;  // sweep-<name>.json: figure, agents, task references, run names
};

// The grid of `profile` ("" = full budget, "fast"): tasks × qualities × α × seeds in that order.
// Names are unique (ConfigError otherwise). A task's base config is read to know its env and
// the paper's α for it.
SweepGrid expand_sweep(const SweepConfig& sweep, const std::string& profile = "");

// Keeps the runs of the tasks with these labels (`gairl sweep --tasks CO,MC`), in grid order.
// ConfigError naming an unknown label and the sweep's labels.
void select_tasks(SweepGrid& grid, const std::vector<std::string>& labels);

// The stable name of a run.
std::string run_name(const std::string& label, const std::string& env, const std::string& quality,
                     double alpha, int seed);
// α as it appears in names: shortest decimal ("1", "0.5", "0.25").
std::string alpha_text(double alpha);

}  // namespace gairl
