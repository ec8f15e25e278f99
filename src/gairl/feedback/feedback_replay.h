// FeedbackReplay: a FeedbackSource that plays a recorded feedback log into a new run, handing
// each event out right after the step at which it originally arrived (its received_at) is
// observed again, so that a deterministic run with the same seed sees the same events at the
// same steps and learns the same H.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "gairl/feedback/feedback_log.h"
#include "gairl/feedback/feedback_source.h"

namespace gairl {

class FeedbackReplay : public FeedbackSource {
 public:
  explicit FeedbackReplay(std::vector<FeedbackEvent> events);
  // Loads the log (a torn last line is left out, as load_feedback_log does; see warning()) of a
  // run on `env`. ConfigError naming the file, the header's environment and `env` when they
  // differ; IoError naming the file and line when the events are not in the order a writer
  // appends them (received step non-decreasing) or a line repeats an earlier event (the same
  // press credited to the same step twice, or an identical line for an event without a press).
  static FeedbackReplay from_log(const std::filesystem::path& path, const std::string& env);

  // Queues the events that arrived at this step in the recorded run, in their recorded order,
  // with `run` set to the new run's id; everything else in them (step, value, times, weight,
  // press, source) is kept. A run shows its steps in order, so events whose step it has passed
  // can no longer be delivered: InvalidState as soon as that holds for every event of the log
  // (a replay that would learn nothing fails early, not after training).
  void observe(const ShownStep& step) override;
  std::vector<FeedbackEvent> take_feedback() override;

  int64_t total() const { return total_; }          // events in the log
  int64_t delivered() const { return delivered_; }  // events handed out so far
  int64_t remaining() const { return total_ - delivered_ - static_cast<int64_t>(ready_.size()); }
  const std::string& warning() const { return warning_; }  // the log's torn-tail warning, if any

 private:
  std::map<StepId, std::vector<FeedbackEvent>> by_step_;
  std::vector<FeedbackEvent> ready_;
  int64_t total_ = 0;
  int64_t delivered_ = 0;
  StepId last_arrival_{};   // the step the log's last event arrived at
  std::string name_ = "the replayed log";
  std::string warning_;
};

// The end-of-run account of a replay: "LOG: N of M events delivered" plus, when some were not,
// why (the run never reached the steps they arrived at). InvalidState with that account when
// none was delivered (a run that learnt nothing from the log it was given); `partial` is set to
// true when only some were (the caller warns).
std::string replay_coverage(const std::string& log, int64_t delivered, int64_t total,
                            bool* partial);

}  // namespace gairl
