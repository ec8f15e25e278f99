// When a shown step reaches a task's goal (R_h = +N) or fails it (R_h = -N): the per-task rules
// behind the simulated trainer's ±N (documented in docs/feedback.md).
#pragma once

#include <string>

#include "gairl/feedback/feedback_source.h"

namespace gairl {

enum class StepOutcome { kNone, kGoal, kFailure };

// A task's rules are the `outcome` of its row in envs/task_profile.cc (the table there lists
// them, e.g. CartPole-v1: terminated = failure, truncated at the limit = goal); a step with info
// {"goal": true} / {"failure": true} overrides them. A step that is both terminated and
// truncated counts as terminated. Unknown id: ConfigError.
StepOutcome step_outcome(const std::string& env_id, const ShownStep& step);

// Throws ConfigError for an id without a row in the task table.
void check_outcome_rules(const std::string& env_id);

}  // namespace gairl
