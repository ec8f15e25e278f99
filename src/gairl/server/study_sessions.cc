// StudySessions: the study's live steps (study_sessions.h).
#include "gairl/server/study_sessions.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <set>
#include <utility>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/envs/registry.h"
#include "gairl/feedback/feedback_log.h"
#include "gairl/server/http_server.h"
#include "gairl/server/json_body.h"
#include "gairl/server/live_session.h"
#include "gairl/server/serve_run.h"
#include "gairl/server/web_feedback.h"

namespace gairl {

namespace fs = std::filesystem;

namespace {

// The person's presses a web log holds (each acknowledged only once written there); its
// events are a press's credited pieces.
// Null when the log cannot be read (the step's end is recorded all the same).
nlohmann::json study_logged_presses(const fs::path& log) {
  std::set<int64_t> presses;
  try {
    for (const FeedbackEvent& e : load_feedback_log(log).events) presses.insert(e.press);
  } catch (const Error&) {
    return nullptr;
  }
  return static_cast<int64_t>(presses.size());
}

// The person's presses acknowledged by a running live session, from its state (GET /api/state).
int64_t study_live_presses(const nlohmann::json& state) {
  const nlohmann::json& f = state.value("feedback", nlohmann::json());
  return f.is_object() ? f.value("presses", int64_t{0}) : 0;
}

// The step's folder, or (a restarted study: the folder holds an earlier, interrupted run) its
// first free restart-K below it; the earlier run's files stay where they are.
fs::path study_fresh_live_dir(const fs::path& base) {
  std::error_code ec;
  if (!fs::exists(base, ec) || fs::is_empty(base, ec)) return base;
  for (int k = 1;; ++k) {
    const fs::path d = base / fmt::format("restart-{}", k);
    if (!fs::exists(d, ec)) return d;
  }
}

const StudyCondition& study_condition_of(const StudyConfig& s, const std::string& name) {
  for (const StudyCondition& c : s.conditions)
    if (c.name == name) return c;
  return s.conditions.front();  // not assigned (a study without consent assigns at arrival)
}

}  // namespace

// A live session and its routes, owned together (the routes refer to the session); an events
// stream holds them (aliased to the routes) while it is open.
struct StudySessions::LiveRoutes {
  LiveRoutes(LiveSessionConfig sc, const HttpServerConfig& hc)
      : session(std::move(sc)), api(session, hc) {}
  LiveSession session;
  HttpApi api;
};

struct StudySessions::Live {
  int arrival = 0;
  std::string token;              // the participant's capability (their step is recorded under it)
  std::string condition;          // the participant's
  std::string step, mode;         // the step's id; "practice" or "session"
  std::string status = "queued";  // queued | running | ended
  std::string end;                // ended: "done", "stopped" or the error
  std::string session_token;      // the live session's own (never leaves the server)
  fs::path dir;
  std::shared_ptr<LiveRoutes> routes;
  std::unique_ptr<ServeRun> run;
};

StudySessions::StudySessions(StudyStore& store, fs::path out, HttpServerConfig http)
    : store_(store),
      out_(std::move(out)),
      http_(std::move(http)),
      max_concurrent_(std::max(1, store.study().max_concurrent)) {
  reaper_ = std::thread([this] { reap_loop(); });
}

StudySessions::~StudySessions() {
  std::vector<ServeRun*> runs;
  {
    std::lock_guard lk(mu_);
    stopping_ = true;
    for (auto& [arrival, l] : live_) {
      if (l->routes) l->routes->session.stop();
      if (l->run) runs.push_back(l->run.get());
    }
  }
  cv_.notify_all();
  reaper_.join();
  for (ServeRun* r : runs) {
    try {
      r->join();
    } catch (const std::exception&) {  // reported by finished()
    }
  }
  live_.clear();
}

void StudySessions::set_port(int port) {
  std::lock_guard lk(mu_);
  port_ = port;
  for (auto& [arrival, l] : live_)
    if (l->routes) l->routes->api.set_port(port);
}

int StudySessions::running() const {
  std::lock_guard lk(mu_);
  int n = 0;
  for (const auto& [arrival, l] : live_) n += l->mode == "session" && l->status == "running";
  return n;
}

nlohmann::json StudySessions::join(const StudyParticipant& p, const std::string& token,
                                   const std::string& step_id) {
  const StudyConfig& s = store_.study();
  std::unique_lock lk(mu_);
  auto it = live_.find(p.arrival);
  if (it != live_.end() && it->second->step == step_id && it->second->status != "ended")
    return live_json_locked(*it->second);
  if (p.consent == "declined") throw InvalidState("the participant declined; the study ended");
  const StudyStep& st = s.steps[static_cast<size_t>(store_.steps(p)[static_cast<size_t>(p.step)])];
  if (st.id != step_id)
    throw InvalidState(fmt::format("step \"{}\" is not the participant's current step (\"{}\")",
                                   step_id.substr(0, 64), st.id));
  if (st.type != "practice" && st.type != "session")
    throw InvalidState(
        fmt::format("step \"{}\" is a {} step, not a practice or session step", st.id, st.type));
  // The previous step's session (its end just recorded) may still be being let go.
  auto letting_go = [&] {
    it = live_.find(p.arrival);
    return it != live_.end() && (it->second->run || it->second->routes);
  };
  if (letting_go()) cv_.wait_for(lk, std::chrono::seconds(10), [&] { return !letting_go(); });
  if (letting_go())
    throw InvalidState("the participant's previous live session is still ending; join again");
  if (it != live_.end()) live_.erase(it);
  auto l = std::make_unique<Live>();
  l->arrival = p.arrival;
  l->token = token;
  l->condition = p.condition;
  l->step = st.id;
  l->mode = st.type;
  Live& live = *l;
  live_[p.arrival] = std::move(l);
  int running = 0;
  for (const auto& [arrival, other] : live_)
    running += other->mode == "session" && other->status == "running";
  if (live.mode == "practice" || running < max_concurrent_) {
    try {
      start_locked(live);
    } catch (...) {
      live_.erase(p.arrival);
      throw;
    }
  } else {
    queue_.push_back(p.arrival);
  }
  return live_json_locked(live);
}

void StudySessions::start_locked(Live& l) {
  const StudyConfig& s = store_.study();
  const StudyStep& st = s.steps[static_cast<size_t>(s.step_index(l.step))];
  l.dir = study_fresh_live_dir(study_session_dir(out_, l.arrival, l.step));
  fs::create_directories(l.dir);
  HttpServerConfig hc = http_;
  hc.token = make_session_token();
  l.session_token = hc.token;
  const StudyCondition& cond = study_condition_of(s, l.condition);
  ServeOptions o;
  o.handle_signals = false;
  o.seed = static_cast<uint64_t>(l.arrival);
  o.credit = cond.credit.empty() ? st.session.credit : cond.credit;
  ServeRun::Body body;
  if (l.mode == "practice") {
    LiveSessionConfig sc;
    sc.mode = "watch";
    sc.env = st.env;
    sc.fps = o.fps;
    l.routes = std::make_shared<LiveRoutes>(sc, hc);
    std::shared_ptr<Env> env = make_env(st.env);
    auto presses = watch_press_source(o, st.env, l.dir / "presses.jsonl", l.step);
    body = [o, env, presses, seconds = st.seconds, &session = l.routes->session] {
      serve_playback(o, *env, nullptr, session, presses, seconds);
      if (session.stopped()) return nlohmann::json();
      return nlohmann::json{{"presses", presses->stats().presses}};
    };
  } else {
    const StudySessionSettings& ss = st.session;
    o.fps = ss.fps;
    o.minutes = ss.minutes;
    o.part1_share = ss.part1_share;
    o.wait_start = true;
    const GairlRunConfig cfg = study_session_run_config(ss, cond, s.file.parent_path());
    l.routes = std::make_shared<LiveRoutes>(training_session_config(o, cfg, "session"), hc);
    // --wait-start: the page's Start begins the run (its length is the study's).
    body = [o, cfg, dir = l.dir, &session = l.routes->session] {
      if (!session.wait_for_start()) return nlohmann::json();
      return serve_training(o, cfg, dir, session, "session", 0, false, false);
    };
  }
  l.routes->api.set_port(port_);
  l.status = "running";
  l.run = std::make_unique<ServeRun>(l.routes->session, std::move(body),
                                     [this, a = l.arrival] { finished(a); });
}

nlohmann::json StudySessions::dashboard_live(const StudyParticipant& p) const {
  std::shared_ptr<LiveRoutes> routes;
  std::string live_step;
  {
    std::lock_guard lk(mu_);
    const auto it = live_.find(p.arrival);
    if (it == live_.end() || it->second->status != "running") return nullptr;
    routes = it->second->routes;
    live_step = it->second->step;
  }
  const nlohmann::json state = routes->session.state();
  const nlohmann::json& eval = state.at("metrics").value("eval", nlohmann::json());
  return {{"step", live_step},
          {"presses", study_live_presses(state)},
          {"return", eval.is_object() ? eval.value("return", nlohmann::json()) : nullptr}};
}

void StudySessions::finished(int arrival) {
  std::string token, step, mode, error;
  fs::path dir;
  nlohmann::json result, state;
  {
    std::lock_guard lk(mu_);
    const auto it = live_.find(arrival);
    if (it == live_.end() || !it->second->run) return;
    const Live& l = *it->second;
    token = l.token, step = l.step, mode = l.mode, dir = l.dir;
    result = l.run->result();
    error = l.run->error();
    state = l.routes->session.state();
  }
  if (!result.is_null()) {
    try {
      nlohmann::json detail = {{"serve_dir", dir.lexically_relative(out_).generic_string()}};
      if (mode == "session") {
        detail["result"] =
            read_json_file(fs::path(result.at("run_dir").get<std::string>()) / "summary.json");
        // The person's presses, and the share of their recent ones whose sign H agreed with at
        // the end (null when there were too few): the dashboard's and `gairl study report`'s.
        detail["presses"] = study_logged_presses(fs::path(result.at("run_dir").get<std::string>()) /
                                                 "feedback-web.jsonl");
        detail["h_agree"] = state.at("metrics").value("h_agree", nlohmann::json());
      } else {
        detail["presses"] = result.at("presses");
      }
      store_.step_done(token, step, detail);
    } catch (const std::exception& e) {
      error = fmt::format("the end of step \"{}\" could not be recorded: {}", step, e.what());
    }
  }
  if (!error.empty())
    std::fprintf(stderr, "gairl study: participant a%d, step %s: %s\n", arrival, step.c_str(),
                 error.c_str());
  std::lock_guard lk(mu_);
  Live& l = *live_.at(arrival);
  l.status = "ended";
  l.end = !error.empty() ? error : result.is_null() ? "stopped" : "done";
  ended_.push_back(arrival);
  cv_.notify_all();
}

// Lets go of ended sessions (their streams end, threads joined, session and routes gone once
// no stream holds them) and starts the queue's next sessions in the freed places.
void StudySessions::reap_loop() {
  std::unique_lock lk(mu_);
  for (;;) {
    cv_.wait(lk, [this] { return stopping_ || !ended_.empty(); });
    if (stopping_) return;
    std::vector<std::unique_ptr<ServeRun>> runs;
    std::vector<std::shared_ptr<LiveRoutes>> routes;
    for (int a : std::exchange(ended_, {})) {
      Live& l = *live_.at(a);
      runs.push_back(std::move(l.run));
      routes.push_back(std::move(l.routes));
    }
    lk.unlock();
    for (const auto& r : routes) r->session.stop();
    runs.clear();  // joined (each has ended)
    routes.clear();
    lk.lock();
    cv_.notify_all();  // a join waiting for its previous session to go
    int running = 0;
    for (const auto& [arrival, l] : live_)
      running += l->mode == "session" && l->status == "running";
    while (!stopping_ && running < max_concurrent_ && !queue_.empty()) {
      Live& next = *live_.at(queue_.front());
      queue_.pop_front();
      try {
        start_locked(next);
        ++running;
      } catch (const std::exception& e) {
        next.status = "ended";
        next.end = e.what();
        std::fprintf(stderr, "gairl study: participant a%d, step %s: %s\n", next.arrival,
                     next.step.c_str(), e.what());
      }
    }
  }
}

nlohmann::json StudySessions::live_json_locked(const Live& l) const {
  nlohmann::json j = {
      {"step", l.step}, {"mode", l.mode}, {"status", l.status}, {"queued", queue_.size()}};
  if (l.status == "queued")
    for (size_t i = 0; i < queue_.size(); ++i)
      if (queue_[i] == l.arrival) j["position"] = i + 1;
  if (l.status == "ended") j["end"] = l.end;
  return j;
}

nlohmann::json StudySessions::live_json(const StudyParticipant& p) const {
  std::lock_guard lk(mu_);
  const auto it = live_.find(p.arrival);
  return it == live_.end() ? nlohmann::json() : live_json_locked(*it->second);
}

bool StudySessions::holds(const StudyParticipant& p, const std::string& step_id) const {
  std::lock_guard lk(mu_);
  const auto it = live_.find(p.arrival);
  return it != live_.end() && it->second->step == step_id && it->second->status != "ended";
}

HttpReply StudySessions::forward(const StudyParticipant& p, const HttpRequestView& r,
                                 std::string_view api_path) const {
  std::shared_ptr<LiveRoutes> routes;
  std::string token;
  bool session = false;
  {
    std::lock_guard lk(mu_);
    const auto it = live_.find(p.arrival);
    if (it != live_.end() && it->second->routes) {
      routes = it->second->routes;
      token = it->second->session_token;
      session = it->second->mode == "session";
    }
  }
  if (!routes)
    return http_error_reply(
        404, "no live session now (POST /api/live/join starts the one of your current step)");
  if (session && api_path == "/api/control" && r.method == "POST") {
    const nlohmann::json body = parse_json_body(r.body, "POST /api/live/control");
    if (body.is_object() && body.contains("minutes"))
      return http_error_reply(400,
                              "POST /api/live/control: 'minutes' is not taken; the study fixes "
                              "the session's length");
  }
  const std::string auth = "Bearer " + token;
  HttpRequestView v = r;
  v.target = api_path;
  v.authorization = auth;
  HttpReply reply = routes->api.handle(v);
  if (reply.events) reply.stream = std::shared_ptr<const HttpRoutes>(routes, &routes->api);
  return reply;
}

}  // namespace gairl
