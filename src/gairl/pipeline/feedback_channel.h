// FeedbackChannel: what connects an agent's environment steps to the feedback R_h in both parts of
// Algorithm 1. Every step goes to the feedback source (simulated trainer, replayed log or a
// person) as it would be shown on a display at `fps`; arriving feedback is kept, and when a batch
// is due (every `train_every` steps) store_feedback appends it to the feedback log (one durable
// write per batch) and stores it as labelled pairs, resolved to the (s, a) each event names (a
// step of the agent's, or one the source showed itself: FeedbackSource::shown_pair), in the
// part's buffer (B1 in Part 1, B2 in Part 2). H's update on that buffer is the caller's
// (algorithm1.cc: update_h).
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "gairl/core/space.h"
#include "gairl/feedback/feedback_log.h"
#include "gairl/feedback/feedback_source.h"
#include "gairl/feedback/human_reward_net.h"
#include "gairl/nn/tensor.h"

namespace gairl {

struct FeedbackCounts {
  int64_t events = 0;      // key presses received (pieces of one credit-split press count once)
  int64_t positive = 0;    // presses with R_h > 0
  int64_t negative = 0;    // presses with R_h < 0
  int64_t labels = 0;      // labelled pairs stored (more than presses when credit is split)
  int64_t unresolved = 0;  // labels naming a step no longer (or never) in the history
  int64_t h_updates = 0;   // RMSprop steps of H driven by feedback
};
// As summary.json and the GAIRL stage record hold them (nlohmann::json conversions).
void to_json(nlohmann::json& j, const FeedbackCounts& c);
void from_json(const nlohmann::json& j, FeedbackCounts& c);

class FeedbackChannel {
 public:
  // Keeps references; all must outlive the channel. `log` may be null (no log written).
  FeedbackChannel(std::string run_id, FeedbackSource& source, const Space& action_space,
                  FeedbackLog* log, double fps, int train_every);

  // Where the next feedback is logged (null: not logged; a resumed run's Part 1).
  void set_log(FeedbackLog* log) { log_ = log; }
  // Episodes are numbered across the whole run: the source sees episode offset + local episode,
  // so Part 2's first episode follows Part 1's last.
  void start_part(int episode_offset) { offset_ = episode_offset; }
  int next_episode() const { return max_episode_ + 1; }

  // One environment step (local episode index and 0-based step inside it): shown to the source,
  // whose feedback that arrived is kept for store_feedback.
  void observe(int episode, int step, const Vec& obs, const Action& action, const Vec& next_obs,
               double reward, bool terminated, bool truncated);
  // After the step that completes a batch: every train_every steps shown.
  bool batch_due() const { return shown_ % train_every_ == 0; }
  // Logs the feedback that arrived since the last call and stores it in `buffer` as labelled
  // pairs; false (and nothing done) when none arrived.
  bool store_feedback(LabelledPairs& buffer);
  // H's RMSprop steps taken on the stored feedback, for counts().h_updates.
  void count_h_updates(int64_t n) { counts_.h_updates += n; }

  const FeedbackCounts& counts() const { return counts_; }

  // The channel's state for a checkpoint inside Part 2 (display clock, step history, feedback not
  // yet stored, counts; the source's state under "source"); load_state restores it. H and the
  // buffers are saved by their owners.
  void save_state(TensorMap& tensors, nlohmann::json& state, const std::string& prefix) const;
  void load_state(const TensorMap& tensors, const nlohmann::json& state, const std::string& prefix,
                  const std::string& source);

 private:
  struct Pair {
    Vec obs;
    Vec action;
  };
  std::string run_;
  FeedbackSource& source_;
  const Space& act_space_;
  FeedbackLog* log_;
  double dt_;
  int train_every_;
  int offset_ = 0;
  int max_episode_ = -1;
  int64_t shown_ = 0;
  std::map<StepId, Pair> history_;
  std::deque<StepId> order_;
  std::vector<FeedbackEvent> pending_;
  int64_t last_press_ = -2;
  FeedbackCounts counts_;
};

}  // namespace gairl
