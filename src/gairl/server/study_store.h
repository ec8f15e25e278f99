// The participants of a study and their durable record (docs/study.md "The store"):
// OUT/study.jsonl, one JSON object a line, every record written and fdatasync'ed before the
// request it answers is acknowledged — arrivals, consent or decline with its time, the condition
// assignment, each step completed, questionnaire answers. Opening the store on an existing
// OUT replays the records, so a restarted `gairl study` continues every participant where they
// were; a torn last line (a kill mid-write, never acknowledged) is cut off and reported.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gairl/core/durable_lines.h"
#include "gairl/server/study_config.h"

namespace gairl {

inline constexpr const char* kStudyStoreFormat = "gairl-study-store";
inline constexpr int kStudyStoreVersion = 1;

struct StudyParticipant {
  std::string id;          // the URL parameter's value, or generated ("p-…")
  std::string token_hash;  // SHA-256 of the capability token (the token itself is not stored)
  int arrival = 0;         // 0-based arrival number
  bool generated = false;  // the id was generated (no URL parameter)
  double arrived = 0;      // Unix time, s
  std::string consent;     // "" (not asked yet), "agreed" or "declined"
  std::string condition;   // "" until assigned
  int order_row = -1;      // the Latin-square row of `order` (-1: not assigned)
  std::vector<std::string> order;  // the session steps' ids in this participant's order
  int step = 0;                    // index into steps(): the step they are at
  std::map<std::string, nlohmann::json> answers;  // questionnaire step id → answers
  std::map<std::string, nlohmann::json> details;  // step id → its completion's "detail"
  double last_seen = 0;                           // Unix time of the last request (not stored)
  bool done() const { return consent == "declined" || step < 0; }
};

// Balanced assignment: the condition with the fewest participants so far (`counts`, one per
// condition); a tie among several is broken by `draw`, uniform in [0, 1), which picks among the
// tied in their listed order.
int balanced_condition(const std::vector<int>& counts, double draw);
// Row r (0-based) of the counterbalancing design over n items: a balanced Latin square
// (Williams) — every item in every position once, and every item followed by every other once —
// of n rows for even n; for odd n, the square's n rows then their mirrors (2n rows).
std::vector<int> latin_square_row(int n, int r);
int latin_square_rows(int n);

// The `gairl serve --out` folder of a participant's live step (practice or session):
// OUT/sessions/a<ARRIVAL>/<STEP_ID> (the arrival number, never the URL's id, names it).
std::filesystem::path study_session_dir(const std::filesystem::path& out, int arrival,
                                        const std::string& step_id);

class StudyStore {
 public:
  // Opens OUT/study.jsonl (creating OUT and the file for a new study), replaying its records.
  // IoError for a store of another study or format, or an unreadable file; `warning` gets the
  // torn-line report ("" when clean).
  StudyStore(const StudyConfig& study, const std::filesystem::path& out);

  // A new participant: `id` from the URL ("" = generate one), `token` their capability. Refuses
  // (InvalidState) an id already used or more than max_participants. Returns the participant.
  StudyParticipant arrive(const std::string& id, const std::string& token);
  // The participant holding `token`, or nullopt. Marks them seen.
  std::optional<StudyParticipant> find(const std::string& token);
  std::optional<StudyParticipant> by_id(const std::string& id) const;
  // The participant's consent step answered (InvalidState when they are not at it). Agreeing
  // assigns their condition and order (recorded); declining ends their study.
  StudyParticipant consent(const std::string& token, bool agree);
  // Step `step_id` done: it must be the participant's current step, and not consent or a
  // questionnaire (their answers complete those). `detail` goes into the record.
  StudyParticipant step_done(const std::string& token, const std::string& step_id,
                             const nlohmann::json& detail = {});
  // The questionnaire `step_id` answered: each answer checked against its item (ConfigError
  // naming the item and the expected value), recorded, the step completed.
  StudyParticipant answer(const std::string& token, const std::string& step_id,
                          const nlohmann::json& answers);

  // The step indices (into the study's steps) this participant walks through: the study's
  // steps, with the session steps in the participant's order once assigned.
  std::vector<int> steps(const StudyParticipant& p) const;
  std::vector<StudyParticipant> participants() const;
  std::map<std::string, int> condition_counts() const;  // assigned participants per condition
  const std::string& warning() const { return warning_; }
  const std::filesystem::path& path() const { return path_; }
  const StudyConfig& study() const { return study_; }

 private:
  void apply(const nlohmann::json& record, const std::string& where);  // mu_ held
  // Writes `record` (durably), then applies it. mu_ held.
  void commit(nlohmann::json record);
  StudyParticipant& at_token(const std::string& token);  // InvalidState when unknown; mu_ held
  nlohmann::json assignment_record() const;              // the next assignment; mu_ held
  void advance(StudyParticipant& p);                     // to the next step

  const StudyConfig& study_;
  std::filesystem::path path_;
  std::unique_ptr<DurableLines> lines_;
  std::string warning_;
  mutable std::mutex mu_;
  std::vector<StudyParticipant> participants_;
  std::map<std::string, size_t> by_token_, by_id_;
};

}  // namespace gairl
