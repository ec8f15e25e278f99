// The study's session folders found, and `gairl study export` (study_output.h).
#include "gairl/server/study_output.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <map>

#include "gairl/core/durable_lines.h"
#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/envs/registry.h"
#include "gairl/feedback/feedback_log.h"
#include "gairl/imitation/dataset.h"
#include "gairl/server/serve_run.h"
#include "gairl/server/shown_log.h"

namespace gairl {

namespace fs = std::filesystem;

namespace {

// The run-N folders of a serve folder, N ascending.
// A session step's runs: its run-N folders, then those of each restart-K folder (a study restarted
// during the step starts it over there, docs/study.md "Restart"), K ascending.
std::vector<fs::path> study_run_folders(const fs::path& dir) {
  std::vector<fs::path> runs;
  for (auto& [n, r] : serve_numbered_entries(dir, "run-")) runs.push_back(std::move(r));
  for (const auto& [k, again] : serve_numbered_entries(dir, "restart-"))
    for (auto& [n, r] : serve_numbered_entries(again, "run-")) runs.push_back(std::move(r));
  return runs;
}

// A shown episode as a Minari episode (its steps' observations, then the one after the last).
Episode study_episode(const ShownLogEpisode& e, const Env& env) {
  const Space& as = env.action_space();
  const int T = static_cast<int>(e.steps.size());
  const int obs_dim = env.observation_space().dim();
  Episode ep;
  ep.observations.resize(obs_dim, T + 1);
  ep.actions.resize(as.dim(), T);
  for (int t = 0; t < T; ++t) {
    const ShownLogStep& s = e.steps[static_cast<size_t>(t)];
    ep.observations.col(t) = s.obs;
    const Action a = as.decode(s.action.data());
    if (as.is_discrete())
      ep.actions(0, t) = static_cast<float>(a.index);
    else
      ep.actions.col(t) = a.values;
    ep.rewards.push_back(s.reward);
    ep.terminations.push_back(s.terminated);
    ep.truncations.push_back(s.truncated);
  }
  ep.observations.col(T) = e.final_obs;
  return ep;
}

// Where a shown step landed in the dataset.
struct StudyStepPlace {
  int episode = 0, step = 0;
  int64_t frame = 0;
};

// One session's dataset: every run's shown episodes, the presses of its web logs on them.
Dataset study_session_dataset(const StudyConfig& study, const StudySessionFound& s,
                              int64_t& presses) {
  Dataset d;
  nlohmann::json runs = nlohmann::json::array(), press_list = nlohmann::json::array();
  nlohmann::json episodes = nlohmann::json::array();
  std::unique_ptr<Env> env;
  for (const fs::path& run : s.runs) {
    if (!fs::exists(run / kShownLogFile)) continue;  // ended before anything was shown
    const LoadedShownLog log = load_shown_log(run / kShownLogFile);
    // "run-0", or "restart-1/run-0" for a run after a restart
    const std::string run_name = fs::relative(run, s.dir).generic_string();
    const std::string env_id = log.header.value("env", "");
    if (!env) {
      env = make_env(env_id);
      d.info = dataset_info_for(*env);
    } else if (env_id != env->id()) {
      throw IoError(
          fmt::format("{}: a run on {} beside one on {}", run.string(), env_id, env->id()));
    }
    std::map<StepId, StudyStepPlace> places;
    for (const ShownLogEpisode& e : log.episodes) {
      if (e.final_obs.size() != env->observation_space().dim()) continue;  // none recorded
      const int index = static_cast<int>(d.episodes.size());
      for (const ShownLogStep& st : e.steps)
        places[StepId{e.episode, st.step}] =
            StudyStepPlace{index, st.step - e.steps.front().step, st.frame};
      d.episodes.push_back(study_episode(e, *env));
      episodes.push_back({{"run", run_name},
                          {"display_episode", e.display_episode},
                          {"part", e.part},
                          {"end", e.end},
                          {"first_frame", e.steps.front().frame}});
    }
    const LoadedFeedbackLog web = load_feedback_log(run / "feedback-web.jsonl");
    nlohmann::json meta = web.header.meta;
    meta.erase("seed");  // the run's settings have it
    nlohmann::json summary = read_json_file_or_null(run / "summary.json");
    runs.push_back({{"run", run_name},
                    {"live", meta},
                    {"settings", summary.is_null() ? nlohmann::json()
                                                   : summary.value("config", nlohmann::json())},
                    {"finished", !summary.is_null()}});
    for (const FeedbackEvent& ev : web.events) {
      auto it = places.find(ev.step_id());
      press_list.push_back(
          {{"run", run_name},
           {"press", ev.press},
           {"value", ev.value},
           {"weight", ev.weight},
           {"episode", it == places.end() ? nlohmann::json() : nlohmann::json(it->second.episode)},
           {"step", it == places.end() ? nlohmann::json() : nlohmann::json(it->second.step)},
           {"frame", it == places.end() ? nlohmann::json() : nlohmann::json(it->second.frame)},
           {"time_given", ev.time_given},
           {"time_received", ev.time_received}});
    }
  }
  if (!env) throw IoError(s.dir.string() + ": no run there recorded its shown steps (shown.jsonl)");
  std::map<std::pair<std::string, int64_t>, int> distinct;
  for (const nlohmann::json& p : press_list)
    ++distinct[{p["run"].get<std::string>(), p["press"].get<int64_t>()}];
  presses += static_cast<int64_t>(distinct.size());
  const std::string who = fmt::format("a{}-{}", s.participant.arrival, s.step_id);
  d.info.dataset_id = fmt::format("study-{}/{}/{}-v0", study.name, d.info.env_id, who);
  d.info.algorithm_name = "GAIRL (live session)";
  d.info.description = fmt::format(
      "What participant {} of study {} was shown in session step {} (condition {}): the display "
      "of the learner's current policy; gairl.presses holds their presses with the credit of "
      "each on a step (docs/study.md).",
      s.participant.id, study.name, s.step_id, s.participant.condition);
  d.info.gairl = {
      {"study", study.name},
      {"participant", s.participant.id},
      {"participant_id_from", s.participant.generated ? "generated" : study.participant_param},
      {"condition", s.participant.condition},
      {"step", s.step_id},
      {"task", d.info.env_id},
      {"runs", runs},
      {"episodes", episodes},
      {"presses", press_list}};
  return d;
}

}  // namespace

StudyConfig load_study_of(const fs::path& out, const std::string& file) {
  if (!fs::exists(out / "study.jsonl"))
    throw ConfigError(out.string() +
                      ": not a study folder (no study.jsonl, the store `gairl study "
                      "--out` writes)");
  // Default: OUT/study.toml, else the file the store says `gairl study` was started with (as it
  // was given, relative to that command's folder).
  fs::path f = file;
  std::string tried = f.string() + " does not exist";
  if (f.empty()) {
    f = out / "study.toml";
    tried = "no study.toml there";
    const LoadedLines store = load_json_lines(out / "study.jsonl");
    const nlohmann::json h = store.lines.empty() ? nlohmann::json() : store.lines.front();
    if (!fs::exists(f) && h.contains("file") && h["file"].is_string()) {
      f = h["file"].get<std::string>();
      tried = "no study.toml there, and the store's study file " + f.string() + " does not exist";
    }
  }
  if (!fs::exists(f))
    throw ConfigError(
        fmt::format("{}: {}; give the study file the folder was run with (--study STUDY.toml)",
                    out.string(), tried));
  return load_study_config(f);
}

std::vector<StudySessionFound> study_sessions_found(const StudyStore& store, const fs::path& out) {
  std::vector<StudySessionFound> found;
  const StudyConfig& study = store.study();
  std::vector<StudyParticipant> ps = store.participants();
  std::sort(ps.begin(), ps.end(), [](const StudyParticipant& a, const StudyParticipant& b) {
    return a.arrival < b.arrival;
  });
  for (const StudyParticipant& p : ps) {
    for (int i : store.steps(p)) {
      const StudyStep& st = study.steps[static_cast<size_t>(i)];
      if (st.type != "session") continue;
      StudySessionFound s{p, st.id, i, study_session_dir(out, p.arrival, st.id), {}};
      s.runs = study_run_folders(s.dir);
      if (!s.runs.empty()) found.push_back(std::move(s));
    }
  }
  return found;
}

StudyExportResult export_study(const StudyStore& store, const fs::path& out,
                               const fs::path& dataset) {
  std::error_code ec;
  if (fs::exists(dataset, ec))
    throw ConfigError("--out " + dataset.string() +
                      ": exists already; an export never overwrites "
                      "(choose another folder)");
  const std::vector<StudySessionFound> found = study_sessions_found(store, out);
  if (found.empty())
    throw IoError(out.string() +
                  ": no session folder (sessions/a<ARRIVAL>/<STEP>/run-N) of any "
                  "participant; nothing to export");
  fs::path tmp = dataset;
  tmp += fmt::format(".partial-{}", ::getpid());
  fs::remove_all(tmp, ec);
  if (dataset.has_parent_path()) fs::create_directories(dataset.parent_path(), ec);
  StudyExportResult res;
  nlohmann::json index = nlohmann::json::array();
  try {
    for (const StudySessionFound& s : found) {
      int64_t presses = 0;
      const Dataset d = study_session_dataset(store.study(), s, presses);
      const std::string name = fmt::format("a{}-{}", s.participant.arrival, s.step_id);
      write_dataset(tmp / name, d);
      res.datasets.push_back(dataset / name);
      res.episodes += static_cast<int64_t>(d.episodes.size());
      res.steps += d.total_steps();
      res.presses += presses;
      index.push_back({{"dataset", name},
                       {"participant", s.participant.id},
                       {"condition", s.participant.condition},
                       {"step", s.step_id},
                       {"task", d.info.env_id},
                       {"episodes", d.episodes.size()},
                       {"steps", d.total_steps()},
                       {"presses", presses}});
    }
    write_file_atomic(
        tmp / "index.json",
        nlohmann::json{{"study", store.study().name}, {"datasets", index}}.dump(2) + "\n");
    fs::rename(tmp, dataset, ec);
    if (ec)
      throw IoError(fmt::format("--out {}: cannot move the export into place ({})",
                                dataset.string(), ec.message()));
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  return res;
}

}  // namespace gairl
