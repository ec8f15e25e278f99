// WebFeedbackSource: page presses → credit assignment → durable web log → the run.
#include "gairl/server/web_feedback.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "gairl/core/error.h"

namespace gairl {

namespace {
// Frames remembered for attribution: Deep TAMER looks 4 s back, which is 240 frames at 60 fps;
// the pipeline's FeedbackChannel resolves steps over its last 4096, so older ones would be lost
// there anyway.
constexpr size_t kFrames = 2048;
}  // namespace

WebFeedbackSource::WebFeedbackSource(std::string run_id, std::string env_id, CreditConfig credit,
                                     std::unique_ptr<FeedbackLog> log,
                                     std::unique_ptr<FeedbackSource> simulated)
    : run_(std::move(run_id)),
      env_(std::move(env_id)),
      scale_(feedback_scale(env_)),
      credit_(credit),
      log_(std::move(log)),
      simulated_(std::move(simulated)) {
  validate(credit_);
  if (!log_) throw InvalidState("WebFeedbackSource: a feedback log is required");
}

void WebFeedbackSource::observe(const ShownStep& step) {
  {
    std::lock_guard lk(mu_);
    last_observed_ = step.id();
    if (extra_) last_step_ = step;
  }
  if (simulated_) simulated_->observe(step);
}

std::vector<FeedbackEvent> WebFeedbackSource::take_feedback() {
  std::vector<FeedbackEvent> sim;
  if (simulated_) sim = simulated_->take_feedback();
  std::lock_guard lk(mu_);
  std::vector<FeedbackEvent> out = std::move(queue_);
  queue_.clear();
  // Delivered now, right after the step just observed: that is where a replay must hand them out.
  for (FeedbackEvent& e : out) e.received_at = last_observed_;
  for (FeedbackEvent& e : sim) {
    // One press split by credit keeps one index; a new simulated press takes the next free one.
    if (e.press < 0 || e.press != last_sim_press_) {
      last_sim_press_ = e.press;
      e.press = next_press_++;
    } else {
      e.press = next_press_ - 1;
    }
    ++stats_.simulated;
    out.push_back(std::move(e));
  }
  stats_.delivered += static_cast<int64_t>(out.size());
  return out;
}

void WebFeedbackSource::shown(int64_t frame, StepId id, double time) {
  std::lock_guard lk(mu_);
  if (!frames_.empty() && frame != frames_.back().frame + 1)
    throw InvalidState(fmt::format("WebFeedbackSource: frame {} shown after frame {}", frame,
                                   frames_.back().frame));
  frames_.push_back(Frame{frame, id, time});
  if (frames_.size() > kFrames) frames_.pop_front();
}

void WebFeedbackSource::set_extra_source(std::unique_ptr<FeedbackSource> extra, std::string tag) {
  extra_ = std::move(extra);
  extra_tag_ = std::move(tag);
}

void WebFeedbackSource::start_part2() {
  if (extra_) extra_->start_part2();
}

ShownStep WebFeedbackSource::last_observed_step() const {
  std::lock_guard lk(mu_);
  return last_step_;
}

std::vector<PressResult> WebFeedbackSource::ask_extra_source(const ShownStep& step, double now,
                                                             double wall_now) {
  extra_->observe(step);
  std::vector<PressResult> out;
  for (const FeedbackEvent& e : extra_->take_feedback()) {
    if (e.weight != 1.0)
      throw ConfigError(fmt::format("{}: a press to gairl.serve takes no weight ({}): serve's "
                                    "credit ({}) shares a press out over the shown steps",
                                    extra_tag_, e.weight, to_string(credit_.mode)));
    PressRequest r;
    r.value = e.value;
    r.client_time = now;
    r.origin = e.source;
    r.tag = extra_tag_;
    {
      std::lock_guard lk(mu_);
      auto it = std::find_if(frames_.rbegin(), frames_.rend(),
                             [&e](const Frame& f) { return f.id == e.step_id(); });
      if (it == frames_.rend())
        throw ConfigError(fmt::format(
            "{}: a press on episode {} step {}, which is not among the {} frames shown last",
            extra_tag_, e.episode, e.step, frames_.size()));
      r.frame = it->frame;
      r.client_shown_time = it->time;  // the press is made `now`, naming that step's frame
    }
    out.push_back(press(r, now, wall_now));
  }
  return out;
}

int64_t WebFeedbackSource::frames_shown() const {
  std::lock_guard lk(mu_);
  return frames_.empty() ? 0 : frames_.back().frame + 1;
}

PressResult WebFeedbackSource::press(const PressRequest& r, double now, double wall_now) {
  check_press(r);
  // Presses are credited, logged and queued one at a time, so log order = press order = queue
  // order; the run thread only waits on mu_, never on the disk.
  std::lock_guard serial(press_mu_);
  std::vector<FeedbackEvent> events;
  PressResult result;
  {
    std::lock_guard lk(mu_);
    result.weights = credit_press(r, now);
    result.press = next_press_++;
    result.value = r.value;
    result.received_at = frames_.back().id;
    events = press_events(r, result, wall_now);
  }
  // A press of serve's own source: a control record naming it first (readers of events skip
  // it, so the press record stays as every reader knows it).
  if (!r.tag.empty())
    (void)log_->append_control({{"control", kSourceControl},
                                {"press", result.press},
                                {"tag", r.tag},
                                {"source", to_string(r.origin)}});
  // Durable before acknowledged (and before the run can learn from it).
  log_->append(events);
  std::lock_guard lk(mu_);
  for (FeedbackEvent& e : events) queue_.push_back(e);
  count_press(r.value, events.size());
  if (!r.tag.empty()) ++stats_.tagged;
  RecentPress recent{r.value, {}};
  for (const StepWeight& w : result.weights)
    if (auto it = pairs_.find(w.id); it != pairs_.end())
      recent.pairs.emplace_back(it->second, w.weight);
  if (!recent.pairs.empty()) recent_.push_back(std::move(recent));
  if (recent_.size() > kRecentPresses) recent_.pop_front();
  return result;
}

void WebFeedbackSource::remember(StepId id, ShownPair pair) {
  std::lock_guard lk(mu_);
  if (pairs_.insert_or_assign(id, std::move(pair)).second) pair_order_.push_back(id);
  if (pair_order_.size() > kFrames) {
    pairs_.erase(pair_order_.front());
    pair_order_.pop_front();
  }
}

std::optional<ShownPair> WebFeedbackSource::shown_pair(StepId id) const {
  std::lock_guard lk(mu_);
  auto it = pairs_.find(id);
  if (it == pairs_.end()) return std::nullopt;
  return it->second;
}

std::vector<WebFeedbackSource::RecentPress> WebFeedbackSource::recent_presses() const {
  std::lock_guard lk(mu_);
  return {recent_.begin(), recent_.end()};
}

void WebFeedbackSource::check_press(const PressRequest& r) const {
  check_feedback_value(r.value, scale_, "POST /api/feedback value");
  if (!std::isfinite(r.client_time))
    throw ConfigError("POST /api/feedback client_time must be a finite number of seconds");
  if (r.client_shown_time && !std::isfinite(*r.client_shown_time))
    throw ConfigError("POST /api/feedback shown_time must be a finite number of seconds");
}

std::vector<StepWeight> WebFeedbackSource::credit_press(const PressRequest& r, double now) {
  if (frames_.empty()) throw ConfigError("POST /api/feedback: no step has been shown yet");
  const int64_t first = frames_.front().frame, last = frames_.back().frame;
  if (r.frame < first || r.frame > last)
    throw ConfigError(fmt::format(
        "POST /api/feedback step_id {} is not a recently shown frame (expected {} … {})", r.frame,
        first, last));
  const Frame& f = frames_[static_cast<size_t>(r.frame - first)];
  // The press on the server's clock: when its frame appeared here plus the delay the page
  // measured between showing that frame and the key (bounded by what is possible).
  double t = now;
  if (r.client_shown_time)
    t = f.time + std::clamp(r.client_time - *r.client_shown_time, 0.0, std::max(0.0, now - f.time));
  std::vector<StepWeight> weights;
  if (credit_.mode == CreditMode::kShown) {
    weights = {StepWeight{f.id, 1.0}};
  } else {
    std::vector<ShownTime> shown;
    const double horizon = t - credit_.max_delay - 1.0;
    for (auto it = frames_.rbegin(); it != frames_.rend() && it->time >= horizon; ++it)
      shown.push_back(ShownTime{it->id, it->time});
    std::reverse(shown.begin(), shown.end());
    for (const StepWeight& w : assign_credit(shown, t, credit_).weights)
      if (w.weight > 0) weights.push_back(w);
  }
  if (weights.empty()) {
    ++stats_.uncredited;
    throw ConfigError(
        fmt::format("POST /api/feedback step_id {}: no shown step can take the credit", r.frame));
  }
  return weights;
}

std::vector<FeedbackEvent> WebFeedbackSource::press_events(const PressRequest& r,
                                                           const PressResult& result,
                                                           double wall_now) const {
  std::vector<FeedbackEvent> events;
  for (const StepWeight& w : result.weights) {
    FeedbackEvent e;
    e.run = run_;
    e.episode = w.id.episode;
    e.step = w.id.step;
    e.value = r.value;
    e.source = r.origin;
    e.time_given = r.client_time;
    e.time_received = wall_now;
    e.weight = std::min(1.0, w.weight);
    e.press = result.press;
    e.received_at = result.received_at;
    events.push_back(std::move(e));
  }
  return events;
}

void WebFeedbackSource::count_press(double value, size_t events) {
  ++stats_.presses;
  stats_.events += static_cast<int64_t>(events);
  switch (feedback_kind(value, scale_)) {
    case FeedbackKind::kGoal:
      ++stats_.goal;
      break;
    case FeedbackKind::kGood:
      ++stats_.good;
      break;
    case FeedbackKind::kBad:
      ++stats_.bad;
      break;
    case FeedbackKind::kFail:
      ++stats_.fail;
      break;
  }
}

bool WebFeedbackSource::control(const nlohmann::json& record) {
  std::lock_guard serial(press_mu_);
  return log_->append_control(record);
}

void WebFeedbackSource::continue_presses(int64_t next) {
  std::lock_guard serial(press_mu_);
  std::lock_guard lk(mu_);
  next_press_ = std::max(next_press_, next);
}

WebFeedbackStats WebFeedbackSource::stats() const {
  std::lock_guard lk(mu_);
  return stats_;
}

void CatchUpFeedback::observe(const ShownStep& step) {
  if (catching_up_ && last_ < step.id()) catching_up_ = false;
  if (catching_up_)
    recorded_.observe(step);
  else
    live_.observe(step);
}

std::vector<FeedbackEvent> CatchUpFeedback::take_feedback() {
  return catching_up_ ? recorded_.take_feedback() : live_.take_feedback();
}

std::vector<FeedbackEvent> recorded_session_feedback(const std::filesystem::path& run_dir,
                                                     const std::string& env) {
  std::vector<FeedbackEvent> out;
  auto of_env = [&env](const LoadedFeedbackLog& log, const std::filesystem::path& file) {
    if (log.header.env != env)
      throw ConfigError(fmt::format("{}: a log of {}, but this session trains {}", file.string(),
                                    log.header.env, env));
  };
  const std::filesystem::path run_log = run_dir / "feedback.jsonl";
  if (std::filesystem::exists(run_log)) {
    LoadedFeedbackLog log = load_feedback_log(run_log);
    of_env(log, run_log);
    out = std::move(log.events);
  }
  std::set<int64_t> taken;
  for (const FeedbackEvent& e : out) taken.insert(e.press);
  const std::filesystem::path web_log = run_dir / "feedback-web.jsonl";
  LoadedFeedbackLog web = load_feedback_log(web_log);
  of_env(web, web_log);
  for (FeedbackEvent& e : web.events) {
    if (taken.count(e.press)) continue;
    if (!out.empty() && e.received_at < out.back().received_at)
      e.received_at = out.back().received_at;
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace gairl
