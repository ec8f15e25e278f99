// What a study produced, read back (docs/study.md "What the study produces"): the participants'
// session folders OUT/sessions/a<ARRIVAL>/<STEP_ID>/run-N/ beside the store, and `gairl study
// export`, which turns each into a Minari-layout dataset — the shown steps (shown.jsonl) with the
// person's presses and their credit (feedback-web.jsonl) and the session's metadata.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gairl/server/study_config.h"
#include "gairl/server/study_store.h"

namespace gairl {

// The study file of the study folder `out`: `file` when given, else OUT/study.toml; a
// ConfigError saying to give --study when neither is there. The store checks it is that study's.
StudyConfig load_study_of(const std::filesystem::path& out, const std::string& file);

// A session step of a participant whose folder holds at least one run.
struct StudySessionFound {
  StudyParticipant participant;
  std::string step_id;
  int step_index = -1;                      // into the study's steps
  std::filesystem::path dir;                // study_session_dir(…)
  std::vector<std::filesystem::path> runs;  // its run-N folders, then restart-K/run-N ones
};
// Every participant's session steps found on disk, in arrival order then the participant's order.
std::vector<StudySessionFound> study_sessions_found(const StudyStore& store,
                                                    const std::filesystem::path& out);

struct StudyExportResult {
  std::vector<std::filesystem::path> datasets;  // one per session found
  int64_t episodes = 0, steps = 0, presses = 0;
};
// `gairl study export`: writes DATASET/a<ARRIVAL>-<STEP_ID>/ (a Minari dataset per session) and
// DATASET/index.json. Refuses (ConfigError) a DATASET that exists; writes into a temporary
// folder beside it, renamed when complete, so no partial export is ever under its name.
StudyExportResult export_study(const StudyStore& store, const std::filesystem::path& out,
                               const std::filesystem::path& dataset);

}  // namespace gairl
