// `gairl study replay DIR PARTICIPANT SESSION [--set …]` (docs/study.md): a new GAIRL run whose
// feedback is a recorded person's — the session's feedback.jsonl played back by FeedbackReplay
// (feedback.source = "replay"), each press on a display step resolved to the (s, a) the person
// saw, from the session's shown.jsonl — under the session's recorded settings with --set on top
// (another α, another learner).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/server/study_store.h"

namespace gairl {

struct StudyReplayRequest {
  std::string participant;       // the participant's id, as the store has it
  std::string session;           // the session step's id
  std::vector<std::string> set;  // --set, over the session's recorded settings
  std::filesystem::path out;     // the new run's folder; "" = runs/{env}__study-replay__{seed}__…
  bool progress = true;          // progress lines on stderr
};

struct StudyReplayResult {
  GairlRunResult run;
  std::filesystem::path session_run;  // the recorded run played back
  std::string coverage;               // "LOG: N of M events delivered" (replay_coverage)
};

// ConfigError naming the participant or session when the store or the folder has no such
// finished session (the ones there are listed); the run's own errors otherwise.
StudyReplayResult replay_study_session(const StudyStore& store,
                                       const std::filesystem::path& study_out,
                                       const StudyReplayRequest& request);

}  // namespace gairl
