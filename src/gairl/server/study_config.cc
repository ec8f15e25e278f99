// The study file: TOML → StudyConfig, every key checked (study_config.h).
#include "gairl/server/study_config.h"

#include <fmt/format.h>

#include <cctype>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "gairl/core/error.h"
#include "gairl/core/settings.h"
#include "gairl/envs/registry.h"
#include "gairl/feedback/credit.h"
#include "gairl/pipeline/agent_jobs.h"
#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/server/session_clock.h"

namespace gairl {

namespace fs = std::filesystem;

namespace {

constexpr size_t kStudyMaxTextBytes = 1 << 20;  // a consent or instructions text file

bool study_is_id(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char ch : s)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_')) return false;
  return true;
}

// The value of `key` in table `t` into `out` when present (ConfigError naming it for a wrong
// type); `out` keeps its default otherwise.
template <class T>
void study_get(const nlohmann::json& t, const char* key, T& out, const SettingsContext& c) {
  if (auto it = t.find(key); it != t.end()) detail::read_value(*it, out, c, key);
}

std::string study_id_field(const nlohmann::json& t, const char* key, const SettingsContext& c) {
  std::string v;
  study_get(t, key, v, c);
  if (!study_is_id(v))
    c.fail(key, fmt::format("must be 1 to 64 letters, digits, '-' or '_' (got \"{}\")", v));
  return v;
}

void study_require(const nlohmann::json& t, const char* key, const SettingsContext& c,
                   const char* what) {
  if (!t.contains(key)) c.fail(key, fmt::format("is required ({})", what));
}

// A table's array of tables (`[[steps]]`), each checked to be a table.
const nlohmann::json& study_tables(const nlohmann::json& j, const char* key,
                                   const SettingsContext& c) {
  static const nlohmann::json kNone = nlohmann::json::array();
  auto it = j.find(key);
  if (it == j.end()) return kNone;
  if (!it->is_array()) c.fail(key, fmt::format("must be an array of tables ([[{}]])", key));
  for (const auto& e : *it)
    if (!e.is_object()) c.fail(key, fmt::format("must be an array of tables ([[{}]])", key));
  return *it;
}

std::string read_study_text(const fs::path& dir, const std::string& name,
                            const SettingsContext& c) {
  if (name.empty()) c.fail("text_file", "is required (a text file beside the study file)");
  const fs::path p = (dir / name).lexically_normal();
  std::error_code ec;
  if (!fs::is_regular_file(p, ec))
    c.fail("text_file", fmt::format("\"{}\": no such file ({})", name, p.string()));
  if (fs::file_size(p, ec) > kStudyMaxTextBytes)
    c.fail("text_file", fmt::format("\"{}\": larger than {} bytes", name, kStudyMaxTextBytes));
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (!in && !in.eof()) c.fail("text_file", fmt::format("\"{}\": cannot be read", name));
  return ss.str();
}

StudyItem parse_study_item(const nlohmann::json& t, const SettingsContext& c) {
  detail::check_keys(
      t, {"id", "kind", "label", "required", "points", "low", "high", "options", "max_chars"}, c);
  StudyItem it;
  it.id = study_id_field(t, "id", c);
  study_get(t, "kind", it.kind, c);
  if (it.kind != "likert" && it.kind != "choice" && it.kind != "text")
    c.fail("kind", fmt::format("must be likert, choice or text (got \"{}\")", it.kind));
  study_get(t, "label", it.label, c);
  if (it.label.empty()) c.fail("label", "is required (the question shown)");
  study_get(t, "required", it.required, c);
  auto only = [&](const char* key, const char* kind) {
    if (t.contains(key) && it.kind != kind)
      c.fail(key, fmt::format("applies to {} items only (this one is {})", kind, it.kind));
  };
  only("points", "likert");
  only("low", "likert");
  only("high", "likert");
  only("options", "choice");
  only("max_chars", "text");
  study_get(t, "points", it.points, c);
  c.require(it.points >= 2 && it.points <= 101, "points", "in [2, 101]", it.points);
  study_get(t, "low", it.low, c);
  study_get(t, "high", it.high, c);
  study_get(t, "options", it.options, c);
  if (it.kind == "choice") {
    if (it.options.size() < 2) c.fail("options", "must list at least 2 answers");
    if (std::set<std::string>(it.options.begin(), it.options.end()).size() != it.options.size())
      c.fail("options", "must not repeat an answer");
  }
  study_get(t, "max_chars", it.max_chars, c);
  c.require(it.max_chars >= 1 && it.max_chars <= 10000, "max_chars", "in [1, 10000]", it.max_chars);
  return it;
}

void parse_session_settings(const nlohmann::json& t, StudySessionSettings& s,
                            const SettingsContext& c) {
  std::string config;
  study_get(t, "config", config, c);
  s.config = config;
  study_get(t, "set", s.set, c);
  study_get(t, "minutes", s.minutes, c);
  study_get(t, "part1_share", s.part1_share, c);
  study_get(t, "fps", s.fps, c);
  c.require(s.fps > 0 && s.fps <= 1000, "fps", "in (0, 1000]", s.fps);
  study_get(t, "credit", s.credit, c);
  if (s.credit != "shown" && s.credit != "deep_tamer")
    c.fail("credit", fmt::format("must be shown or deep_tamer (got \"{}\")", s.credit));
  try {
    check_session_settings("session", SessionPlan{s.minutes, s.part1_share, {0, 0}});
  } catch (const ConfigError& e) {
    c.fail("", fmt::format("minutes / part1_share: {}", e.what()));
  }
}

// The keys each step type takes besides "type" and "id".
const std::map<std::string, std::vector<std::string>>& study_step_keys() {
  static const std::map<std::string, std::vector<std::string>> k = {
      {"consent", {"text_file"}},
      {"instructions", {"text_file"}},
      {"practice", {"seconds", "env"}},
      {"session", {"config", "set", "minutes", "part1_share", "fps", "credit"}},
      {"questionnaire", {"items"}},
      {"completion", {"code", "redirect_url"}},
  };
  return k;
}

void parse_completion(const nlohmann::json& t, StudyStep& s, const SettingsContext& c) {
  study_get(t, "code", s.code, c);
  study_get(t, "redirect_url", s.redirect_url, c);
  if (s.code.empty() && s.redirect_url.empty())
    c.fail("", "a completion step needs code and/or redirect_url");
  if (!s.code.empty() && !study_is_id(s.code))
    c.fail("code", fmt::format("must be 1 to 64 letters, digits, '-' or '_' (got \"{}\")", s.code));
  if (!s.redirect_url.empty()) {
    const bool scheme =
        s.redirect_url.rfind("https://", 0) == 0 || s.redirect_url.rfind("http://", 0) == 0;
    const bool clean = s.redirect_url.find_first_of(" \t\r\n\"'<>\\") == std::string::npos;
    if (!scheme || !clean || s.redirect_url.size() > 2000)
      c.fail("redirect_url",
             fmt::format("must be an http:// or https:// address of at most 2000 characters "
                         "without spaces or quotes (got \"{}\")",
                         s.redirect_url.substr(0, 80)));
  }
}

StudyStep parse_study_step(const nlohmann::json& t, const fs::path& dir, const SettingsContext& c) {
  StudyStep s;
  study_require(t, "type", c,
                "consent, instructions, practice, session, questionnaire or completion");
  study_get(t, "type", s.type, c);
  const auto keys = study_step_keys().find(s.type);
  if (keys == study_step_keys().end())
    c.fail("type", fmt::format("must be consent, instructions, practice, session, questionnaire "
                               "or completion (got \"{}\")",
                               s.type));
  std::vector<std::string> known = keys->second;
  known.insert(known.end(), {"type", "id"});
  detail::check_keys(t, known, c);
  if (t.contains("id")) s.id = study_id_field(t, "id", c);
  if (s.type == "consent" || s.type == "instructions") {
    std::string name;
    study_get(t, "text_file", name, c);
    s.text = read_study_text(dir, name, c);
    s.text_file = name;
  } else if (s.type == "practice") {
    study_get(t, "seconds", s.seconds, c);
    c.require(s.seconds >= 1 && s.seconds <= 3600, "seconds", "in [1, 3600]", s.seconds);
    study_get(t, "env", s.env, c);
  } else if (s.type == "session") {
    parse_session_settings(t, s.session, c);
  } else if (s.type == "questionnaire") {
    const nlohmann::json& items = study_tables(t, "items", c);
    if (items.empty()) c.fail("items", "must list at least one item ([[steps.items]])");
    std::set<std::string> ids;
    for (size_t i = 0; i < items.size(); ++i) {
      const SettingsContext ic{c.file, fmt::format("{}.items[{}]", c.table, i)};
      s.items.push_back(parse_study_item(items[i], ic));
      if (!ids.insert(s.items.back().id).second)
        ic.fail("id", fmt::format("\"{}\" is used by an earlier item", s.items.back().id));
    }
  } else {
    parse_completion(t, s, c);
  }
  return s;
}

// Step ids by default, the order rules (consent first, completion last) and unique ids.
void check_study_steps(StudyConfig& s, const SettingsContext& top) {
  if (s.steps.empty()) top.fail("steps", "must list the study's steps ([[steps]])");
  std::map<std::string, int> of_type;
  std::set<std::string> ids;
  for (size_t i = 0; i < s.steps.size(); ++i) {
    StudyStep& st = s.steps[i];
    const SettingsContext c{top.file, fmt::format("steps[{}]", i)};
    const int n = ++of_type[st.type];
    if (st.id.empty()) st.id = n == 1 ? st.type : fmt::format("{}-{}", st.type, n);
    if (!ids.insert(st.id).second)
      c.fail("id", fmt::format("\"{}\" is used by an earlier step", st.id));
    if (st.type == "consent" && i != 0) c.fail("type", "consent must be the first step");
    if (st.type == "completion" && i + 1 != s.steps.size())
      c.fail("type", "completion must be the last step");
  }
  if (s.steps.back().type != "completion")
    top.fail("steps", "the last step must be a completion step (code and/or redirect_url)");
}

void parse_conditions(StudyConfig& s, const nlohmann::json& j, const SettingsContext& top) {
  const nlohmann::json& conds = study_tables(j, "conditions", top);
  std::set<std::string> names;
  for (size_t i = 0; i < conds.size(); ++i) {
    const SettingsContext c{top.file, fmt::format("conditions[{}]", i)};
    detail::check_keys(conds[i], {"name", "set", "credit"}, c);
    StudyCondition cond;
    study_require(conds[i], "name", c, "the condition's name");
    cond.name = study_id_field(conds[i], "name", c);
    study_get(conds[i], "set", cond.set, c);
    study_get(conds[i], "credit", cond.credit, c);
    if (!cond.credit.empty() && cond.credit != "shown" && cond.credit != "deep_tamer")
      c.fail("credit", fmt::format("must be shown or deep_tamer (got \"{}\")", cond.credit));
    if (!names.insert(cond.name).second)
      c.fail("name", fmt::format("\"{}\" is used by an earlier condition", cond.name));
    s.conditions.push_back(std::move(cond));
  }
  if (s.conditions.empty()) s.conditions.push_back(StudyCondition{"default", {}, ""});
}

}  // namespace

GairlRunConfig study_session_run_config(const StudySessionSettings& ss, const StudyCondition& cond,
                                        const fs::path& dir) {
  std::vector<std::string> set = ss.set;
  set.insert(set.end(), cond.set.begin(), cond.set.end());
  return load_gairl_config(ss.config.empty() ? fs::path() : dir / ss.config, set);
}

namespace {

// Every session's GAIRL config under every condition loads (the run's own checks: env id,
// demonstrations, every key), and a practice step's task exists.
void check_study_runs(StudyConfig& s, const fs::path& dir) {
  const std::vector<int> sessions = s.session_steps();
  for (int i : sessions) {
    const StudySessionSettings& ss = s.steps[i].session;
    for (const StudyCondition& cond : s.conditions) {
      try {
        const GairlRunConfig cfg = study_session_run_config(ss, cond, dir);
        if (s.steps[static_cast<size_t>(i)].env.empty()) s.steps[i].env = cfg.env;
      } catch (const Error& e) {
        throw ConfigError(fmt::format("{}: [steps[{}]] (session \"{}\") under condition \"{}\": {}",
                                      s.file.string(), i, s.steps[i].id, cond.name, e.what()));
      }
    }
  }
  for (size_t i = 0; i < s.steps.size(); ++i) {
    StudyStep& st = s.steps[i];
    if (st.type != "practice") continue;
    const SettingsContext c{s.file.string(), fmt::format("steps[{}]", i)};
    if (st.env.empty()) {
      if (sessions.empty()) c.fail("env", "is required when the study has no session step");
      st.env = s.steps[static_cast<size_t>(sessions.front())].env;
    }
    try {
      (void)make_env(st.env);
    } catch (const Error& e) {
      c.fail("env", fmt::format("\"{}\": {}", st.env, e.what()));
    }
  }
}

}  // namespace

std::vector<int> StudyConfig::session_steps() const {
  std::vector<int> out;
  for (size_t i = 0; i < steps.size(); ++i)
    if (steps[i].type == "session") out.push_back(static_cast<int>(i));
  return out;
}

int StudyConfig::step_index(const std::string& id) const {
  for (size_t i = 0; i < steps.size(); ++i)
    if (steps[i].id == id) return static_cast<int>(i);
  return -1;
}

StudyConfig load_study_config(const fs::path& file) {
  StudyConfig s;
  s.file = file;
  const std::string name = file.string();
  const SettingsContext top{name, ""};
  const nlohmann::json j = detail::toml_to_json(parse_toml_file(file), top);
  detail::check_keys(j,
                     {"name", "seed", "participant_param", "max_concurrent", "max_participants",
                      "session_order", "steps", "conditions"},
                     top);
  study_require(j, "name", top, "the study's name");
  s.name = study_id_field(j, "name", top);
  int64_t seed = 0;
  study_get(j, "seed", seed, top);
  top.require(seed >= 0, "seed", ">= 0", seed);
  s.seed = static_cast<uint64_t>(seed);
  study_get(j, "participant_param", s.participant_param, top);
  if (!study_is_id(s.participant_param) || s.participant_param == "t")
    top.fail("participant_param",
             fmt::format("must be 1 to 64 letters, digits, '-' or '_', not \"t\" (the token's "
                         "parameter; got \"{}\")",
                         s.participant_param));
  study_get(j, "max_concurrent", s.max_concurrent, top);
  top.require(s.max_concurrent >= 0 && s.max_concurrent <= 1024, "max_concurrent",
              "in [0, 1024] (0: the cores available)", s.max_concurrent);
  if (s.max_concurrent == 0) s.max_concurrent = available_cores();
  study_get(j, "max_participants", s.max_participants, top);
  top.require(s.max_participants >= 1 && s.max_participants <= kStudyMaxParticipants,
              "max_participants", fmt::format("in [1, {}]", kStudyMaxParticipants),
              s.max_participants);
  study_get(j, "session_order", s.session_order, top);
  if (s.session_order != "latin_square" && s.session_order != "as_listed")
    top.fail("session_order",
             fmt::format("must be latin_square or as_listed (got \"{}\")", s.session_order));
  const fs::path dir = file.parent_path();
  const nlohmann::json& steps = study_tables(j, "steps", top);
  for (size_t i = 0; i < steps.size(); ++i)
    s.steps.push_back(
        parse_study_step(steps[i], dir, SettingsContext{name, fmt::format("steps[{}]", i)}));
  check_study_steps(s, top);
  parse_conditions(s, j, top);
  check_study_runs(s, dir);
  return s;
}

nlohmann::json study_step_json(const StudyStep& st) {
  nlohmann::json j = {{"id", st.id}, {"type", st.type}};
  if (st.type == "consent" || st.type == "instructions") j["text"] = st.text;
  if (st.type == "practice") j["seconds"] = st.seconds, j["env"] = st.env;
  if (st.type == "session") j["env"] = st.env, j["minutes"] = st.session.minutes;
  if (st.type == "questionnaire") {
    j["items"] = nlohmann::json::array();
    for (const StudyItem& it : st.items) {
      nlohmann::json item = {
          {"id", it.id}, {"kind", it.kind}, {"label", it.label}, {"required", it.required}};
      if (it.kind == "likert")
        item["points"] = it.points, item["low"] = it.low, item["high"] = it.high;
      if (it.kind == "choice") item["options"] = it.options;
      if (it.kind == "text") item["max_chars"] = it.max_chars;
      j["items"].push_back(std::move(item));
    }
  }
  if (st.type == "completion") j["code"] = st.code, j["redirect_url"] = st.redirect_url;
  return j;
}

}  // namespace gairl
