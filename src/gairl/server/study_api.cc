// StudyApi: the study's routes (study_api.h).
#include "gairl/server/study_api.h"

#include <fmt/format.h>

#include <cctype>
#include <fstream>
#include <sstream>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/server/http_server.h"
#include "gairl/server/json_body.h"

namespace gairl {

namespace {

// The study page's files: only these are served.
const HttpFiles kStudyStatic = {
    {"/", {"study.html", "text/html; charset=utf-8"}},
    {"/study.html", {"study.html", "text/html; charset=utf-8"}},
    {"/study.js", {"study.js", "text/javascript; charset=utf-8"}},
    {"/study.css", {"study.css", "text/css; charset=utf-8"}},
};

// A participant id from a URL: what recruiting platforms send (letters, digits, '-', '_', '.').
void check_participant_id(const std::string& id, const std::string& param) {
  bool ok = !id.empty() && id.size() <= 64;
  for (char c : id)
    ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.');
  if (!ok)
    throw ConfigError(fmt::format(
        "POST /api/arrive: {} must be 1 to 64 letters, digits, '-', '_' or '.' (got {})", param,
        json_excerpt(id)));
}

// The body's field `key` of JSON type `want` ("a string", …); ConfigError naming it otherwise.
const nlohmann::json& study_field(const nlohmann::json& body, const char* key,
                                  bool (*is)(const nlohmann::json&), const char* want,
                                  const std::string& where) {
  static const nlohmann::json kNull;
  auto it = body.find(key);
  if (it == body.end() || !is(*it))
    throw ConfigError(fmt::format("{}: field '{}' must be {} (got {})", where, key, want,
                                  it == body.end() ? "nothing" : json_excerpt(*it)));
  return it == body.end() ? kNull : *it;
}

bool study_is_string(const nlohmann::json& j) { return j.is_string(); }
bool study_is_bool(const nlohmann::json& j) { return j.is_boolean(); }
bool study_is_object(const nlohmann::json& j) { return j.is_object(); }

// The routes of a participant's live step: /api/live/X → the session's /api/X.
bool study_is_live_route(std::string_view path, bool& post) {
  post = path == "/api/live/join" || path == "/api/live/feedback" || path == "/api/live/control";
  return post || path == "/api/live/state" || path == "/api/live/events";
}

// The live page's files under /live/ (the same as `gairl serve`'s page).
HttpFiles study_files_with_live_page(const HttpServerConfig& config) {
  HttpFiles files = http_read_files(config.web_dir, kStudyStatic);
  for (auto& [route, file] : http_read_files(config.web_dir, http_live_page_routes()))
    files["/live" + route] = std::move(file);
  return files;
}

}  // namespace

StudyApi::StudyApi(StudyStore& store, const HttpServerConfig& config, StudySessions* sessions)
    : store_(store),
      sessions_(sessions),
      admin_token_(config.token),
      files_(study_files_with_live_page(config)) {}

void StudyApi::set_port(int port) {
  port_ = port;
  if (sessions_) sessions_->set_port(port);
}

HttpReply StudyApi::handle(const HttpRequestView& r) const {
  const size_t q = r.target.find('?');
  const std::string_view path = r.target.substr(0, q);
  const std::string_view query = q == std::string_view::npos ? "" : r.target.substr(q + 1);
  const bool get = r.method == "GET" || r.method == "HEAD";
  if (path.substr(0, 5) == "/api/") {
    if (!get && !http_origin_ok(r, port_.load()))
      return http_error_reply(403,
                              "requests from origin " + http_cut(r.origin, 100) + " are refused");
    try {
      return route(r, path, query);
    } catch (const ConfigError& e) {
      return http_error_reply(400, e.what());
    } catch (const InvalidState& e) {
      return http_error_reply(409, e.what());
    } catch (const std::exception& e) {
      // A store that cannot be written: nothing was acknowledged.
      return http_error_reply(
          500, std::string(r.method.substr(0, 8)) + " " + http_cut(path, 40) + ": " + e.what());
    }
  }
  return http_file_reply(files_, r, path);
}

HttpReply StudyApi::route(const HttpRequestView& r, std::string_view path,
                          std::string_view query) const {
  const std::string where = std::string(r.method.substr(0, 8)) + " " + http_cut(path, 40);
  std::string token(http_bearer(r.authorization));
  if (token.empty()) token = http_query_value(query, "t");
  const bool admin = !token.empty() && http_same(token, admin_token_);
  bool live_post = false;
  const bool live = study_is_live_route(path, live_post);
  const bool post = path == "/api/arrive" || path == "/api/consent" || path == "/api/answers" ||
                    path == "/api/done" || live_post;
  const bool known = post || live || path == "/api/me" || path == "/api/admin/dashboard" ||
                     path == "/api/admin/download";
  if (!known) return http_error_reply(404, "no such route: " + where);
  if (post != (r.method == "POST") || (!post && r.method != "GET"))
    return http_error_reply(405,
                            std::string(path) + " answers " + (post ? "POST" : "GET") + " only");
  if (path.substr(0, 11) == "/api/admin/") {
    if (!admin) {
      HttpReply e =
          http_error_reply(401, "the admin token is required (the one gairl study printed)");
      e.headers.emplace_back("WWW-Authenticate", "Bearer");
      return e;
    }
    return admin_route(path);
  }
  if (post && !http_is_json_type(r.content_type))
    throw ConfigError(fmt::format(
        "{}: Content-Type must be application/json (optionally ; charset=utf-8), got '{}'", where,
        http_cut(r.content_type, 60)));
  if (path == "/api/arrive") {
    // The participant id is the study's URL parameter, passed on from the page's address.
    const std::string id = http_query_value(query, store_.study().participant_param);
    if (!id.empty()) check_participant_id(id, store_.study().participant_param);
    const std::string fresh = make_session_token();
    const StudyParticipant p = store_.arrive(id, fresh);
    nlohmann::json out = participant_json(p);
    out["token"] = fresh;
    return http_json_reply(200, out);
  }
  const std::optional<StudyParticipant> me = token.empty() ? std::nullopt : store_.find(token);
  if (!me) {
    HttpReply e = http_error_reply(
        401, "a participant's token is required (the t= of the study page's address)");
    e.headers.emplace_back("WWW-Authenticate", "Bearer");
    return e;
  }
  if (path == "/api/me") return http_json_reply(200, participant_json(*me));
  if (live) return live_route(r, path, *me, token);
  return participant_route(r, path, token);
}

HttpReply StudyApi::live_route(const HttpRequestView& r, std::string_view path,
                               const StudyParticipant& me, const std::string& token) const {
  if (!sessions_) return http_error_reply(404, "this study server runs no live sessions");
  if (path != "/api/live/join")
    return sessions_->forward(me, r, "/api" + std::string(path.substr(9)));
  const std::string where = "POST /api/live/join";
  const nlohmann::json body = parse_json_body(r.body, where);
  if (!body.is_object()) throw ConfigError(where + ": the body must be a JSON object");
  const std::string step =
      study_field(body, "step", study_is_string, "a step id", where).get<std::string>();
  return http_json_reply(200, sessions_->join(me, token, step));
}

HttpReply StudyApi::participant_route(const HttpRequestView& r, std::string_view path,
                                      const std::string& token) const {
  const std::string where = "POST " + std::string(path);
  const nlohmann::json body = parse_json_body(r.body, where);
  if (!body.is_object()) throw ConfigError(where + ": the body must be a JSON object");
  StudyParticipant p;
  if (path == "/api/consent") {
    p = store_.consent(
        token, study_field(body, "agree", study_is_bool, "true or false", where).get<bool>());
  } else {
    const std::string step =
        study_field(body, "step", study_is_string, "a step id", where).get<std::string>();
    if (path == "/api/answers")
      p = store_.answer(token, step,
                        study_field(body, "answers", study_is_object, "an object", where));
    else if (sessions_ && store_.find(token) && sessions_->holds(*store_.find(token), step))
      throw InvalidState(
          fmt::format("step \"{}\" is live: its session's end completes it, not POST /api/done",
                      step.substr(0, 64)));
    else
      p = store_.step_done(token, step);
  }
  return http_json_reply(200, participant_json(p));
}

nlohmann::json StudyApi::participant_json(const StudyParticipant& p) const {
  const StudyConfig& s = store_.study();
  const std::vector<int> steps = store_.steps(p);
  nlohmann::json j = {{"participant", p.id},
                      {"study", s.name},
                      {"steps", steps.size()},
                      {"position", p.step},
                      {"declined", p.consent == "declined"},
                      {"live", sessions_ ? sessions_->live_json(p) : nlohmann::json()}};
  if (p.consent != "declined") {
    const StudyStep& st = s.steps[static_cast<size_t>(steps[static_cast<size_t>(p.step)])];
    j["step"] = study_step_json(st);
    if (st.type == "questionnaire" && p.answers.count(st.id)) j["answers"] = p.answers.at(st.id);
  }
  j["completed"] = p.consent != "declined" && p.step + 1 == static_cast<int>(steps.size());
  return j;
}

namespace {

// A participant's presses over their live steps (the finished ones' records, plus the one running
// now) and their current return: the running session's latest greedy evaluation, else the final
// one of their last finished session (their order), null before any.
nlohmann::json study_dashboard_progress(const StudyParticipant& p, const StudySessions* sessions) {
  int64_t presses = 0;
  for (const auto& [step, d] : p.details)
    if (d.is_object() && d.contains("presses") && d["presses"].is_number_integer())
      presses += d["presses"].get<int64_t>();
  nlohmann::json ret = nullptr;
  for (const std::string& step : p.order) {
    const auto it = p.details.find(step);
    if (it == p.details.end() || !it->second.is_object()) continue;
    const nlohmann::json eval =
        it->second.value("/result/agents/gairl/eval/mean"_json_pointer, nlohmann::json());
    if (eval.is_number()) ret = eval;
  }
  const nlohmann::json live = sessions ? sessions->dashboard_live(p) : nlohmann::json();
  // A session whose end is being recorded is running still: its detail counts, not it.
  if (live.is_object() && !p.details.count(live.value("step", ""))) {
    presses += live.value("presses", int64_t{0});
    if (live["return"].is_number()) ret = live["return"];
  }
  return {{"presses", presses}, {"return", ret}};
}

}  // namespace

nlohmann::json StudyApi::dashboard_json() const {
  const StudyConfig& s = store_.study();
  nlohmann::json people = nlohmann::json::array();
  std::map<std::string, std::pair<int, int>> per;  // condition → assigned, completed
  for (const StudyCondition& c : s.conditions) per[c.name] = {0, 0};
  int declined = 0;
  for (const StudyParticipant& p : store_.participants()) {
    const std::vector<int> steps = store_.steps(p);
    const nlohmann::json progress = study_dashboard_progress(p, sessions_);
    const bool completed = p.consent != "declined" && p.step + 1 == static_cast<int>(steps.size());
    if (!p.condition.empty()) ++per[p.condition].first, per[p.condition].second += completed;
    declined += p.consent == "declined";
    people.push_back({{"participant", p.id},
                      {"arrival", p.arrival},
                      {"condition", p.condition},
                      {"order", p.order},
                      {"consent", p.consent},
                      {"step", s.steps[static_cast<size_t>(steps[static_cast<size_t>(p.step)])].id},
                      {"position", p.step},
                      {"completed", completed},
                      {"presses", progress.at("presses")},
                      {"return", progress.at("return")},
                      {"arrived", p.arrived},
                      {"last_seen", p.last_seen}});
  }
  nlohmann::json conds = nlohmann::json::object();
  for (const auto& [name, n] : per) conds[name] = {{"assigned", n.first}, {"completed", n.second}};
  return {{"study", s.name},
          {"participants", people},
          {"conditions", conds},
          {"arrivals", people.size()},
          {"declined", declined}};
}

HttpReply StudyApi::admin_route(std::string_view path) const {
  if (path == "/api/admin/dashboard") return http_json_reply(200, dashboard_json());
  // The download: the store's records (complete lines) and the study's steps, one JSON bundle.
  const LoadedLines lines = load_json_lines(store_.path());
  nlohmann::json steps = nlohmann::json::array();
  for (const StudyStep& st : store_.study().steps) steps.push_back(study_step_json(st));
  HttpReply r = http_json_reply(
      200, {{"study", store_.study().name}, {"steps", steps}, {"records", lines.lines}});
  r.headers.emplace_back("Content-Disposition",
                         "attachment; filename=\"" + store_.study().name + "-study.json\"");
  return r;
}

}  // namespace gairl
