// What a feedback source sees (ShownStep: a step as it was shown) and the FeedbackSource
// interface that a person behind the web page, the SimulatedTrainer and FeedbackReplay implement.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gairl/core/space.h"
#include "gairl/core/types.h"
#include "gairl/feedback/feedback_event.h"

namespace gairl {

struct ShownStep {
  std::string run;        // run id
  int episode = 0;        // episode index in the run
  int step = 0;           // 0-based index of the step (obs, action -> next_obs) inside the episode
  Vec obs;                // observation the action was chosen in
  Action action;          // the action taken
  double shown_time = 0;  // s, when this step appeared on the (real or simulated) display
  Vec next_obs;           // observation after the step
  std::optional<double> reward;  // the task's true reward, when the source may see it (goal and
                                 // failure detection only, e.g. LunarLander's ±100)
  bool terminated = false;       // Gymnasium semantics: the MDP ended
  bool truncated = false;        // the time limit ended the episode
  // Extra facts for goal/failure detection; {"goal": true} or {"failure": true} overrides the
  // task's rule (see outcome.h). Null when absent.
  nlohmann::json info;

  StepId id() const { return {episode, step}; }
};

// A step the source showed itself, not one of the run's: the (s, a) an event naming it labels.
struct ShownPair {
  Vec obs;     // observation the action was chosen in
  Vec action;  // the action, flat-encoded (Space::encode)
};

class FeedbackSource {
 public:
  virtual ~FeedbackSource() = default;
  virtual void observe(const ShownStep& step) = 0;         // a step as it was shown
  virtual std::vector<FeedbackEvent> take_feedback() = 0;  // what arrived since the last call
  // The run has moved on to Part 2 (Algorithm 1). Sources with a budget per part (the simulated
  // trainer's part1_budget) lift Part 1's limit; others ignore it.
  virtual void start_part2() {}
  // The (s, a) of step `id` when the source showed that step itself (the live page's display of
  // the current policy in its own environment, `gairl serve --pace session`); nullopt for a step
  // it did not show (the run's own steps are resolved by the run).
  virtual std::optional<ShownPair> shown_pair(StepId /*id*/) const { return std::nullopt; }
  // A checkpoint of the source's whole state (JSON), for an agent that resumes mid-training.
  // Sources that cannot be resumed (a person) say so: checkpointable() false, and save_state /
  // load_state throw InvalidState.
  virtual bool checkpointable() const { return false; }
  virtual nlohmann::json save_state() const;
  // IoError naming `source` for a state this source did not write.
  virtual void load_state(const nlohmann::json& state, const std::string& source);
};

}  // namespace gairl
