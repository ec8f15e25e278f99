// Press records, event lines and control records of a feedback log.
#include "gairl/feedback/feedback_record.h"

#include <fmt/format.h>

#include <bit>
#include <cmath>
#include <cstdint>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"

namespace gairl {

namespace {

// Bit for bit (0.0 and -0.0 differ: a record must give back what it was given).
bool same_record_number(double a, double b) {
  return std::bit_cast<uint64_t>(a) == std::bit_cast<uint64_t>(b);
}

// Same press, same record: everything but the step and its weight agrees.
bool same_press_record(const FeedbackEvent& a, const FeedbackEvent& b) {
  return a.press >= 0 && a.press == b.press && a.run == b.run &&
         same_record_number(a.value, b.value) && a.source == b.source &&
         same_record_number(a.time_given, b.time_given) &&
         same_record_number(a.time_received, b.time_received) && a.received_at == b.received_at;
}

// A press record's "credit": [[episode, first_step, [weight, …]], …], one entry per run of
// consecutive steps of one episode.
nlohmann::json credit_runs_json(const std::vector<FeedbackEvent>& events) {
  nlohmann::json runs = nlohmann::json::array();
  for (size_t i = 0; i < events.size(); ++i) {
    const FeedbackEvent& e = events[i];
    const bool extends = i > 0 && e.episode == events[i - 1].episode &&
                         static_cast<int64_t>(e.step) == int64_t{events[i - 1].step} + 1;
    if (!extends)
      runs.push_back(nlohmann::json::array({e.episode, e.step, nlohmann::json::array()}));
    runs.back()[2].push_back(e.weight);
  }
  return runs;
}

int press_record_int(const nlohmann::json& v, const std::string& where, const std::string& what) {
  if (!v.is_number_integer() || v.get<int64_t>() < 0 || v.get<int64_t>() > INT32_MAX)
    throw IoError(fmt::format("{}: press record {} must be a non-negative integer (got {})", where,
                              what, json_excerpt(v)));
  return v.get<int>();
}

// The credit runs of a press record, each step an event like `proto`.
void expand_credit_runs(const nlohmann::json& runs, const FeedbackEvent& proto,
                        const std::string& where, std::vector<FeedbackEvent>& out) {
  if (!runs.is_array() || runs.empty())
    throw IoError(fmt::format(
        "{}: press record field 'credit' must be a non-empty array of [episode, first step, "
        "[weights]] (got {})",
        where, json_excerpt(runs)));
  for (size_t r = 0; r < runs.size(); ++r) {
    const nlohmann::json& run = runs[r];
    const std::string what = fmt::format("credit[{}]", r);
    if (!run.is_array() || run.size() != 3 || !run[2].is_array() || run[2].empty())
      throw IoError(
          fmt::format("{}: press record {} must be [episode, first step, [weights]] "
                      "with at least one weight (got {})",
                      where, what, json_excerpt(run)));
    const int episode = press_record_int(run[0], where, what + " episode");
    const int first = press_record_int(run[1], where, what + " first step");
    const nlohmann::json& weights = run[2];
    if (int64_t{first} + static_cast<int64_t>(weights.size()) - 1 > INT32_MAX)
      throw IoError(fmt::format("{}: press record {} runs past step {}", where, what, INT32_MAX));
    for (size_t k = 0; k < weights.size(); ++k) {
      const nlohmann::json& w = weights[k];
      if (!w.is_number() || !(w.get<double>() > 0 && w.get<double>() <= 1))
        throw IoError(
            fmt::format("{}: press record {} weight {} must be a number in (0, 1] (got {})", where,
                        what, k, json_excerpt(w)));
      FeedbackEvent e = proto;
      e.episode = episode;
      e.step = first + static_cast<int>(k);
      e.weight = w.get<double>();
      out.push_back(std::move(e));
    }
  }
}

// A press record: its common fields are an event's (checked as one), "credit" the steps.
void press_record_events(const nlohmann::json& line, const std::string& where,
                         std::vector<FeedbackEvent>& out) {
  for (const char* key : {"episode", "step", "weight"})
    if (line.contains(key))
      throw IoError(fmt::format(
          "{}: a press record (with 'credit') has no field '{}': its steps and weights are in "
          "'credit'",
          where, key));
  for (const char* key : {"press", "received_episode", "received_step"})
    if (!line.contains(key))
      throw IoError(fmt::format("{}: press record lacks field '{}'", where, key));
  nlohmann::json common = line;
  common.erase("credit");
  common["episode"] = 0;
  common["step"] = 0;
  const FeedbackEvent proto = feedback_event_from_json(common, where);
  if (proto.press < 0)
    throw IoError(
        fmt::format("{}: press record field 'press' must be >= 0 (got {})", where, proto.press));
  expand_credit_runs(line["credit"], proto, where, out);
}

}  // namespace

nlohmann::json press_record_json(const std::vector<FeedbackEvent>& events) {
  if (events.empty()) throw InvalidState("press record: no events");
  for (const FeedbackEvent& e : events)
    if (!same_press_record(events.front(), e))
      throw InvalidState(
          fmt::format("press record: events of press {} and {} differ beyond their "
                      "steps",
                      events.front().press, e.press));
  nlohmann::json j = to_json(events.front());
  j.erase("episode");
  j.erase("step");
  j.erase("weight");
  j["credit"] = credit_runs_json(events);
  return j;
}

std::string feedback_records_text(const std::vector<FeedbackEvent>& events) {
  std::string text;
  std::vector<FeedbackEvent> group;
  auto flush = [&] {
    if (!group.empty()) text += press_record_json(group).dump() + "\n";
    group.clear();
  };
  for (const FeedbackEvent& e : events) {
    if (!group.empty() && !same_press_record(group.front(), e)) flush();
    if (e.press >= 0) {
      group.push_back(e);
    } else {
      text += to_json(e).dump() + "\n";
    }
  }
  flush();
  return text;
}

bool is_control_record(const nlohmann::json& line) {
  return line.is_object() && line.contains("control");
}

void feedback_line_events(const nlohmann::json& line, const std::string& where,
                          std::vector<FeedbackEvent>& out) {
  if (is_control_record(line)) {
    const nlohmann::json& c = line["control"];
    if (!c.is_string() || c.get<std::string>().empty())
      throw IoError(
          fmt::format("{}: control record field 'control' must be a non-empty string "
                      "(got {})",
                      where, json_excerpt(c)));
    return;
  }
  if (line.is_object() && line.contains("credit")) {
    press_record_events(line, where, out);
    return;
  }
  out.push_back(feedback_event_from_json(line, where));
}

}  // namespace gairl
