// FeedbackReplay: recorded events keyed by the step at which they arrived.
#include "gairl/feedback/feedback_replay.h"

#include <fmt/format.h>

#include <utility>

#include "gairl/core/error.h"

namespace gairl {

namespace {

// The writers append events in the order they arrive: received_at never goes back, and one press
// is credited to a step at most once.
// `lines`: the line of each event in `file` (a press record holds several).
void check_replay_log_order(const std::vector<FeedbackEvent>& events, const std::vector<int>& lines,
                            const std::string& file) {
  auto replay_line_of = [&lines](size_t i) { return lines.at(i); };
  // (press, episode, step), or the whole line for an event without a press → its index
  std::map<std::string, size_t> seen;
  for (size_t i = 0; i < events.size(); ++i) {
    const FeedbackEvent& e = events[i];
    if (i > 0 && e.received_at < events[i - 1].received_at)
      throw IoError(fmt::format(
          "{}:{}: received at episode {} step {}, before line {} (episode {} step {}): a feedback "
          "log's events must be in the order they arrived (received step non-decreasing)",
          file, replay_line_of(i), e.received_at.episode, e.received_at.step, replay_line_of(i - 1),
          events[i - 1].received_at.episode, events[i - 1].received_at.step));
    const auto [it, fresh] = seen.emplace(
        e.press >= 0 ? fmt::format("{} {} {}", e.press, e.episode, e.step) : to_json(e).dump(), i);
    if (!fresh && replay_line_of(i) == replay_line_of(it->second))
      throw IoError(fmt::format(
          "{}:{}: credits press {} to episode {} step {} twice: it would be learnt from twice",
          file, replay_line_of(i), e.press, e.episode, e.step));
    if (!fresh)
      throw IoError(fmt::format(
          "{}:{}: repeats line {} (press {} on episode {} step {}): a duplicated line would be "
          "learnt from twice",
          file, replay_line_of(i), replay_line_of(it->second), e.press, e.episode, e.step));
  }
}

}  // namespace

FeedbackReplay::FeedbackReplay(std::vector<FeedbackEvent> events)
    : total_(static_cast<int64_t>(events.size())) {
  for (auto& e : events) by_step_[e.received_at].push_back(std::move(e));
  if (!by_step_.empty()) last_arrival_ = by_step_.rbegin()->first;
}

FeedbackReplay FeedbackReplay::from_log(const std::filesystem::path& path, const std::string& env) {
  LoadedFeedbackLog log = load_feedback_log(path);
  if (log.header.env != env)
    throw ConfigError(fmt::format(
        "{}: the log was recorded on {} (its header's env), but this run is on {}; replay a log "
        "of the same environment",
        path.string(), log.header.env, env));
  check_replay_log_order(log.events, log.event_lines, path.string());
  FeedbackReplay replay(std::move(log.events));
  replay.warning_ = std::move(log.warning);
  replay.name_ = path.string();
  return replay;
}

void FeedbackReplay::observe(const ShownStep& step) {
  const StepId id = step.id();
  while (!by_step_.empty() && by_step_.begin()->first < id) by_step_.erase(by_step_.begin());
  if (delivered_ == 0 && ready_.empty() && total_ > 0 && by_step_.empty())
    throw InvalidState(fmt::format(
        "replayed feedback: {}: none of its {} events can be delivered: this run reached episode {} "
        "step {} without showing any step they arrived at (the last at episode {} step {}); "
        "replay a log into a run with the recorded run's seed and settings",
        name_, total_, id.episode, id.step, last_arrival_.episode, last_arrival_.step));
  auto it = by_step_.find(id);
  if (it == by_step_.end()) return;
  for (auto& e : it->second) {
    e.run = step.run;
    ready_.push_back(std::move(e));
  }
  by_step_.erase(it);
}

std::vector<FeedbackEvent> FeedbackReplay::take_feedback() {
  std::vector<FeedbackEvent> out;
  out.swap(ready_);
  delivered_ += static_cast<int64_t>(out.size());
  return out;
}

std::string replay_coverage(const std::string& log, int64_t delivered, int64_t total,
                            bool* partial) {
  std::string text = fmt::format("{}: {} of {} events delivered", log, delivered, total);
  if (delivered < total)
    text += fmt::format(
        "; the other {} arrived at steps this run never showed (another seed or settings than "
        "the recorded run's, or a shorter run)",
        total - delivered);
  if (delivered == 0 && total > 0)
    throw InvalidState(fmt::format("replayed feedback: {}; nothing was learnt from the log", text));
  if (partial) *partial = delivered < total;
  return text;
}

}  // namespace gairl
