// LiveDisplay: `gairl serve --pace session`'s display. The learner (run_gairl on the serve
// thread) runs on the session's schedule and hands over copies of its current policy, of H and
// of D (under a mutex, as shared_ptr snapshots); a thread of this class plays that policy in an
// environment of its own (episodes reset from Stream::kLiveDisplay) and shows each step through
// LiveSession::show at the page's frame rate, with H's prediction for the shown (s, a) and the
// learner's reward for it, c_gairl = c_gail + α·H by those copies. Presses on
// those frames are credited to display steps, whose pairs the web source remembers; their episode
// numbers start at kDisplayEpisodeBase, so they never name a step of the learner's.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/server/live_session.h"
#include "gairl/server/web_feedback.h"

namespace gairl {

inline constexpr int kDisplayEpisodeBase = 1'000'000'000;

// The share of `presses` whose sign H agrees with (H's weighted mean over the pairs each was
// credited to), and how many there were; nullopt when there are none.
std::optional<std::pair<double, int>> h_agreement(
    const HumanRewardNet& h, const std::vector<WebFeedbackSource::RecentPress>& presses);

class LiveDisplay {
 public:
  LiveDisplay(LiveSession& session, const GairlRunConfig& config);
  ~LiveDisplay();  // finish()es, errors dropped
  LiveDisplay(const LiveDisplay&) = delete;
  LiveDisplay& operator=(const LiveDisplay&) = delete;

  // Sets the run's hooks for session pace: each learner step is paced by the session's schedule
  // (LiveSession::learner_step) after check(); policies and H are handed over here, H's
  // agreement with `source`'s recent presses goes to the session's metrics.
  void attach(GairlRunOptions& options, const WebFeedbackSource& source);
  void start();  // the display thread; it shows nothing before the first policy
  // Learner thread: the current policy / H after it learnt. The display acts by the newest from
  // its next step on.
  void hand_policy(const LivePolicy& policy);
  void hand_h(const HumanRewardNet& h);
  // Learner thread: Part 1's discriminator after its latest round (Part 2 keeps the last). With
  // H, the display's frames carry the learner's reward c_gairl = c_gail + α·H for the shown step.
  void hand_d(const Discriminator& d);
  // Learner thread, each step: rethrows what ended the display thread with an error.
  void check();
  // Ends the display thread and joins it; rethrows its error (not an interruption).
  void finish();

  int64_t policy_version() const;  // policies handed over so far
  int64_t h_version() const;       // H snapshots handed over so far

 private:
  struct Snapshot {
    std::shared_ptr<const ActFn> act;
    std::shared_ptr<const HumanRewardNet> h;
    std::shared_ptr<const Discriminator> d;  // the display thread's own copy (D has scratch)
    int part = 1;
    int64_t version = 0;  // policy_version() when taken
  };
  void run();
  void play(Env& env, int episode,
            Snapshot snap);          // one episode; returns early when the part changes
  std::optional<Snapshot> latest();  // waits for the first policy; nullopt once finishing
  // c_gairl = c_gail + α·H of the shown step by the snapshot's D and H; NaN before both came.
  static double display_gairl_reward(const Snapshot& snap, double alpha, const ShownPair& pair,
                                     const StepResult& r);

  LiveSession& session_;
  const GairlRunConfig& config_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  Snapshot snap_;
  int64_t h_version_ = 0;
  bool done_ = false;
  std::exception_ptr error_;
  std::atomic<bool> failed_{false};
  std::thread thread_;
};

}  // namespace gairl
