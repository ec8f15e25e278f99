// `gairl study replay`: a recorded person's presses played into a new run (study_replay.h).
#include "gairl/server/study_replay.h"

#include <fmt/format.h>

#include <cstdio>
#include <fstream>
#include <map>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/core/settings.h"
#include "gairl/feedback/feedback_log.h"
#include "gairl/feedback/feedback_replay.h"
#include "gairl/rl/run_output.h"
#include "gairl/server/shown_log.h"
#include "gairl/server/study_output.h"

namespace gairl {

namespace fs = std::filesystem;

namespace {

// FeedbackReplay of the session's feedback.jsonl, with the display's pairs its events name.
class StudyReplaySource : public FeedbackSource {
 public:
  StudyReplaySource(FeedbackReplay replay, std::map<StepId, ShownPair> pairs)
      : replay_(std::move(replay)), pairs_(std::move(pairs)) {}
  void observe(const ShownStep& step) override { replay_.observe(step); }
  std::vector<FeedbackEvent> take_feedback() override { return replay_.take_feedback(); }
  std::optional<ShownPair> shown_pair(StepId id) const override {
    auto it = pairs_.find(id);
    if (it == pairs_.end()) return std::nullopt;
    return it->second;
  }
  const FeedbackReplay& replay() const { return replay_; }

 private:
  FeedbackReplay replay_;
  std::map<StepId, ShownPair> pairs_;
};

// The participant's session folder's last finished run.
fs::path study_replayed_run(const StudyStore& store, const fs::path& out,
                            const StudyReplayRequest& r) {
  if (!store.by_id(r.participant))
    throw ConfigError(fmt::format("{}: no participant '{}' in {}", out.string(),
                                  r.participant.substr(0, 64), store.path().string()));
  std::string there;
  for (const StudySessionFound& s : study_sessions_found(store, out)) {
    if (s.participant.id != r.participant) continue;
    there += (there.empty() ? "" : ", ") + s.step_id;
    if (s.step_id != r.session) continue;
    for (auto it = s.runs.rbegin(); it != s.runs.rend(); ++it)
      if (fs::exists(*it / "summary.json") && fs::exists(*it / "feedback.jsonl")) return *it;
    throw ConfigError(
        fmt::format("{}: no finished run (summary.json) there to replay", s.dir.string()));
  }
  throw ConfigError(fmt::format(
      "{}: participant '{}' has no session '{}' on disk (sessions found: "
      "{})",
      out.string(), r.participant, r.session.substr(0, 64), there.empty() ? "none" : there));
}

}  // namespace

StudyReplayResult replay_study_session(const StudyStore& store, const fs::path& study_out,
                                       const StudyReplayRequest& r) {
  StudyReplayResult res;
  res.session_run = study_replayed_run(store, study_out, r);
  const fs::path summary_file = res.session_run / "summary.json";
  const nlohmann::json recorded = read_json_file(summary_file).at("config");
  const GairlRunConfig session = settings_from_json<GairlRunConfig>(
      recorded, SettingsContext{summary_file.string(), "config", nullptr});
  const fs::path log = res.session_run / "feedback.jsonl";
  // The session's settings, played back from its log, then the request's --set.
  std::vector<std::string> set = {"feedback.source=\"replay\"",
                                  "feedback.replay_log=" + detail::toml_value(log.string())};
  set.insert(set.end(), r.set.begin(), r.set.end());
  const fs::path dir = r.out.empty() ? default_run_dir(session.env, "study-replay",
                                                       static_cast<uint64_t>(session.seed))
                                     : r.out;
  std::error_code ec;
  if (fs::exists(dir / "feedback.jsonl", ec))
    throw ConfigError("--out " + dir.string() + ": already holds a run");
  fs::create_directories(dir, ec);
  if (ec) throw IoError(dir.string() + ": cannot create folder (" + ec.message() + ")");
  const fs::path base = dir / "session-config.toml";
  write_file_atomic(base, "# The replayed session's settings (" + summary_file.string() +
                              "); the replay's --set go on top.\n" + settings_to_toml(session));
  const GairlRunConfig cfg = load_gairl_config(base, set);
  StudyReplaySource source(FeedbackReplay::from_log(log, cfg.env),
                           shown_pairs(load_shown_log(res.session_run / kShownLogFile)));
  GairlRunOptions opt;
  opt.out_dir = dir;
  opt.source = &source;
  opt.gairl_only = true;  // as the live session ran it
  // A session-paced session kept Part 2's best policy (docs/web.md): the replay does too.
  opt.keep_best_part2 =
      load_feedback_log(res.session_run / "feedback-web.jsonl").header.meta.value("pace", "") ==
      "session";
  opt.progress = r.progress;
  res.run = run_gairl(cfg, opt);
  bool partial = false;
  res.coverage =
      replay_coverage(log.string(), source.replay().delivered(), source.replay().total(), &partial);
  return res;
}

}  // namespace gairl
