// The R_h scale per task, value checks and the JSON form of a FeedbackEvent.
#include "gairl/feedback/feedback_event.h"

#include <fmt/format.h>

#include <array>
#include <cmath>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/envs/task_profile.h"

namespace gairl {

std::string to_string(FeedbackOrigin origin) {
  return origin == FeedbackOrigin::kPerson ? "person" : "simulated";
}

FeedbackOrigin feedback_origin_from_string(const std::string& s) {
  if (s == "simulated") return FeedbackOrigin::kSimulated;
  if (s == "person") return FeedbackOrigin::kPerson;
  throw ConfigError(
      fmt::format("feedback source must be \"simulated\" or \"person\" (got \"{}\")", s));
}

int feedback_scale(const std::string& env_id) {
  return task_profile(env_id, "human-feedback scale N").feedback_scale;
}

double feedback_value(FeedbackKind kind, int n) {
  switch (kind) {
    case FeedbackKind::kGoal:
      return n;
    case FeedbackKind::kGood:
      return 1;
    case FeedbackKind::kBad:
      return -1;
    case FeedbackKind::kFail:
      return -n;
  }
  return 0;
}

void check_feedback_value(double value, int n, const std::string& what) {
  if (value == n || value == 1 || value == -1 || value == -n) return;
  throw ConfigError(fmt::format("{}: feedback value must be one of +{}, +1, -1, -{} (got {})", what,
                                n, n, value));
}

FeedbackKind feedback_kind(double value, int n) {
  if (value == 1) return FeedbackKind::kGood;
  if (value == -1) return FeedbackKind::kBad;
  if (value == n) return FeedbackKind::kGoal;
  return FeedbackKind::kFail;
}

nlohmann::json to_json(const FeedbackEvent& e) {
  // nlohmann::json sorts keys, so every line of a log has the same layout.
  return nlohmann::json{{"run", e.run},
                        {"episode", e.episode},
                        {"step", e.step},
                        {"value", e.value},
                        {"source", to_string(e.source)},
                        {"time_given", e.time_given},
                        {"time_received", e.time_received},
                        {"weight", e.weight},
                        {"press", e.press},
                        {"received_episode", e.received_at.episode},
                        {"received_step", e.received_at.step}};
}

namespace {

const nlohmann::json& field(const nlohmann::json& j, const char* key, const std::string& where) {
  auto it = j.find(key);
  if (it == j.end()) throw IoError(fmt::format("{}: feedback event lacks field '{}'", where, key));
  return *it;
}

int int_field(const nlohmann::json& j, const char* key, const std::string& where) {
  const auto& v = field(j, key, where);
  if (!v.is_number_integer() || v.get<int64_t>() < 0 || v.get<int64_t>() > INT32_MAX)
    throw IoError(fmt::format("{}: field '{}' must be a non-negative integer (got {})", where, key,
                              json_excerpt(v)));
  return v.get<int>();
}

double number_field(const nlohmann::json& j, const char* key, const std::string& where) {
  const auto& v = field(j, key, where);
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    throw IoError(fmt::format("{}: field '{}' must be a finite number (got {})", where, key,
                              json_excerpt(v)));
  return v.get<double>();
}

}  // namespace

FeedbackEvent feedback_event_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object())
    throw IoError(
        fmt::format("{}: feedback event must be a JSON object (got {})", where, json_excerpt(j)));
  static const std::array<const char*, 11> kKeys = {
      "run",    "episode",          "step",          "value",
      "source", "time_given",       "time_received", "weight",
      "press",  "received_episode", "received_step"};
  for (const auto& [key, _] : j.items()) {
    bool known = false;
    for (const char* k : kKeys) known = known || key == k;
    if (!known) throw IoError(fmt::format("{}: unknown field '{}' in feedback event", where, key));
  }
  FeedbackEvent e;
  const auto& run = field(j, "run", where);
  if (!run.is_string())
    throw IoError(
        fmt::format("{}: field 'run' must be a string (got {})", where, json_excerpt(run)));
  e.run = run.get<std::string>();
  e.episode = int_field(j, "episode", where);
  e.step = int_field(j, "step", where);
  e.value = number_field(j, "value", where);
  const auto& src = field(j, "source", where);
  if (!src.is_string() || (src != "simulated" && src != "person"))
    throw IoError(fmt::format("{}: field 'source' must be \"simulated\" or \"person\" (got {})",
                              where, json_excerpt(src)));
  e.source = feedback_origin_from_string(src.get<std::string>());
  e.time_given = number_field(j, "time_given", where);
  e.time_received = number_field(j, "time_received", where);
  if (j.contains("weight")) {
    e.weight = number_field(j, "weight", where);
    if (!(e.weight > 0 && e.weight <= 1))
      throw IoError(fmt::format("{}: field 'weight' must be in (0, 1] (got {})", where, e.weight));
  }
  if (j.contains("press")) {
    const auto& p = j["press"];
    if (!p.is_number_integer() || p.get<int64_t>() < -1)
      throw IoError(fmt::format("{}: field 'press' must be an integer >= -1 (got {})", where,
                                json_excerpt(p)));
    e.press = p.get<int64_t>();
  }
  bool has_ep = j.contains("received_episode"), has_step = j.contains("received_step");
  if (has_ep != has_step)
    throw IoError(fmt::format("{}: 'received_episode' and 'received_step' come together", where));
  e.received_at =
      has_ep ? StepId{int_field(j, "received_episode", where), int_field(j, "received_step", where)}
             : e.step_id();
  return e;
}

}  // namespace gairl
