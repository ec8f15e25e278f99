// SimulatedTrainer: a FeedbackSource that imitates a person watching the agent, so experiments
// reproduce without one. It judges shown steps with an Oracle (good if advantage >= -margin),
// gives +N / -N when the task's goal is reached / failed (outcome.h), and models a person's
// sparsity, mistakes, reaction delay and limited patience with the knobs below.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "gairl/core/rng.h"
#include "gairl/core/settings.h"
#include "gairl/feedback/credit.h"
#include "gairl/feedback/feedback_source.h"
#include "gairl/feedback/oracle.h"

namespace gairl {

// Reaction delay from a step appearing to the press about it: none, or uniform on
// [min_delay, max_delay].
enum class DelayKind { kNone, kUniform };
inline SettingNames<DelayKind> setting_names(DelayKind) {
  static constexpr SettingName<DelayKind> names[] = {{DelayKind::kNone, "none"},
                                                     {DelayKind::kUniform, "uniform"}};
  return names;
}
// kJudged: the event names the step the trainer judged (it knows; isolates feedback quality
// from credit assignment). kCredit: the step is inferred from the press time with assign_credit,
// as the live server must do for a person.
enum class Attribution { kJudged, kCredit };

std::string to_string(Attribution a);                       // "judged" | "credit"
Attribution attribution_from_string(const std::string& s);  // throws ConfigError

// The simulated trainer's knobs, as a run's [feedback] table sets them (FeedbackSettings in
// pipeline/gairl_trainer.h is these plus the source's own keys): listed, defaulted and checked
// here only. The defaults are `gairl run`'s; docs/feedback.md gives the reasoning for each.
struct SimulatedTrainerSettings {
  double feedback_probability = 0.1;  // chance of judging an ordinary shown step (+1 / -1); at the
                                      // page's 15 fps about 1.5 presses/s, so that the 4000-press
                                      // budget lasts into Part 2 of a default-sized run
  double mistake_probability = 0.05;  // chance a +1 / -1 judgement has the wrong sign (slips,
                                      // misreading the scene); ±N outcomes are never flipped
  DelayKind delay = DelayKind::kUniform;  // reaction delay from a step appearing to the press
  double min_delay = 0.2;  // s, uniform delay's lower end: simple visual reaction time
  double max_delay = 1.0;  // s, upper end: time to judge, then press; inside Deep TAMER's window
  int64_t budget = 4000;   // presses in the whole run; -1 = unlimited. 4000 ≈ 15 minutes (Deep
                           // TAMER's training sessions) of a busy trainer at 0.3 × 15 fps
  // Presses in Part 1 at most, the rest of `budget` kept for Part 2 (until start_part2(); in tasks
  // with frequent failures the −N presses at the short early episodes spend everything in Part 1);
  // -1 = no limit of its own (the whole budget is first come, first served).
  int64_t part1_budget = -1;
  // Good iff the oracle's advantage >= -margin, in its units. -1 = the task's default, which the
  // caller resolves (default_judgement_margin, pipeline/expert_judge.h): 0 for discrete actions
  // (an action the expert ranks below its own is bad), 0.25 for continuous ones (the RMS distance
  // to the expert's action, in action units; with 0 no continuous action is ever good).
  double margin = -1;
  bool outcome_feedback = true;      // give +N at the task's goal and -N at its failure
  double outcome_probability = 1.0;  // chance of pressing ±N at an outcome it sees; a missed one
                                     // gets no press (a sparse watcher misses most falls)
  template <class V>
  void visit(V& v) {
    v("feedback_probability", feedback_probability);
    v("mistake_probability", mistake_probability);
    v("delay", delay);
    v("min_delay", min_delay);
    v("max_delay", max_delay);
    v("budget", budget, limits::kBudget);
    v("part1_budget", part1_budget, limits::kBudget);
    v("margin", margin);
    v("outcome_feedback", outcome_feedback);
    v("outcome_probability", outcome_probability);
  }
  void validate(const SettingsContext& c) const;
};

// What a SimulatedTrainer is built with: the settings (margin resolved to a value >= 0) and how
// presses become events, which only code sets (tests and measurements).
struct SimulatedTrainerConfig : SimulatedTrainerSettings {
  Attribution attribution = Attribution::kJudged;  // how a press becomes events (see above)
  CreditConfig credit;  // the credit assignment used when attribution is kCredit
  // SimulatedTrainerSettings' checks, margin >= 0, and `credit` when it is used.
  void validate(const SettingsContext& c) const;
};

struct SimulatedTrainerStats {
  int64_t observed = 0;   // steps observed
  int64_t presses = 0;    // key presses made; what the budget counts
  int64_t delivered = 0;  // presses handed out by take_feedback
  int64_t events = 0;     // events handed out (more than presses in kCredit mode)
  int64_t positive = 0;   // presses with value > 0 (+1 and +N)
  int64_t negative = 0;   // presses with value < 0 (-1 and -N)
  int64_t goals = 0;      // +N presses
  int64_t failures = 0;   // -N presses
  int64_t mistakes = 0;   // +1 / -1 presses whose sign was flipped
  int64_t dropped = 0;    // presses that no shown step could be credited with (kCredit only)
};

class SimulatedTrainer : public FeedbackSource {
 public:
  // `env_id` selects N (feedback_scale) and the goal/failure rules; unknown id: ConfigError, as
  // for a config that fails validate() (messages begin "simulated trainer: ").
  SimulatedTrainer(std::string env_id, std::shared_ptr<Oracle> oracle,
                   SimulatedTrainerConfig config, uint64_t seed);

  // Judges the step (maybe), then delivers every press whose time (shown time + delay) has come:
  // a press is received at the first observed step shown at or after it. Throws InvalidState if
  // shown times go backwards.
  void observe(const ShownStep& step) override;
  std::vector<FeedbackEvent> take_feedback() override;
  void start_part2() override { part_ = 2; }
  bool checkpointable() const override { return true; }
  nlohmann::json save_state() const override;  // RNG, counts, presses not yet due, …
  void load_state(const nlohmann::json& state, const std::string& source) override;

  int64_t events_used() const { return stats_.presses; }  // counted against the budget
  int64_t pending() const { return static_cast<int64_t>(pending_.size()); }  // pressed, not due
  const SimulatedTrainerStats& stats() const { return stats_; }
  const SimulatedTrainerConfig& config() const { return config_; }
  int scale() const { return scale_; }

 private:
  struct Press {
    int64_t index;
    double value;
    StepId judged;
    double time;  // s, when the key was pressed
  };
  void deliver(const Press& p, const ShownStep& now);

  std::string env_id_;
  std::shared_ptr<Oracle> oracle_;
  SimulatedTrainerConfig config_;
  int scale_;
  Rng rng_;
  SimulatedTrainerStats stats_;
  std::vector<Press> pending_;
  std::vector<FeedbackEvent> ready_;
  std::deque<ShownTime> shown_;  // recent display times, for kCredit
  double last_time_ = -1e300;
  int part_ = 1;  // part1_budget applies while 1
};

}  // namespace gairl
