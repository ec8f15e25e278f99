// `gairl report`: reads finished runs (summary.json, curves/*.csv, run.json), aggregates seeds
// (mean and Student-t 95 % CI), and writes the paper's figures as SVG — learning curves (Figs.
// 2–8), the α sweep (Fig. 1), the final policies' variance (Fig. 9) — an HTML page with a table
// per task, and report.json with every number shown.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gairl/experiment/stats.h"

namespace gairl {

// What a task's returns are normalized against: (R − low) / (optimal − low), so the optimal
// policy is 1 (the paper's Fig. 1) and `low` is 0.
struct TaskReference {
  double optimal = 0;
  double low = 0;
  std::string source;            // how `optimal` was measured, shown under the figures
  double optimal_variance = -1;  // variance of the optimal policy over 10 test runs; < 0 unknown
};

// The measured return of a shipped optimal demonstrator: data/demonstrators/<env>/optimal's
// policy.json, extra.reference_eval (`gairl demos select` writes it). IoError naming the file
// when the folder, the record or one of its numbers is missing.
struct DemonstratorReturn {
  double mean = 0;
  double std = 0;
  int episodes = 0;
  uint64_t seed = 0;
};
DemonstratorReturn demonstrator_return(const std::string& env);

// The built-in reference of a task: its row's `reference` in envs/task_profile.cc, with the
// demonstrator's measured return where the row names it (docs/reproduction.md explains each).
// ConfigError if the task has no row; IoError as demonstrator_return.
TaskReference builtin_reference(const std::string& env);
// The paper's short label (the task's row): CO / CS (CartPole optimal / suboptimal), MC, LL, IDP,
// HP, HC; "<env>-<quality>" for an id without a row.
std::string paper_label(const std::string& env, const std::string& quality);

// One finished run.
struct RunResult {
  std::filesystem::path dir;
  // `task` is the sweep task's label; `label` the report's group label: the same, or
  // "<task>-<quality>" when the task's runs come with several demonstration qualities.
  std::string label, task, env, quality;
  double alpha = 0;
  int seed = 0;
  nlohmann::json summary;
  std::map<std::string, CurveXY> curves;  // agent → learning curve (curves/<agent>.csv)
  // Agents this run did not train (`gairl run --gairl-only`, a sweep's baselines_once) taken
  // from the run of the same label, quality and seed at another α that did: agent → its folder.
  std::map<std::string, std::filesystem::path> borrowed;
  // The run's settings without seed and α (settings added since it ran at their defaults): what
  // the runs of one label share.
  nlohmann::json settings;
};

// Every finished run at or below `dirs` (folders holding summary.json). References come from
// any sweep-*.json found there (a task's `optimal`/`low`), else builtin_reference. IoError for a
// path that does not exist; ConfigError when nothing finished is found, when two runs of one
// label were run with other settings (a reduced and a full budget: their seeds must not be
// averaged), or when one label, α and seed is there twice; both name the folders.
struct LoadedResults {
  std::vector<RunResult> runs;
  std::map<std::string, TaskReference> references;  // by label
  std::vector<std::string> skipped;                 // folders without a complete summary.json
  // Runs with GAIRL only whose other agents no run of the same label, quality and seed has.
  std::vector<std::string> incomplete;
};
LoadedResults load_results(const std::vector<std::filesystem::path>& dirs);
// A run's curves/<agent>.csv (env_steps,mean,…): x = env steps, y = mean return. IoError naming
// the file and line for a malformed line; a missing file is an empty curve.
CurveXY read_curve(const std::filesystem::path& file);

// One agent over the seeds of a group.
struct AgentAggregate {
  MeanCi ret;         // final mean true return (per 100 episodes)
  MeanCi normalized;  // the same, normalized with the task's reference
  MeanCi variance;    // variance over the final policy's test runs (stability analysis)
  MeanCi env_steps, wall_s, feedback;  // env steps, wall time (s), feedback events used
  AlignedCurve curve;                  // learning curve, mean and CI per env step
  // α of the runs this agent's numbers come from, when they are not the group's own
  // (RunResult::borrowed); empty otherwise.
  std::vector<double> from_alpha;
};

// The runs of one task at one α.
struct GroupAggregate {
  std::string label, env, quality;
  double alpha = 0;
  std::vector<int> seeds;
  TaskReference reference;
  MeanCi demos;           // demonstrations' mean return, over seeds
  MeanCi demos_pooled;    // over all demonstrated episodes of the group (n = episodes)
  MeanCi demos_variance;  // variance of the demonstrated returns, over seeds
  std::map<std::string, AgentAggregate> agents;
  bool paper_alpha = false;  // α is the paper's for this task (Figs. 2–9 use these groups)
};

std::vector<GroupAggregate> aggregate(const LoadedResults& results);

struct ReportFiles {
  std::vector<std::filesystem::path> svg, png;
  std::filesystem::path html, json;
};

// Writes the figures, index.html and report.json into `out`; PNG copies when rsvg-convert is on
// the PATH.
ReportFiles write_report(const std::vector<GroupAggregate>& groups,
                         const std::filesystem::path& out);

// Agents in the paper's order; those of a group present in `names`.
const std::vector<std::string>& agent_order();
std::string agent_title(const std::string& agent);  // "GAIRL", "DQND", …

// How the HTML tables and `gairl report`'s summary lines show a number over seeds: "12.3 ± 4.5"
// (mean ± 95 % half-width), the mean alone from one value, "–" from none.
std::string ci_text(const MeanCi& m, int digits = 1);
std::string seeds_text(const GroupAggregate& g);  // "1 seed", "3 seeds"

}  // namespace gairl
