// LiveSession: what the run thread and the HTTP threads of `gairl serve` share. The run thread
// shows each step through show() (paced to the frame rate, blocked while paused); the page's
// requests change the controls and hand in feedback; every change is published as a
// Server-Sent-Events message that any number of watchers read from one ring.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/server/session_clock.h"
#include "gairl/server/web_feedback.h"

namespace gairl {

// Thrown out of show() (through the trainer) when the page asks for a reset or the server stops;
// not a gairl::Error, so no layer mistakes it for a failure to report.
class SessionInterrupted : public std::exception {
 public:
  explicit SessionInterrupted(bool stop) : stop_(stop) {}
  bool stop() const { return stop_; }  // false: reset (start over)
  const char* what() const noexcept override {
    return stop_ ? "live session stopped" : "live session reset";
  }

 private:
  bool stop_;
};

struct LiveSessionConfig {
  std::string mode = "train";   // "train" (feedback trains the run), "replay" or "watch" (no
                                // training: a saved policy or random actions)
  std::string env;              // task id shown
  double fps = 15;              // frames per second (HIPPO Gym's default; the page's slider 1–60)
  double max_fps = 60;          // upper bound of `speed` requests from the page
  size_t ring = 512;            // SSE messages kept for watchers that fall behind
  size_t max_episodes = 10000;  // episode records kept for the learning curve
  nlohmann::json parts = nlohmann::json::array();  // train: part_texts_json's texts, one per part
  // "display": the run's own steps are shown, training paced to the frame rate (lockstep);
  // "session": the learner runs on `plan`'s schedule (learner_step) and a display of its
  // current policy is shown (show with a DisplayFrame).
  std::string pace = "display";
  SessionPlan plan;  // session pace: minutes, Part 1's share, the parts' budgets
                     // (the page's start control may set plan.minutes while waiting)
};

// What a session-paced display adds to its frame: the shown (s, a) (presses credited to the step
// are resolved to it), H's prediction for it and the part whose policy acts.
struct DisplayFrame {
  ShownPair pair;
  double h = 0;
  int part = 1;
  int64_t policy = 0;  // the version of the policy acting (LiveDisplay::policy_version)
  int episode = 0;     // the display's own episode number, from 0 (the frame's display_episode)
  Vec next_obs;        // the observation after the step (RUN_DIR/shown.jsonl's final_obs)
};

class ShownLog;

class LiveSession {
 public:
  explicit LiveSession(LiveSessionConfig config);

  // ---- run thread ----
  // `gairl serve --wait-start`: status "waiting" until the page's {"action": "start"} (true; its
  // optional "minutes" replaces the plan's) or stop() (false). Call before the first begin_run.
  bool wait_for_start();
  // A new run (train mode: its feedback source; null in replay/watch). Clears the curve. A
  // session-paced training run records its display's steps in RUN_DIR/shown.jsonl (shown_log.h).
  void begin_run(std::shared_ptr<WebFeedbackSource> source, std::string run_dir);
  // The run ended: status "finished" (with the run's summary), "stopped" or "error" (message).
  void end_run(const std::string& status, const nlohmann::json& detail = {});
  // Paces and publishes one step: waits while paused and until the frame is due, then sends its
  // frame. Throws SessionInterrupted when a reset or stop was requested. `display`: a step of the
  // session-paced display (its pair is remembered by the run's source for the presses on it).
  // Returns false (nothing shown) for a display step once close_display() was called.
  bool show(const LiveStep& step, const DisplayFrame* display = nullptr);
  // Session pace: the display ends (the learner is done); its show() calls return false.
  void close_display();
  // Session pace, the learner's thread: one learner step of `part` (1 or 2). Waits while paused
  // and while the learner is ahead of the session's schedule; publishes `progress` at most twice
  // a second. Throws SessionInterrupted when a reset or stop was requested.
  void learner_step(int part);
  // Session pace: the share of the person's recent presses whose sign H now agrees with, sent
  // with the next metrics.
  void set_h_agree(double share, int presses);
  // The learner's latest learning-curve evaluation: kept, sent as "metrics" with "eval".
  void eval(const LiveEval& e);
  // Part `part` (1 or 2; 0: none) is what the run is in now: once per change, its text from
  // config.parts goes out as a "part" event and into the log. Display pace: show() calls it from
  // the step's phase; session pace: learner_step() from the learner's part.
  void start_part(int part);
  // A progress line of the run (shown in the page's log).
  void log(const std::string& line);
  // The learners' news (H's loss, D's accuracies): kept for the snapshot, sent as "metrics".
  void metrics(const LiveMetrics& m);

  // ---- HTTP threads ----
  // POST /api/feedback body. ConfigError: bad body (400); InvalidState: no training run (409).
  nlohmann::json feedback(const nlohmann::json& body);
  // POST /api/control body: {"action": "pause" | "resume" | "reset" | "speed" | "start", "fps": …,
  // "minutes": …} ("fps": speed only; "minutes": start only, optional). InvalidState (409):
  // start when the session is not waiting for it.
  nlohmann::json control(const nlohmann::json& body);
  nlohmann::json state() const;  // GET /api/state

  // SSE: messages after `cursor` (advanced), waiting up to `timeout` for one. Returns the
  // "event: …\ndata: …\n\n" texts; empty on timeout. `closed` is set once the session stopped.
  std::vector<std::string> wait_messages(int64_t& cursor, std::chrono::milliseconds timeout,
                                         bool& closed) const;
  // The first messages of a new watcher: a "state" snapshot (curve included) and the last frame.
  std::vector<std::string> hello(int64_t& cursor) const;

  std::atomic<int> watchers{0};  // SSE streams open now (the HTTP layer counts them)
  // Called after every new message and at stop(), on the thread that published, so that a
  // transport can wake its streams instead of holding a thread in wait_messages. Must be quick
  // and not call back into the session. An empty function removes it; once this returns, no
  // call of the previous hook is in progress.
  void set_message_hook(std::function<void()> hook);

  // Ends every wait: show() throws, watchers' streams close.
  void stop();
  bool stopped() const;
  // Blocks until stop() (the serve command's main loop after a run ends).
  void wait_stopped() const;
  double now() const;  // s since the session started (steady clock; frame and press times)

 private:
  using Clock = std::chrono::steady_clock;
  nlohmann::json status_locked() const;   // mu_ held
  nlohmann::json metrics_locked() const;  // mu_ held
  // The control record and log line of a control action that changes something (null and ""
  // when it changes nothing). mu_ held.
  std::pair<nlohmann::json, std::string> control_change_locked(const std::string& action,
                                                               double fps) const;
  // mu_ held: the start control's session length (the plan's when `body` has no "minutes");
  // ConfigError naming the range; InvalidState when the session is not waiting.
  double start_minutes_locked(const nlohmann::json& body) const;
  // mu_ held: the `progress` message, when the last one is half a second old (or `force`).
  std::optional<nlohmann::json> progress_locked(bool force);
  // The "event: …\ndata: …\n\n" text of an SSE message.
  static std::string sse(const std::string& event, const nlohmann::json& data);
  void publish(const std::string& event, const nlohmann::json& data);
  void push_message(std::string text);  // into the ring (hub_mu_ taken here), watchers not woken
  // show()'s parts (live_session_frame.cc). mu_ held: the step counted into its episode's
  // return and length, the phase and α taken.
  void count_step_locked(const LiveStep& s);
  // The frame message's fields that need no lock (the scene, H's prediction, the ids).
  static nlohmann::json frame_json(const LiveStep& s, const DisplayFrame* display, int64_t id,
                                   double t);
  // mu_ held: the frame, with the episode's return so far, as the last frame and into the ring;
  // an episode's end as an "episode" record.
  void record_frame_locked(const LiveStep& s, nlohmann::json frame);
  void notify_watchers();  // hub_cv_ and the message hook; hub_mu_ not held
  // show()'s, after the frame went out: serve's own feedback source (gairl.serve(feedback=…))
  // judges the step shown at `t`; its presses are made and published as the page's.
  void ask_extra_source(WebFeedbackSource& source, const LiveStep& s, const DisplayFrame* display,
                        double t);
  // The counts a "feedback" message and POST /api/feedback's answer carry.
  static nlohmann::json press_counts_json(const WebFeedbackStats& st);
  static double wall_time();  // s, Unix time (a press's time_received)

  LiveSessionConfig config_;
  const Clock::time_point epoch_;

  // controls and run state
  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  bool paused_ = false, stop_ = false, reset_ = false;
  bool waiting_ = false;  // wait_for_start() until the start control
  double fps_;
  std::string status_ = "starting";
  // The state's revision: microseconds since the epoch, strictly increasing per snapshot, so a
  // page applies a control's answer only when no later state has reached it (an event stream's
  // status can overtake an answer), also across a restarted server.
  mutable int64_t status_rev_ = 0;
  std::string run_dir_;
  std::shared_ptr<WebFeedbackSource> source_;
  std::shared_ptr<ShownLog> shown_;  // session-paced training: RUN_DIR/shown.jsonl (shown_log.h)
  int64_t frames_ = 0;
  double last_shown_ = -1e9;
  std::string phase_;
  int part_ = 0;  // start_part's: the part shown (display pace) or trained (session pace)
  double alpha_ = 0;
  int episode_ = -1, step_ = -1;
  double ep_return_ = 0;
  double ep_gairl_return_ = 0;  // sum of the shown steps' GAIRL rewards in this episode
  int ep_length_ = 0;
  // metrics (null until the learners report them)
  nlohmann::json hrn_loss_, accuracy_, gairl_reward_;
  int64_t h_updates_ = 0;
  nlohmann::json eval_, h_agree_;  // null until reported
  SessionClock clock_;             // session pace
  double last_progress_ = -1e9;
  bool display_closed_ = false;
  nlohmann::json progress_;  // the last progress message (null: display pace or none yet)
  nlohmann::json episodes_ = nlohmann::json::array();  // {"episode","phase","return","length"}
  std::deque<std::string> log_lines_;
  std::string last_frame_;  // the last frame message, for new watchers
  nlohmann::json result_;   // end_run's detail

  // the SSE ring
  mutable std::mutex hub_mu_;
  mutable std::condition_variable hub_cv_;
  std::deque<std::pair<int64_t, std::string>> ring_;
  int64_t seq_ = 0;
  bool closed_ = false;
  std::mutex hook_mu_;  // after mu_ in lock order (show() publishes under mu_)
  std::function<void()> hook_;
};

}  // namespace gairl
