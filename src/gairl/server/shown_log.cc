// ShownLog: the display steps of a session-paced live run, written and read (shown_log.h).
#include "gairl/server/shown_log.h"

#include <fmt/format.h>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/server/live_session.h"

namespace gairl {

namespace fs = std::filesystem;

namespace {

// A float vector as JSON numbers: each float widened to double, whose shortest text reads back
// as the same double and so, narrowed, as the same float (exact round trip).
nlohmann::json shown_vec_json(const Vec& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(static_cast<double>(v[i]));
  return a;
}

Vec shown_vec(const nlohmann::json& a, const std::string& where) {
  if (!a.is_array()) throw IoError(where + " must be an array of numbers");
  Vec v(static_cast<Eigen::Index>(a.size()));
  for (size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_number()) throw IoError(fmt::format("{}[{}] must be a number", where, i));
    v[static_cast<Eigen::Index>(i)] = static_cast<float>(a[i].get<double>());
  }
  return v;
}

nlohmann::json shown_episode_json(const ShownLogEpisode& e) {
  nlohmann::json steps = nlohmann::json::array();
  for (const ShownLogStep& s : e.steps)
    steps.push_back({{"frame", s.frame},
                     {"step", s.step},
                     {"t", s.t},
                     {"obs", shown_vec_json(s.obs)},
                     {"action", shown_vec_json(s.action)},
                     {"reward", s.reward},
                     {"terminated", s.terminated},
                     {"truncated", s.truncated},
                     {"policy", s.policy}});
  return {{"display_episode", e.display_episode},
          {"episode", e.episode},
          {"part", e.part},
          {"first_step", e.steps.empty() ? 0 : e.steps.front().step},
          {"steps", steps},
          {"final_obs", e.final_obs.size() ? shown_vec_json(e.final_obs) : nlohmann::json()},
          {"end", e.end}};
}

ShownLogEpisode shown_episode_from_json(const nlohmann::json& j, const std::string& where) {
  ShownLogEpisode e;
  try {
    e.display_episode = j.at("display_episode").get<int>();
    e.episode = j.at("episode").get<int>();
    e.part = j.at("part").get<int>();
    e.end = j.at("end").get<std::string>();
    const nlohmann::json& steps = j.at("steps");
    if (!steps.is_array() || steps.empty())
      throw IoError(where + ": 'steps' must be a non-empty array");
    for (size_t i = 0; i < steps.size(); ++i) {
      const nlohmann::json& s = steps[i];
      const std::string at = fmt::format("{}: steps[{}]", where, i);
      ShownLogStep st;
      st.frame = s.at("frame").get<int64_t>();
      st.step = s.at("step").get<int>();
      st.t = s.at("t").get<double>();
      st.obs = shown_vec(s.at("obs"), at + ".obs");
      st.action = shown_vec(s.at("action"), at + ".action");
      st.reward = s.at("reward").get<double>();
      st.terminated = s.at("terminated").get<bool>();
      st.truncated = s.at("truncated").get<bool>();
      st.policy = s.at("policy").get<int64_t>();
      e.steps.push_back(std::move(st));
    }
    if (!j.at("final_obs").is_null())
      e.final_obs = shown_vec(j.at("final_obs"), where + ": final_obs");
  } catch (const nlohmann::json::exception& x) {
    throw IoError(fmt::format("{}: not a shown-episode record ({})", where, x.what()));
  }
  return e;
}

}  // namespace

ShownLog::ShownLog(const fs::path& file, const std::string& env, const std::string& run)
    : lines_(DurableLines::create(file, {{"format", kShownLogFormat},
                                         {"version", kShownLogVersion},
                                         {"env", env},
                                         {"run", run},
                                         {"max_steps_per_line", kShownLineMaxSteps}})) {}

void ShownLog::flush_locked(const std::string& end) {
  if (!open_) return;
  pending_.end = end;
  open_ = false;
  lines_->append(shown_episode_json(pending_));
}

void ShownLog::add(int64_t id, double t, const LiveStep& s, const DisplayFrame& f) {
  std::lock_guard lk(mu_);
  if (open_ && pending_.episode != s.episode)
    flush_locked(pending_.part != f.part ? "part" : "closed");
  if (open_ && static_cast<int>(pending_.steps.size()) >= kShownLineMaxSteps) {
    flush_locked("continued");
    pending_.steps.clear();
    open_ = true;  // the same episode goes on in the next line
  }
  if (!open_) {
    pending_ = ShownLogEpisode{};
    pending_.display_episode = f.episode;
    pending_.episode = s.episode;
    pending_.part = f.part;
    open_ = true;
  }
  pending_.steps.push_back(ShownLogStep{id, s.step, t, f.pair.obs, f.pair.action, s.reward,
                                        s.terminated, s.truncated, f.policy});
  pending_.final_obs = f.next_obs;
  if (s.terminated || s.truncated) flush_locked(s.terminated ? "terminated" : "truncated");
}

void ShownLog::close() {
  std::lock_guard lk(mu_);
  flush_locked("closed");
}

LoadedShownLog load_shown_log(const fs::path& file) {
  const LoadedLines loaded = load_json_lines(file);
  LoadedShownLog out;
  out.warning = loaded.warning;
  if (loaded.lines.empty() || loaded.lines[0].value("format", "") != kShownLogFormat)
    throw IoError(
        fmt::format("{}: not a shown-steps log (its first line must have \"format\": "
                    "\"{}\")",
                    file.string(), kShownLogFormat));
  out.header = loaded.lines[0];
  if (out.header.value("version", 0) != kShownLogVersion)
    throw IoError(fmt::format("{}: version {} (this build reads version {})", file.string(),
                              json_excerpt(out.header.value("version", nlohmann::json())),
                              kShownLogVersion));
  for (size_t i = 1; i < loaded.lines.size(); ++i) {
    ShownLogEpisode e =
        shown_episode_from_json(loaded.lines[i], fmt::format("{}: line {}", file.string(), i + 1));
    if (!out.episodes.empty() && out.episodes.back().end == "continued") {
      ShownLogEpisode& prev = out.episodes.back();
      if (prev.episode != e.episode || e.steps.front().step != prev.steps.back().step + 1)
        throw IoError(fmt::format("{}: line {} does not continue episode {} at step {}",
                                  file.string(), i + 1, prev.episode, prev.steps.back().step + 1));
      for (ShownLogStep& s : e.steps) prev.steps.push_back(std::move(s));
      prev.final_obs = std::move(e.final_obs);
      prev.end = e.end;
      continue;
    }
    out.episodes.push_back(std::move(e));
  }
  return out;
}

std::map<StepId, ShownPair> shown_pairs(const LoadedShownLog& log) {
  std::map<StepId, ShownPair> out;
  for (const ShownLogEpisode& e : log.episodes)
    for (const ShownLogStep& s : e.steps)
      out[StepId{e.episode, s.step}] = ShownPair{s.obs, s.action};
  return out;
}

}  // namespace gairl
