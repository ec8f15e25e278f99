// Applying a task's goal and failure rules (its row in envs/task_profile.cc).
#include "gairl/feedback/outcome.h"

#include <cmath>

#include "gairl/envs/task_profile.h"

namespace gairl {

namespace {

bool info_flag(const ShownStep& s, const char* key) {
  if (!s.info.is_object()) return false;
  auto it = s.info.find(key);
  return it != s.info.end() && it->is_boolean() && it->get<bool>();
}

StepOutcome outcome_at_end(EndOutcome rule, const ShownStep& s) {
  switch (rule) {
    case EndOutcome::kNone:
      return StepOutcome::kNone;
    case EndOutcome::kGoal:
      return StepOutcome::kGoal;
    case EndOutcome::kFailure:
      return StepOutcome::kFailure;
    case EndOutcome::kByTerminalReward:
      // Without the reward the two ends cannot be told apart.
      if (!s.reward) return StepOutcome::kNone;
      if (std::abs(*s.reward - 100.0) < 1e-6) return StepOutcome::kGoal;
      if (std::abs(*s.reward + 100.0) < 1e-6) return StepOutcome::kFailure;
      return StepOutcome::kNone;
  }
  return StepOutcome::kNone;
}

}  // namespace

void check_outcome_rules(const std::string& env_id) { task_profile(env_id, "goal/failure rules"); }

StepOutcome step_outcome(const std::string& env_id, const ShownStep& s) {
  const OutcomeRules& rules = task_profile(env_id, "goal/failure rules").outcome;
  if (info_flag(s, "failure")) return StepOutcome::kFailure;
  if (info_flag(s, "goal")) return StepOutcome::kGoal;
  if (s.terminated) return outcome_at_end(rules.on_terminated, s);
  if (s.truncated) return outcome_at_end(rules.on_truncated, s);
  return StepOutcome::kNone;
}

}  // namespace gairl
