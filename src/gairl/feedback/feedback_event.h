// One piece of human evaluative feedback (the paper's R_h, Section IV: +N goal, +1 good, -1 bad,
// -N fail), the task's scale N, the check that a value is one of the four, and JSON conversion.
#pragma once

#include <compare>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace gairl {

// Names one shown step of a run: the episode and the 0-based step index inside it.
struct StepId {
  int episode = 0;
  int step = 0;
  auto operator<=>(const StepId&) const = default;
};

// Who gave the feedback.
enum class FeedbackOrigin { kSimulated, kPerson };

std::string to_string(FeedbackOrigin origin);                      // "simulated" | "person"
FeedbackOrigin feedback_origin_from_string(const std::string& s);  // throws ConfigError

// The four kinds of R_h (paper, Section IV).
enum class FeedbackKind { kGoal, kGood, kBad, kFail };

struct FeedbackEvent {
  std::string run;   // run id the feedback belongs to
  int episode = 0;   // episode of the step the feedback is attributed to
  int step = 0;      // 0-based step index inside that episode
  double value = 0;  // R_h: +N, +1, -1 or -N (N = feedback_scale(env))
  FeedbackOrigin source = FeedbackOrigin::kSimulated;
  double time_given = 0;     // when the key was pressed, client clock, seconds
  double time_received = 0;  // when the server (or the pipeline) got it, server clock, seconds
  // Extensions beyond the field list, needed for credit assignment and exact replay:
  double weight = 1.0;  // credit-assignment share of this press given to this step, (0, 1]
  int64_t press = -1;   // index of the key press in its run; events split by credit share it
  StepId received_at;   // latest step shown when the event arrived; FeedbackReplay delivers
                        // the event right after observing this step again

  StepId step_id() const { return {episode, step}; }
  bool operator==(const FeedbackEvent&) const = default;
};

// N of the task (paper, Section IV): its row's feedback_scale in envs/task_profile.cc (2 for
// CartPole-v1 … 6 for MountainCar-v0). Unknown id: ConfigError listing the known ids.
int feedback_scale(const std::string& env_id);

// +n, +1, -1 or -n.
double feedback_value(FeedbackKind kind, int n);

// Throws ConfigError unless `value` is exactly one of +n, +1, -1, -n; the message names `what`
// (e.g. "POST /api/feedback value" or "CartPole-v1 feedback") and the allowed values.
void check_feedback_value(double value, int n, const std::string& what);

// The kind of a valid value (check it first); for n == 1 (not used by any task) +1 is kGood.
FeedbackKind feedback_kind(double value, int n);

nlohmann::json to_json(const FeedbackEvent& e);
// Throws IoError naming `where` (e.g. "runs/x/feedback.jsonl:17") and the bad or missing field.
// `weight`, `press`, `received_episode` and `received_step` may be absent (defaults above).
FeedbackEvent feedback_event_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace gairl
