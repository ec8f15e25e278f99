// LiveSession, `gairl serve --pace session`'s side: the learner's schedule, the progress
// message and the learner's news that only a session-paced run reports (eval, H's agreement).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/server/live_session.h"
#include "gairl/server/part_texts.h"

namespace gairl {

bool LiveSession::wait_for_start() {
  nlohmann::json s;
  {
    std::lock_guard lk(mu_);
    waiting_ = true;
    status_ = "waiting";
    s = status_locked();
  }
  publish("status", s);
  std::unique_lock lk(mu_);
  cv_.wait(lk, [&] { return stop_ || !waiting_; });
  waiting_ = false;
  return !stop_;
}

double LiveSession::start_minutes_locked(const nlohmann::json& body) const {
  const std::string what = "POST /api/control: start";
  if (!waiting_)
    throw InvalidState(what +
                       ": the session is not waiting for a start (it has started, or "
                       "gairl serve was started without --wait-start)");
  auto m = body.find("minutes");
  if (m == body.end()) return config_.plan.minutes;
  if (!m->is_number() || !(m->get<double>() >= kMinMinutes && m->get<double>() <= kMaxMinutes))
    throw ConfigError(fmt::format("{}: minutes must be a number in [{}, {}] (got {})", what,
                                  kMinMinutes, kMaxMinutes, json_excerpt(*m)));
  return m->get<double>();
}

void LiveSession::eval(const LiveEval& e) {
  nlohmann::json j;
  {
    std::lock_guard lk(mu_);
    eval_ = {{"part", part_of_phase(e.phase)},
             {"return", e.mean_return},
             {"episodes", e.episodes},
             {"env_steps", e.env_steps}};
    j = metrics_locked();
  }
  j["phase"] = e.phase;
  j["part"] = part_of_phase(e.phase);
  j["t"] = now();
  publish("metrics", j);
}

void LiveSession::set_h_agree(double share, int presses) {
  std::lock_guard lk(mu_);
  h_agree_ = {{"share", share}, {"presses", presses}};
}

std::optional<nlohmann::json> LiveSession::progress_locked(bool force) {
  const double t = now();
  if (!force && t - last_progress_ < 0.5) return std::nullopt;
  last_progress_ = t;
  progress_ = clock_.progress(t, paused_);
  return progress_;
}

void LiveSession::learner_step(int part) {
  std::optional<nlohmann::json> progress;
  bool new_part = false;
  {
    std::unique_lock lk(mu_);
    if (stop_ || reset_) throw SessionInterrupted(stop_);
    new_part = part != part_;
    double ahead = clock_.step(part, now());
    // Ahead of the schedule: wait (woken by the controls); paused: the clock stands still.
    while (paused_ || ahead > 0) {
      if (paused_)
        cv_.wait(lk);
      else
        cv_.wait_for(lk, std::chrono::duration<double>(std::min(ahead, 0.25)));
      if (stop_ || reset_) throw SessionInterrupted(stop_);
      ahead = clock_.ahead(now());
    }
    progress = progress_locked(new_part);
  }
  if (new_part) start_part(part);  // its text as a "part" event and a log line
  if (progress) publish("progress", *progress);
}

}  // namespace gairl
