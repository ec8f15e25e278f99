// The Slurm job-array script of a sweep: one array task per run, each calling `gairl run` for
// its index into the same folder layout as the local runner, so `gairl report` reads either.
#pragma once

#include <filesystem>
#include <string>

#include "gairl/experiment/sweep_config.h"

namespace gairl {

// The script text. `gairl` is the program each task runs (the script's $GAIRL overrides it);
// `workdir` is the folder the tasks cd into (relative paths of the grid are relative to it).
// A task whose folder holds a finished run exits 0 at once; an unfinished folder is continued
// (--resume). Each task's `gairl run --jobs` is the sweep's slurm.cpus_per_task, the CPUs it asks
// Slurm for.
std::string slurm_script(const SweepGrid& grid, const SlurmSettings& slurm,
                         const std::filesystem::path& gairl, const std::filesystem::path& workdir);

// Quotes `s` for bash ('…' with embedded quotes escaped).
std::string shell_quote(const std::string& s);

}  // namespace gairl
