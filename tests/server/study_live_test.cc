// The study's live steps (server/study_sessions.h) on the real server: each participant's own
// session behind their token only (every /api/live/ route), the max_concurrent queue, a short
// training session recorded as the step done with its folder and result, a practice round whose
// presses are acknowledged and train nothing, and a restart that keeps an interrupted session's
// presses.
// clang-format off
#include "gairl/core/paths.h"
#include "gairl/server/http_server.h"
#include "gairl/server/study_api.h"
#include "gairl/server/study_sessions.h"
#include <httplib.h>
// clang-format on
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <thread>

#include "../pipeline/tiny_run.h"
#include "gairl/core/json_file.h"
#include "study_fixture.h"

namespace gairl::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

const std::string kLiveAdmin = "admin-live-0123456789abcdef01234";

// A study of a practice round (optional), one short CartPole training session, completion.
std::string live_study_toml(int max_concurrent, bool practice, double practice_s, double minutes) {
  std::string set;
  for (const std::string& s : testing::tiny_run_settings()) set += "\"" + s + "\", ";
  std::string t =
      "name = \"live\"\nseed = 1\nmax_concurrent = " + std::to_string(max_concurrent) + "\n";
  if (practice)
    t += "[[steps]]\ntype = \"practice\"\nenv = \"CartPole-v1\"\nseconds = " +
         std::to_string(practice_s) + "\n";
  t += "[[steps]]\ntype = \"session\"\nid = \"train\"\nminutes = " + std::to_string(minutes) +
       "\nfps = 60\nset = [" + set + "]\n";
  t += "[[steps]]\ntype = \"completion\"\ncode = \"LIVE\"\n";
  return t;
}

class StudyLiveTest : public StudyDirTest {
 protected:
  void TearDown() override {
    stop();
    StudyDirTest::TearDown();
  }
  void start(const std::string& toml) {
    write("live.toml", toml);
    study_ = std::make_unique<StudyConfig>(load_study_config(dir_ / "live.toml"));
    restart();
  }
  // The server, store and sessions (again) on the same folder.
  void restart() {
    stop();
    store_ = std::make_unique<StudyStore>(*study_, out());
    HttpServerConfig hc;
    hc.port = 0;
    hc.token = kLiveAdmin;
    hc.web_dir = find_data("web/study.html").parent_path();
    hc.ping_s = 0.2;
    sessions_ = std::make_unique<StudySessions>(*store_, out(), hc);
    server_ = std::make_unique<HttpServer>(
        [this](const HttpServerConfig& c) {
          return std::make_unique<StudyApi>(*store_, c, sessions_.get());
        },
        hc);
    port_ = server_->start();
  }
  void stop() {
    if (server_) server_->stop();
    server_.reset();
    sessions_.reset();
    store_.reset();
  }
  fs::path out() const { return dir_ / "out"; }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(10, 0);
    return c;
  }
  static httplib::Headers bearer(const std::string& t) {
    return {{"Authorization", "Bearer " + t}};
  }
  httplib::Result post(const std::string& path, const nlohmann::json& body,
                       const std::string& token) const {
    return client().Post(path.c_str(), bearer(token), body.dump(), "application/json");
  }
  // GET `path`; the body as JSON ({"status": …} added), null when unreachable.
  nlohmann::json get(const std::string& path, const std::string& token) const {
    auto r = client().Get(path.c_str(), bearer(token));
    if (!r) return nullptr;
    nlohmann::json j = nlohmann::json::parse(r->body);
    j["http"] = r->status;
    return j;
  }
  std::string arrive(const std::string& id) const {
    auto r = client().Post(("/api/arrive?participant=" + id).c_str(), "{}", "application/json");
    EXPECT_TRUE(r && r->status == 200) << (r ? r->body : "no answer");
    return r ? nlohmann::json::parse(r->body)["token"].get<std::string>() : "";
  }
  nlohmann::json join(const std::string& step, const std::string& token) const {
    auto r = post("/api/live/join", {{"step", step}}, token);
    EXPECT_TRUE(r && r->status == 200) << (r ? r->body : "no answer");
    return r ? nlohmann::json::parse(r->body) : nlohmann::json();
  }
  // Waits (up to `seconds`) until `done` holds.
  static bool eventually(const std::function<bool()>& done, double seconds = 60) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
      if (done()) return true;
      std::this_thread::sleep_for(20ms);
    }
    return done();
  }
  // A press on the latest frame of `token`'s live session (after one was shown).
  httplib::Result press(const std::string& token, double value = 1) const {
    nlohmann::json st;
    eventually([&] {
      st = get("/api/live/state", token);
      return st.value("frames", 0) > 0;
    });
    return post("/api/live/feedback",
                {{"value", value}, {"step_id", st.value("frames", 1) - 1}, {"client_time", 1.0}},
                token);
  }
  // The presses in a web log (a deep_tamer press is one event per credited step).
  static size_t presses_in(const fs::path& log) {
    std::set<int64_t> presses;
    for (const nlohmann::json& e : load_json_lines(log).lines)
      if (e.contains("press") && e.contains("value")) presses.insert(e.at("press").get<int64_t>());
    return presses.size();
  }

  std::unique_ptr<StudyConfig> study_;
  std::unique_ptr<StudyStore> store_;
  std::unique_ptr<StudySessions> sessions_;
  std::unique_ptr<HttpServer> server_;
  int port_ = 0;
};

TEST_F(StudyLiveTest, TwoParticipantsLiveAtOnceAndNeitherTokenReachesTheOthersSession) {
  start(live_study_toml(2, true, 60, 1));
  const std::string ta = arrive("alice"), tb = arrive("bob");
  // No live session yet: every live route but join answers 404.
  for (const char* path : {"/api/live/state", "/api/live/events"})
    EXPECT_EQ(client().Get(path, bearer(ta))->status, 404) << path;
  EXPECT_EQ(post("/api/live/feedback", {{"value", 1}}, ta)->status, 404);
  EXPECT_TRUE(get("/api/me", ta)["live"].is_null());
  // Not alice's current step: 409.
  EXPECT_EQ(post("/api/live/join", {{"step", "train"}}, ta)->status, 409);
  nlohmann::json la = join("practice", ta), lb = join("practice", tb);
  // A practice session's keys and press counts appear in its state when its run begins, on the
  // session's own thread, a moment after the join (null before: failed twice in fresh-clone CI
  // runs, where the tests run two at a time).
  for (const std::string& t : {ta, tb})
    ASSERT_TRUE(eventually([&] { return !get("/api/live/state", t)["feedback"].is_null(); })) << t;
  EXPECT_EQ(la["status"], "running");
  EXPECT_EQ(la["mode"], "practice");
  EXPECT_EQ(join("practice", ta), la);  // idempotent
  EXPECT_EQ(get("/api/me", tb)["live"]["status"], "running");
  EXPECT_EQ(get("/api/live/state", ta)["keys"]["good"], 1);  // the practice shows the keys

  // Alice presses and pauses: her session only.
  auto r = press(ta, 1);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  r = post("/api/live/control", {{"action", "pause"}}, ta);
  ASSERT_EQ(r->status, 200) << r->body;
  const nlohmann::json sa = get("/api/live/state", ta), sb = get("/api/live/state", tb);
  EXPECT_EQ(sa["feedback"]["presses"], 1);
  EXPECT_EQ(sb["feedback"]["presses"], 0);
  EXPECT_TRUE(sa["paused"]);
  EXPECT_FALSE(sb["paused"]);
  EXPECT_EQ(presses_in(study_session_dir(out(), 0, "practice") / "presses.jsonl"), 1u);
  EXPECT_EQ(presses_in(study_session_dir(out(), 1, "practice") / "presses.jsonl"), 0u);
  // Bob's stream carries his session: no press of alice's in it, his own frames.
  std::string stream;
  client().Get(("/api/live/events?t=" + tb).c_str(), [&](const char* d, size_t n) {
    stream.append(d, n);
    return stream.find("event: frame") == std::string::npos;
  });
  EXPECT_NE(stream.find("event: state"), std::string::npos) << stream;
  EXPECT_EQ(stream.find("event: feedback"), std::string::npos) << stream;
  EXPECT_EQ(stream.find("\"paused\":true"), std::string::npos) << stream;
  // A token of nobody, or the admin's, reaches no live route.
  for (const std::string& t : {std::string("0123456789abcdef0123456789abcdef"), kLiveAdmin}) {
    for (const char* path : {"/api/live/state", "/api/live/events"})
      EXPECT_EQ(client().Get(path, bearer(t))->status, 401) << path;
    for (const char* path : {"/api/live/join", "/api/live/feedback", "/api/live/control"})
      EXPECT_EQ(post(path, {{"step", "practice"}, {"action", "resume"}}, t)->status, 401) << path;
  }
  EXPECT_TRUE(get("/api/live/state", ta)["paused"]);
  // The step is live: POST /api/done does not skip it.
  EXPECT_EQ(post("/api/done", {{"step", "practice"}}, ta)->status, 409);
}

TEST_F(StudyLiveTest, PracticeAcknowledgesPressesTrainsNothingAndEndsAfterItsSeconds) {
  start(live_study_toml(1, true, 1.5, 1));
  const std::string t = arrive("alice");
  join("practice", t);
  auto r = press(t, -1);
  ASSERT_EQ(r->status, 200) << r->body;
  const nlohmann::json ack = nlohmann::json::parse(r->body);
  EXPECT_TRUE(ack["ok"]);
  EXPECT_EQ(ack["press"], 0);
  EXPECT_EQ(ack["log"], "presses.jsonl");
  ASSERT_TRUE(eventually([&] { return get("/api/me", t)["position"] == 1; }, 30));
  const nlohmann::json me = get("/api/me", t);
  EXPECT_EQ(me["step"]["id"], "train");
  EXPECT_EQ(me["live"]["status"], "ended");
  EXPECT_EQ(me["live"]["end"], "done");
  // The folder holds the presses only: nothing was trained.
  const fs::path dir = study_session_dir(out(), 0, "practice");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path().filename().string());
  EXPECT_EQ(files, std::vector<std::string>{"presses.jsonl"});
  EXPECT_EQ(presses_in(dir / "presses.jsonl"), 1u);
  // Recorded: the step done with its folder and presses.
  const LoadedLines lines = load_json_lines(store_->path());
  ASSERT_GE(lines.lines.size(), 3u);
  const nlohmann::json& done = lines.lines.back();
  EXPECT_EQ(done["record"], "step");
  EXPECT_EQ(done["step"], "practice");
  EXPECT_EQ(done["detail"]["serve_dir"], "sessions/a0/practice");
  EXPECT_EQ(done["detail"]["presses"], 1);
  // Its session is gone: the live routes answer 404; the next live step joins at once.
  EXPECT_TRUE(eventually([&] { return get("/api/live/state", t)["http"] == 404; }, 10));
  EXPECT_EQ(join("train", t)["status"], "running");
  EXPECT_EQ(join("train", t)["mode"], "session");
}

TEST_F(StudyLiveTest, WithOneSessionAtATimeTheSecondWaitsAndStartsWhenTheFirstEnds) {
  start(live_study_toml(1, false, 0, 0.05));
  const std::string ta = arrive("alice"), tb = arrive("bob");
  EXPECT_EQ(join("train", ta)["status"], "running");
  const nlohmann::json lb = join("train", tb);
  EXPECT_EQ(lb["status"], "queued");
  EXPECT_EQ(lb["position"], 1);
  EXPECT_EQ(lb["queued"], 1);
  EXPECT_EQ(get("/api/me", tb)["live"]["position"], 1);
  EXPECT_EQ(get("/api/live/state", tb)["http"], 404);  // no session while queued
  ASSERT_TRUE(eventually([&] { return get("/api/live/state", ta)["status"] == "waiting"; }, 30));
  // The study fixes the length: the start control's minutes are refused.
  EXPECT_EQ(post("/api/live/control", {{"action", "start"}, {"minutes", 5}}, ta)->status, 400);
  auto r = post("/api/live/control", {{"action", "start"}}, ta);
  ASSERT_EQ(r->status, 200) << r->body;
  // Two presses while alice trains: the dashboard counts them as they are acknowledged.
  int acked = 0;
  for (int i = 0; i < 2; ++i) {
    auto p = press(ta, i ? -1 : 1);
    acked += p && p->status == 200;
  }
  const auto dash_row = [&](const std::string& who) {
    const nlohmann::json dash = get("/api/admin/dashboard", kLiveAdmin);
    for (const nlohmann::json& row : dash.value("participants", nlohmann::json::array()))
      if (row["participant"] == who) return row;
    return nlohmann::json();
  };
  EXPECT_EQ(dash_row("alice")["presses"], acked);
  EXPECT_EQ(dash_row("bob")["presses"], 0);
  EXPECT_TRUE(dash_row("bob")["return"].is_null());
  ASSERT_TRUE(eventually([&] { return get("/api/me", ta)["position"] == 1; }, 120))
      << get("/api/me", ta).dump();
  ASSERT_TRUE(eventually([&] { return get("/api/me", tb)["live"]["status"] == "running"; }, 30));
  EXPECT_EQ(sessions_->running(), 1);
  EXPECT_EQ(get("/api/me", ta)["step"]["type"], "completion");
  EXPECT_EQ(get("/api/me", ta)["live"]["end"], "done");
  // Alice's step done, with her session's folder and its summary.
  const LoadedLines lines = load_json_lines(store_->path());
  nlohmann::json done;
  for (const nlohmann::json& l : lines.lines)
    if (l.value("record", "") == "step" && l.value("participant", "") == "alice") done = l;
  ASSERT_FALSE(done.is_null());
  EXPECT_EQ(done["step"], "train");
  EXPECT_EQ(done["detail"]["serve_dir"], "sessions/a0/train");
  const nlohmann::json summary =
      read_json_file(study_session_dir(out(), 0, "train") / "run-0" / "summary.json");
  EXPECT_EQ(done["detail"]["result"], summary);
  // Her presses and H's agreement at the end are recorded; the dashboard keeps them and shows
  // the session's final evaluation as her return.
  EXPECT_EQ(done["detail"]["presses"], acked);
  EXPECT_TRUE(done["detail"].contains("h_agree"));
  EXPECT_EQ(store_->by_id("alice")->details.at("train"), done["detail"]);
  EXPECT_EQ(dash_row("alice")["presses"], acked);
  EXPECT_EQ(dash_row("alice")["return"], summary["agents"]["gairl"]["eval"]["mean"]);
  EXPECT_TRUE(fs::exists(study_session_dir(out(), 0, "train") / "run-0" / "feedback-web.jsonl"));
  EXPECT_TRUE(eventually([&] { return get("/api/live/state", ta)["http"] == 404; }, 10));
  EXPECT_EQ(get("/api/live/state", tb)["status"], "waiting");  // bob's own session now
}

// Killed mid-session: the restarted study runs the step again in a new folder (restart-1) and
// the interrupted run's acknowledged presses stay in its folder.
TEST_F(StudyLiveTest, ARestartRunsTheSessionAgainInANewFolderAndKeepsTheOldPresses) {
  start(live_study_toml(1, false, 0, 5));
  const std::string t = arrive("alice");
  join("train", t);
  ASSERT_TRUE(eventually([&] { return get("/api/live/state", t)["status"] == "waiting"; }, 30));
  ASSERT_EQ(post("/api/live/control", {{"action", "start"}}, t)->status, 200);
  auto r = press(t, 1);
  ASSERT_EQ(r->status, 200) << r->body;
  const fs::path old_log = study_session_dir(out(), 0, "train") / "run-0" / "feedback-web.jsonl";
  EXPECT_EQ(presses_in(old_log), 1u);
  restart();  // the store continues; the session did not end
  nlohmann::json me = get("/api/me", t);
  EXPECT_EQ(me["step"]["id"], "train");
  EXPECT_TRUE(me["live"].is_null());
  EXPECT_EQ(join("train", t)["status"], "running");
  const fs::path again = study_session_dir(out(), 0, "train") / "restart-1";
  ASSERT_TRUE(eventually([&] { return get("/api/live/state", t)["status"] == "waiting"; }, 30));
  EXPECT_TRUE(fs::is_directory(again));
  EXPECT_EQ(presses_in(old_log), 1u);  // nothing acknowledged was lost
  ASSERT_EQ(post("/api/live/control", {{"action", "start"}}, t)->status, 200);
  EXPECT_TRUE(eventually([&] { return fs::exists(again / "run-0" / "feedback-web.jsonl"); }, 30));
}

}  // namespace
}  // namespace gairl::test
