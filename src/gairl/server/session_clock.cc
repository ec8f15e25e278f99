// SessionClock: the session-paced learner's schedule and its progress message.
#include "gairl/server/session_clock.h"

#include <fmt/format.h>

#include <algorithm>

#include "gairl/core/error.h"

namespace gairl {

void check_session_settings(const std::string& pace, const SessionPlan& plan) {
  if (pace != "display" && pace != "session")
    throw ConfigError("--pace must be session or display (got " + pace + ")");
  if (!(plan.minutes >= kMinMinutes && plan.minutes <= kMaxMinutes))
    throw ConfigError(fmt::format("--minutes must be in [{}, {}] (got {})", kMinMinutes,
                                  kMaxMinutes, plan.minutes));
  if (!(plan.part1_share >= kMinShare && plan.part1_share <= kMaxShare))
    throw ConfigError(fmt::format("--part1-share must be in [{}, {}] (got {})", kMinShare,
                                  kMaxShare, plan.part1_share));
}

double SessionPlan::part_seconds(int part) const {
  const double share = part == 1 ? part1_share : 1 - part1_share;
  return 60.0 * minutes * share;
}

void SessionClock::pause(double now) {
  if (paused_since_ < 0) paused_since_ = now;
}

void SessionClock::resume(double now) {
  if (paused_since_ < 0) return;
  paused_total_ += now - paused_since_;
  paused_since_ = -1;
}

double SessionClock::active(double now) const {
  return now - paused_total_ - (paused_since_ >= 0 ? now - paused_since_ : 0.0);
}

double SessionClock::step(int part, double now) {
  if (part != part_) {
    part_ = part;
    part_start_ = active(now);
  }
  ++steps_[static_cast<size_t>(part - 1)];
  return ahead(now);
}

double SessionClock::ahead(double now) const {
  if (part_ == 0) return 0;
  const int64_t budget = plan_.budget[static_cast<size_t>(part_ - 1)];
  if (budget <= 0) return 0;
  const double share =
      std::min(1.0, static_cast<double>(steps(part_)) / static_cast<double>(budget));
  return std::max(0.0, share * plan_.part_seconds(part_) - part_elapsed(now));
}

double SessionClock::seconds_left(int part, double now) const {
  if (part < part_) return 0;
  const double planned = plan_.part_seconds(part);
  if (part > part_) return planned;
  const double elapsed = part_elapsed(now);
  const int64_t budget = plan_.budget[static_cast<size_t>(part - 1)];
  const int64_t done = steps(part);
  double left = std::max(0.0, planned - elapsed);
  // Slower than planned (compute): the time the rest takes at the part's rate so far.
  if (done > 0 && elapsed > 0 && done < budget)
    left = std::max(left, static_cast<double>(budget - done) * elapsed / static_cast<double>(done));
  return done >= budget ? 0.0 : left;
}

nlohmann::json SessionClock::progress(double now, bool paused) {
  nlohmann::json parts = nlohmann::json::array();
  double left = 0;
  for (int p = 1; p <= 2; ++p) {
    const double l = seconds_left(p, now);
    left += l;
    parts.push_back({{"part", p},
                     {"steps", steps(p)},
                     {"budget", plan_.budget[static_cast<size_t>(p - 1)]},
                     {"seconds_left", l}});
  }
  const int64_t total = steps_[0] + steps_[1];
  const double t = active(now);
  double rate = 0;
  if (rate_t_ >= 0 && t > rate_t_) rate = static_cast<double>(total - rate_steps_) / (t - rate_t_);
  rate_t_ = t;
  rate_steps_ = total;
  return {{"part", std::max(part_, 1)},
          {"paused", paused},
          {"parts", parts},
          {"session_seconds", 60.0 * plan_.minutes},
          {"session_seconds_left", left},
          {"learner_steps_per_s", rate}};
}

}  // namespace gairl
