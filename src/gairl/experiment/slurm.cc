// Slurm job-array scripts for sweeps (slurm.h).
#include "gairl/experiment/slurm.h"

#include <fmt/format.h>

#include "gairl/core/error.h"

namespace gairl {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char ch : s) {
    if (ch == '\'')
      q += "'\\''";
    else
      q += ch;
  }
  return q + "'";
}

std::string slurm_script(const SweepGrid& grid, const SlurmSettings& s,
                         const std::filesystem::path& gairl, const std::filesystem::path& workdir) {
  if (grid.runs.empty()) throw ConfigError("sweep: the grid has no runs");
  const size_t n = grid.runs.size();
  std::string t;
  t += "#!/bin/bash\n";
  t += fmt::format("# Slurm job array of sweep {}: {} runs, one array task each.\n", grid.name, n);
  t += "# Submit with `sbatch THIS_FILE`; results land in " + grid.out.string() +
       "/<run name>/ as with `gairl sweep --jobs`.\n";
  t += fmt::format("#SBATCH --job-name=gairl-{}\n", grid.name);
  t += fmt::format("#SBATCH --array=0-{}{}\n", n - 1,
                   s.max_parallel > 0 ? fmt::format("%{}", s.max_parallel) : "");
  t += fmt::format("#SBATCH --cpus-per-task={}\n", s.cpus_per_task);
  t += fmt::format("#SBATCH --mem={}\n", s.mem);
  t += fmt::format("#SBATCH --time={}\n", s.time);
  if (!s.partition.empty()) t += fmt::format("#SBATCH --partition={}\n", s.partition);
  for (const std::string& e : s.extra) t += fmt::format("#SBATCH {}\n", e);
  t += fmt::format("#SBATCH --chdir={}\n", workdir.string());
  t += fmt::format("#SBATCH --output={}/slurm-%A_%a.out\n", grid.out.string());
  t += "set -euo pipefail\n";
  t += "GAIRL=\"${GAIRL:-" + gairl.string() + "}\"\n";
  t += "cd " + shell_quote(workdir.string()) + "\n";
  t += "TASK=\"${SLURM_ARRAY_TASK_ID:?run this file with sbatch (or set SLURM_ARRAY_TASK_ID)}\"\n";
  t += "case \"$TASK\" in\n";
  for (size_t i = 0; i < n; ++i) {
    const RunSpec& r = grid.runs[i];
    t += fmt::format("  {})\n    NAME={}\n    ARGS=(", i, shell_quote(r.name));
    bool first = true;
    for (const std::string& a : r.args(s.cpus_per_task)) {  // --jobs = the task's CPUs
      if (!first) t += ' ';  // (not `(c ? "" : " ") + s`: GCC 12's false -Wrestrict at -O3)
      t += shell_quote(a);
      first = false;
    }
    t += ")\n    RUNJSON=" + shell_quote(r.to_json(s.cpus_per_task).dump()) + "\n    ;;\n";
  }
  t += "  *) echo \"task $TASK: no such run (0-" + std::to_string(n - 1) + ")\" >&2; exit 2;;\n";
  t += "esac\n";
  t += "DIR=" + shell_quote(grid.out.string()) + "/\"$NAME\"\n";
  t += "# A finished run (summary.json with its agents) is not run again.\n";
  t += "if [ -s \"$DIR/summary.json\" ] && grep -q '\"agents\"' \"$DIR/summary.json\"; then\n";
  t += "  echo \"$NAME: finished already\"; exit 0\n";
  t += "fi\n";
  t += "# An unfinished one was killed: --resume (in ARGS) keeps the agents it finished.\n";
  t += "mkdir -p \"$DIR\"\n";
  t += "printf '%s\\n' \"$RUNJSON\" > \"$DIR/run.json\"\n";
  t += "echo \"$NAME: $GAIRL ${ARGS[*]}\"\n";
  t += "exec \"$GAIRL\" \"${ARGS[@]}\" > \"$DIR/run.log\" 2>&1\n";
  return t;
}

}  // namespace gairl
