// The end of a live training run: the result the page shows and the CLI prints (the final
// `status` event's "result").
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace gairl {

// From the run's summary.json (run_gairl's GairlRunResult::summary) of the run in `run_dir`:
// {"return", "return_std", "episodes" (the final evaluation's), "env_steps", "feedback",
//  "demos_return" (the mean return of the demonstrations the run learnt from, as its summary
//  measured them), "optimum" (the task's reference return where it has one: its maximum, or
//  the shipped optimal demonstrator's measured return; else null), "optimum_source" (what that
//  is), "policy_dir" (the saved GAIRL policy), "replay_command", "run_dir", "kept" (which Part 2
//  policy the run kept and evaluated: the summary's agents.gairl.kept, {"policy": "best",
//  "env_steps", "curve_return", "last": the last policy's final evaluation}, or {"policy":
//  "last"} when it has none)}.
// IoError naming the field when the summary lacks one.
nlohmann::json session_result(const nlohmann::json& summary, const std::filesystem::path& run_dir);

// "gairl serve --replay DIR" (DIR shell-quoted when it needs it).
std::string replay_command(const std::filesystem::path& policy_dir);

// The lines the CLI prints at the end (each ending in '\n').
std::string session_result_text(const nlohmann::json& result);

}  // namespace gairl
