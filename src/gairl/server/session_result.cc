// The live run's end-of-run result.
#include "gairl/server/session_result.h"

#include <fmt/format.h>

#include "gairl/core/error.h"
#include "gairl/experiment/report.h"

namespace gairl {

namespace fs = std::filesystem;

namespace {

const nlohmann::json& summary_field(const nlohmann::json& j, const char* key, const char* path) {
  if (!j.is_object() || !j.contains(key))
    throw IoError(
        fmt::format("run summary: field '{}' missing (a finished run's summary.json "
                    "has it)",
                    path));
  return j[key];
}

// The task's reference return and what it is; null when there is none (or it cannot be read).
std::pair<nlohmann::json, nlohmann::json> task_optimum(const std::string& env) {
  try {
    const TaskReference r = builtin_reference(env);
    return {r.optimal, r.source};
  } catch (const Error&) {
    return {nullptr, nullptr};
  }
}

// The line saying which Part 2 policy was kept, when it is the best one ("" for the last).
std::string kept_policy_text(const nlohmann::json& kept) {
  if (kept.value("policy", "last") != "best") return "";
  const nlohmann::json& last = kept.at("last");
  return fmt::format(
      "  kept: the best Part 2 policy by its greedy evaluations ({:.1f} at env step {}); the "
      "last policy's final evaluation {:.1f} ± {:.1f}\n",
      kept.at("curve_return").get<double>(), kept.at("env_steps").get<int64_t>(),
      last.at("mean").get<double>(), last.at("std").get<double>());
}

}  // namespace

std::string replay_command(const fs::path& policy_dir) {
  const std::string p = policy_dir.string();
  const bool plain = !p.empty() && p.find_first_not_of(
                                       "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOP"
                                       "QRSTUVWXYZ0123456789_./+-:=@,") == std::string::npos;
  std::string quoted = "'";
  for (char c : p) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return "gairl serve --replay " + (plain ? p : quoted + "'");
}

nlohmann::json session_result(const nlohmann::json& summary, const fs::path& run_dir) {
  const nlohmann::json& gairl =
      summary_field(summary_field(summary, "agents", "agents"), "gairl", "agents.gairl");
  const nlohmann::json& eval = summary_field(gairl, "eval", "agents.gairl.eval");
  const nlohmann::json& demos = summary_field(summary, "demonstrations", "demonstrations");
  const fs::path policy_dir =
      run_dir / summary_field(gairl, "policy", "agents.gairl.policy").get<std::string>();
  const auto [optimum, optimum_source] =
      task_optimum(summary_field(summary, "env", "env").get<std::string>());
  nlohmann::json kept = {{"policy", "last"}};
  if (gairl.contains("kept")) kept = gairl["kept"];
  return {{"return", summary_field(eval, "mean", "agents.gairl.eval.mean")},
          {"return_std", summary_field(eval, "std", "agents.gairl.eval.std")},
          {"episodes", summary_field(eval, "episodes", "agents.gairl.eval.episodes")},
          {"env_steps", summary_field(gairl, "env_steps", "agents.gairl.env_steps")},
          {"feedback", summary_field(summary, "feedback", "feedback")},
          {"demos_return", summary_field(demos, "mean", "demonstrations.mean")},
          {"demos_source", demos.value("source", "")},
          {"optimum", optimum},
          {"optimum_source", optimum_source},
          {"policy_dir", policy_dir.string()},
          {"replay_command", replay_command(policy_dir)},
          {"run_dir", run_dir.string()},
          {"kept", kept}};
}

std::string session_result_text(const nlohmann::json& r) {
  const std::string optimum =
      r["optimum"].is_number() ? fmt::format("{:.1f}", r["optimum"].get<double>()) : "none known";
  return fmt::format(
             "gairl serve: run finished: GAIRL return {:.1f} ± {:.1f} over {} episodes; "
             "demonstrations "
             "{:.1f}; task optimum {}\n  run folder {}\n  policy {}\n  watch it: {}\n",
             r["return"].get<double>(), r["return_std"].get<double>(), r["episodes"].get<int64_t>(),
             r["demos_return"].get<double>(), optimum, r["run_dir"].get<std::string>(),
             r["policy_dir"].get<std::string>(), r["replay_command"].get<std::string>()) +
         kept_policy_text(r.value("kept", nlohmann::json::object()));
}

}  // namespace gairl
