// StudyStore: the participants' records, their replay and the assignment (study_store.h).
#include "gairl/server/study_store.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/core/rng.h"
#include "gairl/core/sha256.h"

namespace gairl {

namespace fs = std::filesystem;

namespace {

double study_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// UTF-8 code points of `s` (bytes that do not continue a sequence).
size_t study_chars(const std::string& s) {
  size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;
  return n;
}

void check_study_answer(const StudyItem& it, const nlohmann::json& a, const std::string& where) {
  const std::string at = fmt::format("{}: item '{}'", where, it.id);
  if (it.kind == "likert") {
    if (!a.is_number_integer() || a.get<int64_t>() < 1 || a.get<int64_t>() > it.points)
      throw ConfigError(
          fmt::format("{} must be an integer in [1, {}] (got {})", at, it.points, json_excerpt(a)));
  } else if (it.kind == "choice") {
    if (!a.is_string() ||
        std::find(it.options.begin(), it.options.end(), a.get<std::string>()) == it.options.end())
      throw ConfigError(fmt::format("{} must be one of its {} options (got {})", at,
                                    it.options.size(), json_excerpt(a)));
  } else if (!a.is_string() ||
             study_chars(a.get<std::string>()) > static_cast<size_t>(it.max_chars)) {
    throw ConfigError(fmt::format("{} must be a text of at most {} characters (got {})", at,
                                  it.max_chars, json_excerpt(a)));
  }
}

// The answers, checked against the questionnaire's items: an object, no unknown item, every
// required item answered (an optional one may be absent or null).
nlohmann::json checked_study_answers(const StudyStep& q, const nlohmann::json& answers) {
  const std::string where = "answers of '" + q.id + "'";
  if (!answers.is_object())
    throw ConfigError(fmt::format("{} must be an object of item id → answer (got {})", where,
                                  json_excerpt(answers)));
  for (const auto& [k, v] : answers.items()) {
    (void)v;
    if (std::none_of(q.items.begin(), q.items.end(), [&](const StudyItem& i) { return i.id == k; }))
      throw ConfigError(
          fmt::format("{}: no item '{}' in this questionnaire", where, k.substr(0, 64)));
  }
  nlohmann::json out = nlohmann::json::object();
  for (const StudyItem& it : q.items) {
    auto a = answers.find(it.id);
    if (a == answers.end() || a->is_null()) {
      if (it.required) throw ConfigError(fmt::format("{}: item '{}' is required", where, it.id));
      continue;
    }
    check_study_answer(it, *a, where);
    out[it.id] = *a;
  }
  return out;
}

}  // namespace

int balanced_condition(const std::vector<int>& counts, double draw) {
  const int least = *std::min_element(counts.begin(), counts.end());
  std::vector<int> tied;
  for (size_t i = 0; i < counts.size(); ++i)
    if (counts[i] == least) tied.push_back(static_cast<int>(i));
  const auto k =
      std::min(tied.size() - 1, static_cast<size_t>(draw * static_cast<double>(tied.size())));
  return tied[k];
}

int latin_square_rows(int n) { return n % 2 == 0 ? n : 2 * n; }

std::vector<int> latin_square_row(int n, int r) {
  // Williams' first row 0, 1, n-1, 2, n-2, …; row k adds k to each (mod n); odd n: the mirrors.
  std::vector<int> first(static_cast<size_t>(n));
  for (int j = 0, lo = 1, hi = n - 1; j < n; ++j)
    first[static_cast<size_t>(j)] = j == 0 ? 0 : (j % 2 == 1 ? lo++ : hi--);
  const int rows = latin_square_rows(n);
  r = ((r % rows) + rows) % rows;
  std::vector<int> row(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) row[static_cast<size_t>(j)] = (first[static_cast<size_t>(j)] + r) % n;
  if (r >= n) std::reverse(row.begin(), row.end());
  return row;
}

StudyStore::StudyStore(const StudyConfig& study, const fs::path& out)
    : study_(study), path_(out / "study.jsonl") {
  std::error_code ec;
  if (!fs::exists(path_, ec)) {
    lines_ = DurableLines::create(path_, {{"format", kStudyStoreFormat},
                                          {"version", kStudyStoreVersion},
                                          {"study", study.name},
                                          {"file", study.file.string()},
                                          {"created", study_now()}});
    return;
  }
  LoadedLines loaded;
  lines_ = DurableLines::reopen(path_, loaded);
  warning_ = loaded.warning;
  if (loaded.lines.empty() || !loaded.lines[0].contains("format") ||
      loaded.lines[0]["format"] != kStudyStoreFormat)
    throw IoError(
        fmt::format("{}: not a gairl study store (its first line must have \"format\": "
                    "\"{}\")",
                    path_.string(), kStudyStoreFormat));
  const nlohmann::json& h = loaded.lines[0];
  if (!h.contains("version") || h["version"] != kStudyStoreVersion)
    throw IoError(fmt::format("{}: store version {} is not supported (this build reads {})",
                              path_.string(), json_excerpt(h.value("version", nlohmann::json())),
                              kStudyStoreVersion));
  if (!h.contains("study") || h["study"] != study.name)
    throw IoError(fmt::format("{}: the store of study {}, not of \"{}\" ({}); give another --out",
                              path_.string(), json_excerpt(h.value("study", nlohmann::json())),
                              study.name, study.file.string()));
  std::lock_guard lk(mu_);
  for (size_t i = 1; i < loaded.lines.size(); ++i) {
    const std::string where = fmt::format("{}:{}", path_.string(), i + 1);
    try {
      apply(loaded.lines[i], where);
    } catch (const nlohmann::json::exception& e) {
      throw IoError(fmt::format("{}: malformed record ({})", where, e.what()));
    }
  }
}

std::vector<int> StudyStore::steps(const StudyParticipant& p) const {
  std::vector<int> out(study_.steps.size());
  for (size_t i = 0; i < out.size(); ++i) out[i] = static_cast<int>(i);
  if (p.order.empty()) return out;
  size_t k = 0;
  for (int& s : out)
    if (study_.steps[static_cast<size_t>(s)].type == "session") s = study_.step_index(p.order[k++]);
  return out;
}

nlohmann::json StudyStore::assignment_record() const {
  std::vector<int> counts(study_.conditions.size(), 0);
  int assigned = 0;
  for (const StudyParticipant& q : participants_)
    for (size_t c = 0; c < counts.size(); ++c)
      if (q.condition == study_.conditions[c].name) ++counts[c], ++assigned;
  Rng rng(study_.seed ^ (0x9E3779B97F4A7C15ULL * static_cast<uint64_t>(assigned + 1)));
  const double draw = rng.uniform();
  const int c = balanced_condition(counts, draw);
  const std::vector<int> sessions = study_.session_steps();
  const int n = static_cast<int>(sessions.size());
  const int row =
      study_.session_order == "latin_square" && n > 1 ? counts[c] % latin_square_rows(n) : 0;
  nlohmann::json order = nlohmann::json::array();
  const std::vector<int> perm = n > 0 ? latin_square_row(n, row) : std::vector<int>{};
  for (int k = 0; k < n; ++k)
    order.push_back(study_
                        .steps[static_cast<size_t>(sessions[static_cast<size_t>(
                            study_.session_order == "latin_square" ? perm[k] : k)])]
                        .id);
  nlohmann::json count_json = nlohmann::json::object();
  for (size_t k = 0; k < counts.size(); ++k) count_json[study_.conditions[k].name] = counts[k];
  return {{"condition", study_.conditions[static_cast<size_t>(c)].name},
          {"order", order},
          {"row", row},
          {"draw", draw},
          {"counts_before", count_json}};
}

void StudyStore::advance(StudyParticipant& p) {
  const int last = static_cast<int>(study_.steps.size()) - 1;
  if (p.step < last) ++p.step;
}

void StudyStore::apply(const nlohmann::json& r, const std::string& where) {
  const std::string kind = r.value("record", "");
  const std::string id = r.value("participant", "");
  if (kind == "arrival") {
    if (by_id_.count(id)) throw IoError(where + ": participant \"" + id + "\" arrives twice");
    StudyParticipant p;
    p.id = id;
    p.token_hash = r.value("token_sha256", "");
    p.arrival = static_cast<int>(participants_.size());
    p.generated = r.value("generated", false);
    p.arrived = p.last_seen = r.value("time", 0.0);
    by_id_[id] = participants_.size();
    by_token_[p.token_hash] = participants_.size();
    participants_.push_back(std::move(p));
  }
  auto it = by_id_.find(id);
  if (it == by_id_.end())
    throw IoError(
        fmt::format("{}: a \"{}\" record of unknown participant \"{}\"", where, kind, id));
  StudyParticipant& p = participants_[it->second];
  const auto assign = [&](const nlohmann::json& a) {
    p.condition = a.value("condition", "");
    p.order_row = a.value("row", 0);
    p.order = a.value("order", std::vector<std::string>{});
    for (const std::string& s : p.order)
      if (study_.step_index(s) < 0)
        throw IoError(
            fmt::format("{}: session step \"{}\" is not in {}", where, s, study_.file.string()));
  };
  if (kind == "arrival") {
    if (r.contains("assignment")) assign(r["assignment"]);
  } else if (kind == "consent") {
    p.consent = r.value("agree", false) ? "agreed" : "declined";
    if (r.contains("assignment")) assign(r["assignment"]);
    if (p.consent == "agreed") advance(p);
  } else if (kind == "step" || kind == "answers") {
    const std::vector<int> s = steps(p);
    const std::string& current =
        study_.steps[static_cast<size_t>(s[static_cast<size_t>(p.step)])].id;
    if (r.value("step", "") != current)
      throw IoError(fmt::format("{}: participant \"{}\" completes step \"{}\" while at \"{}\"",
                                where, id, r.value("step", ""), current));
    if (kind == "answers") p.answers[current] = r.value("answers", nlohmann::json::object());
    if (kind == "step" && r.contains("detail")) p.details[current] = r["detail"];
    advance(p);
  } else if (kind != "arrival") {
    throw IoError(fmt::format("{}: unknown record \"{}\"", where, kind.substr(0, 40)));
  }
  p.last_seen = std::max(p.last_seen, r.value("time", 0.0));
}

void StudyStore::commit(nlohmann::json record) {
  record["time"] = study_now();
  lines_->append(record);
  apply(record, path_.string());
}

StudyParticipant StudyStore::arrive(const std::string& id_in, const std::string& token) {
  std::lock_guard lk(mu_);
  if (participants_.size() >= static_cast<size_t>(study_.max_participants))
    throw InvalidState(fmt::format("the study takes no more participants (max_participants {})",
                                   study_.max_participants));
  std::string id = id_in;
  const bool generated = id.empty();
  if (generated)
    id = fmt::format("p-{}-{}", participants_.size() + 1, sha256_hex(token).substr(0, 8));
  if (by_id_.count(id))
    throw InvalidState(
        fmt::format("participant \"{}\" has arrived already: continue with the "
                    "address you were given then (it holds your token)",
                    id.substr(0, 64)));
  nlohmann::json r = {{"record", "arrival"},
                      {"participant", id},
                      {"token_sha256", sha256_hex(token)},
                      {"generated", generated}};
  // A study without a consent step assigns on arrival; otherwise on agreeing.
  if (study_.steps.front().type != "consent") {
    r["assignment"] = assignment_record();
  }
  commit(std::move(r));
  return participants_.back();
}

std::optional<StudyParticipant> StudyStore::find(const std::string& token) {
  std::lock_guard lk(mu_);
  auto it = by_token_.find(sha256_hex(token));
  if (it == by_token_.end()) return std::nullopt;
  participants_[it->second].last_seen = study_now();
  return participants_[it->second];
}

std::optional<StudyParticipant> StudyStore::by_id(const std::string& id) const {
  std::lock_guard lk(mu_);
  auto it = by_id_.find(id);
  if (it == by_id_.end()) return std::nullopt;
  return participants_[it->second];
}

StudyParticipant& StudyStore::at_token(const std::string& token) {
  auto it = by_token_.find(sha256_hex(token));
  if (it == by_token_.end()) throw InvalidState("no participant holds this token");
  return participants_[it->second];
}

StudyParticipant StudyStore::consent(const std::string& token, bool agree) {
  std::lock_guard lk(mu_);
  StudyParticipant& p = at_token(token);
  if (study_.steps.front().type != "consent" || p.step != 0 || !p.consent.empty())
    throw InvalidState(fmt::format("participant \"{}\" is not at the consent step", p.id));
  nlohmann::json r = {{"record", "consent"}, {"participant", p.id}, {"agree", agree}};
  if (agree) r["assignment"] = assignment_record();
  commit(std::move(r));
  return p;
}

StudyParticipant StudyStore::step_done(const std::string& token, const std::string& step_id,
                                       const nlohmann::json& detail) {
  std::lock_guard lk(mu_);
  StudyParticipant& p = at_token(token);
  const StudyStep& st = study_.steps[static_cast<size_t>(steps(p)[static_cast<size_t>(p.step)])];
  if (p.consent == "declined") throw InvalidState("the participant declined; the study ended");
  if (st.id != step_id)
    throw InvalidState(fmt::format("step \"{}\" is not the participant's current step (\"{}\")",
                                   step_id.substr(0, 64), st.id));
  if (st.type == "consent" || st.type == "questionnaire" || st.type == "completion")
    throw InvalidState(fmt::format("step \"{}\" ({}) is completed by {}", st.id, st.type,
                                   st.type == "consent"         ? "POST /api/consent"
                                   : st.type == "questionnaire" ? "POST /api/answers"
                                                                : "nothing (it is the last)"));
  nlohmann::json r = {{"record", "step"}, {"participant", p.id}, {"step", st.id}};
  if (!detail.is_null()) r["detail"] = detail;
  commit(std::move(r));
  return p;
}

StudyParticipant StudyStore::answer(const std::string& token, const std::string& step_id,
                                    const nlohmann::json& answers) {
  std::lock_guard lk(mu_);
  StudyParticipant& p = at_token(token);
  const StudyStep& st = study_.steps[static_cast<size_t>(steps(p)[static_cast<size_t>(p.step)])];
  if (p.consent == "declined") throw InvalidState("the participant declined; the study ended");
  if (st.id != step_id || st.type != "questionnaire")
    throw InvalidState(
        fmt::format("\"{}\" is not the participant's current questionnaire (they "
                    "are at \"{}\")",
                    step_id.substr(0, 64), st.id));
  commit({{"record", "answers"},
          {"participant", p.id},
          {"step", st.id},
          {"answers", checked_study_answers(st, answers)}});
  return p;
}

std::vector<StudyParticipant> StudyStore::participants() const {
  std::lock_guard lk(mu_);
  return participants_;
}

std::map<std::string, int> StudyStore::condition_counts() const {
  std::lock_guard lk(mu_);
  std::map<std::string, int> out;
  for (const StudyCondition& c : study_.conditions) out[c.name] = 0;
  for (const StudyParticipant& p : participants_)
    if (!p.condition.empty()) ++out[p.condition];
  return out;
}

std::filesystem::path study_session_dir(const std::filesystem::path& out, int arrival,
                                        const std::string& step_id) {
  return out / "sessions" / ("a" + std::to_string(arrival)) / step_id;
}

}  // namespace gairl
