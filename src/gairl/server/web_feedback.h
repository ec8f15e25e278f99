// WebFeedbackSource: the FeedbackSource behind the live page. A key press POSTed by the page is
// validated, credited to the shown steps (feedback/credit.h), appended durably to the run's own
// web log (RUN_DIR/feedback-web.jsonl) and only then acknowledged; the run takes the events at its
// next step. Optionally a simulated trainer presses keys too (demos without a person).
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gairl/feedback/credit.h"
#include "gairl/feedback/feedback_log.h"
#include "gairl/feedback/feedback_replay.h"
#include "gairl/feedback/feedback_source.h"

namespace gairl {

// The web log's control record that tags the press after it with the source that gave it
// (gairl.serve(feedback=…)): {"control": "source", "press": k, "tag": name, "source": origin}.
inline constexpr const char* kSourceControl = "source";

// One key press as the page reports it (POST /api/feedback).
struct PressRequest {
  double value = 0;        // R_h: +N, +1, -1 or -N
  int64_t frame = -1;      // "step_id": the run-wide index of the frame on screen at the press
  double client_time = 0;  // s, page clock (performance.now()/1000) at the press
  // s, page clock when `frame` appeared; with it the press is placed on the server's clock
  // exactly (server display time of `frame` + the delay the page measured).
  std::optional<double> client_shown_time;
  // Who pressed: the page (a person), or serve's own feedback source: its events' origin, and
  // its tag, which a control record {"control": "source", "press", "tag", "source"} just before
  // the press's record gives in the web log.
  FeedbackOrigin origin = FeedbackOrigin::kPerson;
  std::string tag;
};

struct PressResult {
  int64_t press = 0;                // index of the press in the run
  double value = 0;                 // its R_h
  std::vector<StepWeight> weights;  // the steps it was credited to
  StepId received_at;               // the latest step shown when it arrived
};

// Counts the page and /api/state show (presses, not the credit-split events).
struct WebFeedbackStats {
  int64_t presses = 0;     // person presses acknowledged
  int64_t goal = 0;        // +N presses
  int64_t good = 0;        // +1
  int64_t bad = 0;         // -1
  int64_t fail = 0;        // -N
  int64_t events = 0;      // logged events (a deep_tamer press is split over several steps)
  int64_t delivered = 0;   // events handed to the run (person and simulated)
  int64_t simulated = 0;   // events from the mixed-in simulated trainer
  int64_t uncredited = 0;  // presses refused because no shown step could take the credit
  int64_t tagged = 0;      // presses of serve's own feedback source (in `presses` too)
};

class WebFeedbackSource : public FeedbackSource {
 public:
  // `log` receives every person press before it is acknowledged (must not be null). `simulated`
  // (optional) also judges every observed step; its events are passed on with press indices
  // renumbered into this source's sequence.
  WebFeedbackSource(std::string run_id, std::string env_id, CreditConfig credit,
                    std::unique_ptr<FeedbackLog> log,
                    std::unique_ptr<FeedbackSource> simulated = nullptr);

  // Run thread: a step as the pipeline shows it (before the page sees its frame).
  void observe(const ShownStep& step) override;
  // Run thread: the events acknowledged since the last call, received_at set to the step just
  // observed (so the run's feedback.jsonl replays exactly with FeedbackReplay).
  std::vector<FeedbackEvent> take_feedback() override;
  // Run thread: Part 2 begins; told to the extra source (set_extra_source), if any.
  void start_part2() override;

  // Run thread: frame `frame` (consecutive from 0) showing step `id` appeared at `time` (s,
  // server steady clock).
  void shown(int64_t frame, StepId id, double time);

  // HTTP thread. Throws ConfigError (answered 400, nothing logged) for a value that is not one of
  // ±N, ±1, a non-finite time, or a frame never shown or no longer remembered. IoError if the log
  // cannot be written. `now` is the server steady clock, `wall_now` Unix time (time_received).
  PressResult press(const PressRequest& request, double now, double wall_now);

  // gairl.serve(feedback=…): a source of the caller's beside the page, asked on every shown
  // frame; its presses are made as the page's (credited, logged with `tag`, trained on). Set
  // before the run starts.
  void set_extra_source(std::unique_ptr<FeedbackSource> extra, std::string tag);
  bool has_extra_source() const { return extra_ != nullptr; }
  const std::string& extra_tag() const { return extra_tag_; }
  // The run's step observed last (display pace: the step the next frame shows); kept only while
  // an extra source is set.
  ShownStep last_observed_step() const;
  // Run or display thread, right after shown() of the frame showing `step` at `now` (server
  // clock): the extra source judges it (no lock held meanwhile); each press it returns, on that
  // step or an earlier shown one, is made as a page press at `now` naming that step's frame.
  // ConfigError naming the tag for a weight (serve's credit shares presses out) or a step no
  // longer among the remembered frames.
  std::vector<PressResult> ask_extra_source(const ShownStep& step, double now, double wall_now);

  // HTTP thread: a control record (a speed change, pause or resume; FeedbackLog::append_control)
  // into the web log, in order with the presses. False when the log takes none (version 1).
  bool control(const nlohmann::json& record);

  // `gairl serve --resume`: presses continue the killed session's numbering from `next`.
  void continue_presses(int64_t next);

  // Display thread (`gairl serve --pace session`): the (s, a) of display step `id`, given before
  // its frame is shown; the run resolves the presses credited to it here (shown_pair). The
  // latest 2048 are kept.
  void remember(StepId id, ShownPair pair);
  std::optional<ShownPair> shown_pair(StepId id) const override;
  // The person's latest presses (at most kRecentPresses), each with the remembered pairs it was
  // credited to and their weights: what the page's "H agrees" share is computed on.
  struct RecentPress {
    double value = 0;
    std::vector<std::pair<ShownPair, double>> pairs;
  };
  static constexpr size_t kRecentPresses = 20;
  std::vector<RecentPress> recent_presses() const;

  WebFeedbackStats stats() const;
  int scale() const { return scale_; }
  const std::string& run_id() const { return run_; }
  const std::filesystem::path& log_path() const { return log_->path(); }
  int64_t frames_shown() const;

 private:
  struct Frame {
    int64_t frame;
    StepId id;
    double time;
  };
  // press()'s steps: the request's values checked; the steps credited (mu_ held; ConfigError
  // when none can take it); one event per credited step; the statistics counted (mu_ held).
  void check_press(const PressRequest& r) const;
  std::vector<StepWeight> credit_press(const PressRequest& r, double now);
  std::vector<FeedbackEvent> press_events(const PressRequest& r, const PressResult& result,
                                          double wall_now) const;
  void count_press(double value, size_t events);

  std::string run_;
  std::string env_;
  int scale_;
  CreditConfig credit_;
  std::unique_ptr<FeedbackLog> log_;
  std::unique_ptr<FeedbackSource> simulated_;
  std::unique_ptr<FeedbackSource> extra_;  // set_extra_source's
  std::string extra_tag_;
  ShownStep last_step_;  // observe()'s, while extra_ is set (mu_)

  std::mutex press_mu_;       // one press at a time: credit, log, queue
  mutable std::mutex mu_;     // the state below; never held across a disk write
  std::deque<Frame> frames_;  // the recent frames, oldest first, consecutive frame indices
  std::vector<FeedbackEvent> queue_;
  StepId last_observed_{-1, -1};
  int64_t next_press_ = 0;
  int64_t last_sim_press_ = -2;
  WebFeedbackStats stats_;
  std::map<StepId, ShownPair> pairs_;  // remember()'s, oldest first in pair_order_
  std::deque<StepId> pair_order_;
  std::deque<RecentPress> recent_;
};

// `gairl serve --resume`: a killed session's run is computed again from its start. Until the run
// has passed `last` (the step the last recorded event arrived at) the recorded feedback is given
// again at the steps it arrived at (the run's steps then are not shown: catching_up()); from the
// next step on, the page's. Run thread only.
class CatchUpFeedback : public FeedbackSource {
 public:
  CatchUpFeedback(FeedbackReplay recorded, StepId last, WebFeedbackSource& live)
      : recorded_(std::move(recorded)), last_(last), live_(live) {}
  void observe(const ShownStep& step) override;
  std::vector<FeedbackEvent> take_feedback() override;
  bool catching_up() const { return catching_up_; }
  const FeedbackReplay& recorded() const { return recorded_; }

 private:
  FeedbackReplay recorded_;
  StepId last_;
  WebFeedbackSource& live_;
  bool catching_up_ = true;
};

// What a killed session's run RUN_DIR had been given, for CatchUpFeedback: the events of its
// feedback.jsonl (the run's own log, each at the step the run took it), then the presses of its
// feedback-web.jsonl that never reached it (acknowledged to the page, not yet taken or logged by
// the run when it was killed), each at the step it arrived at but not before the last event.
// IoError naming the file for a log that cannot be read; ConfigError for one of another task.
std::vector<FeedbackEvent> recorded_session_feedback(const std::filesystem::path& run_dir,
                                                     const std::string& env);

}  // namespace gairl
