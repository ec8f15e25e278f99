// SessionClock: `gairl serve --pace session`'s schedule. Each part's env-step budget is spread
// over its share of the session (Part 1: part1_share of `minutes`, Part 2 the rest), counted on a
// clock that stops while the session is paused; a learner ahead of its schedule waits, one that is
// behind (slower compute) runs flat out. No locking: LiveSession holds it under its mutex.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace gairl {

// The ranges `--minutes` and `--part1-share` are checked against (LiveSession refuses others).
inline constexpr double kMinMinutes = 0.01, kMaxMinutes = 600;
inline constexpr double kMinShare = 0.05, kMaxShare = 0.95;

struct SessionPlan {
  double minutes = 10;                  // the session's length
  double part1_share = 0.4;             // Part 1's share of it (0, 1)
  std::array<int64_t, 2> budget{0, 0};  // env steps of Part 1 and Part 2
  double part_seconds(int part) const;  // the part's planned length (part 1 or 2)
};

// ConfigError naming the option and its range for a pace other than session | display or a
// minutes / part1_share outside [kMinMinutes, kMaxMinutes] / [kMinShare, kMaxShare].
void check_session_settings(const std::string& pace, const SessionPlan& plan);

class SessionClock {
 public:
  SessionClock() = default;
  explicit SessionClock(SessionPlan plan) : plan_(plan) {}

  // The session's clock at `now` (s, any steady clock): stopped between pause() and resume().
  void pause(double now);
  void resume(double now);
  double active(double now) const;

  // One learner step of `part` (1 or 2) at `now`; a new part starts its own schedule. Returns
  // how long the learner should wait before its next step (s; 0 when it is not ahead).
  double step(int part, double now);
  double ahead(double now) const;  // the same, later (after waiting some of it)
  int part() const { return part_; }
  int64_t steps(int part) const { return steps_[static_cast<size_t>(part - 1)]; }

  // The `progress` message (docs/live.md): each part's steps, budget and time left, the session's
  // planned and remaining time, the learner's steps per second since the last call.
  nlohmann::json progress(double now, bool paused);

 private:
  double part_elapsed(double now) const { return active(now) - part_start_; }
  double seconds_left(int part, double now) const;

  SessionPlan plan_;
  int part_ = 0;  // 0 before the first step
  std::array<int64_t, 2> steps_{0, 0};
  double part_start_ = 0;  // active() when the part started
  double paused_total_ = 0, paused_since_ = -1;
  double rate_t_ = -1;  // the last progress() call's clock and total steps
  int64_t rate_steps_ = 0;
};

}  // namespace gairl
