// The study file of `gairl study STUDY.toml` (docs/study.md): the steps a participant walks
// through, the conditions they are assigned to, and the study's own settings. Loading checks
// everything, each session's GAIRL config under every condition included, so a bad study fails
// before the server starts, with a ConfigError naming the file, the key and what was expected.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gairl/pipeline/gairl_trainer.h"

namespace gairl {

// One question of a questionnaire step.
struct StudyItem {
  std::string id;     // key of the answer (letters, digits, '-', '_')
  std::string kind;   // "likert" | "choice" | "text"
  std::string label;  // the question shown
  bool required = true;
  int points = 7;                    // likert: answers 1..points, [2, 101]
  std::string low, high;             // likert: the anchors' labels (may be empty)
  std::vector<std::string> options;  // choice: the answers offered, >= 2, distinct
  int max_chars = 2000;              // text: longest answer, [1, 10000]
};

// The settings of a training session (any `gairl serve` setting; session pace).
struct StudySessionSettings {
  std::filesystem::path config;  // GAIRL config, relative to the study file; "" = built-in
  std::vector<std::string> set;  // --set overrides, before the condition's
  double minutes = 10, part1_share = 0.4, fps = 15;
  std::string credit = "deep_tamer";  // shown | deep_tamer
};

struct StudyStep {
  std::string id;    // unique; default: the type, numbered from the second of a type ("session-2")
  std::string type;  // consent | instructions | practice | session | questionnaire | completion
  std::string text;  // consent, instructions: the text file's content
  std::filesystem::path text_file;  // as resolved (for messages and the download)
  double seconds = 60;              // practice: its length
  std::string env;                  // practice: the task shown (default: the first session's)
  StudySessionSettings session;     // session
  std::vector<StudyItem> items;     // questionnaire
  std::string code, redirect_url;   // completion: at least one of them
};

// A between-participant condition: overrides of every session's settings.
struct StudyCondition {
  std::string name;
  std::vector<std::string> set;  // GAIRL --set overrides, after the session's own
  std::string credit;            // "" = the session's
};

inline constexpr int kStudyMaxParticipants = 100000;

struct StudyConfig {
  std::filesystem::path file;                     // the study file as given
  std::string name;                               // letters, digits, '-', '_'
  uint64_t seed = 0;                              // the assignment's tie draws
  std::string participant_param = "participant";  // URL parameter carrying the participant id
  int max_concurrent = 0;       // training sessions at once; 0 in the file = the cores available
  int max_participants = 1000;  // arrivals accepted, [1, kStudyMaxParticipants]
  // "latin_square" (default): the session steps' order is counterbalanced across participants;
  // "as_listed": every participant does them in the file's order.
  std::string session_order = "latin_square";
  std::vector<StudyStep> steps;
  std::vector<StudyCondition> conditions;  // at least one ("default" when the file has none)

  std::vector<int> session_steps() const;  // indices into steps of the session steps, in order
  // The step index of `id`, or -1.
  int step_index(const std::string& id) const;
};

// The GAIRL config of a session step under a condition: its config file (relative to `dir`, the
// study file's folder) with the step's --set, then the condition's.
GairlRunConfig study_session_run_config(const StudySessionSettings& session,
                                        const StudyCondition& condition,
                                        const std::filesystem::path& dir);

// Reads and checks STUDY.toml (IoError when it cannot be read, ConfigError for anything wrong).
StudyConfig load_study_config(const std::filesystem::path& file);

// The study as the participant's page and the download see it: steps with their texts and
// items, no file paths, no conditions (participants are blind to them).
nlohmann::json study_step_json(const StudyStep& step);

}  // namespace gairl
