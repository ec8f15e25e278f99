// The study's HTTP routes (server/study_api.h) on the real server: arrival, a participant's own
// state and actions behind their token (never another's), the admin dashboard and download, the
// shared bounds, and a restart on the same store.
// clang-format off
#include "gairl/core/paths.h"
#include "gairl/server/http_server.h"
#include "gairl/server/study_api.h"
#include <httplib.h>
// clang-format on
#include <gtest/gtest.h>

#include <memory>

#include "study_fixture.h"

namespace gairl::test {
namespace {

const std::string kAdmin = "admin-token-0123456789abcdef0123";

class StudyHttpTest : public StudyDirTest {
 protected:
  void SetUp() override {
    StudyDirTest::SetUp();
    study_ = load_study_config(study_file());
    start();
  }
  void TearDown() override {
    stop();
    StudyDirTest::TearDown();
  }
  void start() {
    store_ = std::make_unique<StudyStore>(study_, dir_ / "out");
    HttpServerConfig hc;
    hc.port = 0;
    hc.token = kAdmin;
    hc.web_dir = find_data("web/study.html").parent_path();
    hc.max_body = 4096;
    server_ = std::make_unique<HttpServer>(
        [this](const HttpServerConfig& c) { return std::make_unique<StudyApi>(*store_, c); }, hc);
    port_ = server_->start();
  }
  void stop() {
    if (server_) server_->stop();
    server_.reset();
    store_.reset();
  }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(5, 0);
    return c;
  }
  static httplib::Headers bearer(const std::string& t) {
    return {{"Authorization", "Bearer " + t}};
  }
  httplib::Result post(const std::string& path, const nlohmann::json& body,
                       const std::string& token) const {
    return client().Post(path.c_str(), token.empty() ? httplib::Headers{} : bearer(token),
                         body.dump(), "application/json");
  }
  nlohmann::json get_json(const std::string& path, const std::string& token,
                          int status = 200) const {
    auto r = client().Get(path.c_str(), bearer(token));
    EXPECT_TRUE(r);
    if (!r) return {};
    EXPECT_EQ(r->status, status) << path << ": " << r->body;
    return nlohmann::json::parse(r->body);
  }
  // Arrives with the study's parameter PID=`id` ("" none); returns the reply's body.
  nlohmann::json arrive(const std::string& id, int status = 200) const {
    auto r =
        post(id.empty() ? "/api/arrive" : "/api/arrive?PID=" + id, nlohmann::json::object(), "");
    EXPECT_TRUE(r);
    if (!r) return {};
    EXPECT_EQ(r->status, status) << r->body;
    return nlohmann::json::parse(r->body);
  }

  StudyConfig study_;
  std::unique_ptr<StudyStore> store_;
  std::unique_ptr<HttpServer> server_;
  int port_ = 0;
};

TEST_F(StudyHttpTest, ThePageIsServedAndAnArrivalGetsAToken) {
  auto page = client().Get("/?PID=x");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("study.js"), std::string::npos);
  EXPECT_EQ(client().Get("/study.js")->status, 200);
  EXPECT_EQ(client().Get("/app.js")->status, 404);  // only the study page's files
  const nlohmann::json a = arrive("alice");
  EXPECT_EQ(a["participant"], "alice");
  EXPECT_EQ(a["token"].get<std::string>().size(), 32u);
  EXPECT_EQ(a["step"]["type"], "consent");
  EXPECT_EQ(a["step"]["text"], "Do you agree?\n");
  EXPECT_EQ(a["position"], 0);
  EXPECT_EQ(a["steps"], 6);
  EXPECT_FALSE(a.contains("condition"));  // participants are blind to it
  const nlohmann::json g = arrive("");
  EXPECT_EQ(g["participant"].get<std::string>().rfind("p-2-", 0), 0u) << g;
  // The same id again: refused (the first arrival's address holds its token).
  EXPECT_NE(arrive("alice", 409)["error"].get<std::string>().find("arrived already"),
            std::string::npos);
  EXPECT_NE(arrive("a%20b", 400)["error"].get<std::string>().find("PID must be"),
            std::string::npos);
}

TEST_F(StudyHttpTest, AParticipantsTokenReachesOnlyTheirOwnStateOnEveryRoute) {
  const std::string ta = arrive("alice")["token"], tb = arrive("bob")["token"];
  EXPECT_EQ(get_json("/api/me", ta)["participant"], "alice");
  EXPECT_EQ(get_json("/api/me", tb)["participant"], "bob");
  EXPECT_EQ(get_json("/api/me?t=" + tb, "")["participant"], "bob");  // the page's t= works too
  // Bob's actions change bob only.
  auto r = post("/api/consent", {{"agree", true}}, tb);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(nlohmann::json::parse(r->body)["participant"], "bob");
  EXPECT_EQ(get_json("/api/me", ta)["position"], 0);
  EXPECT_EQ(get_json("/api/me", tb)["position"], 1);
  r = post("/api/done", {{"step", "instructions"}}, tb);
  EXPECT_EQ(r->status, 200) << r->body;
  // Alice cannot do bob's step: every route acts on the token's participant, who is elsewhere.
  r = post("/api/done", {{"step", "instructions"}}, ta);
  EXPECT_EQ(r->status, 409) << r->body;
  EXPECT_EQ(get_json("/api/me", ta)["position"], 0);
  // No token, an unknown one, or the admin's: no participant route answers.
  for (const std::string& t :
       {std::string(), std::string("0123456789abcdef0123456789abcdef"), kAdmin}) {
    EXPECT_EQ(client().Get("/api/me", t.empty() ? httplib::Headers{} : bearer(t))->status, 401)
        << t;
    for (const char* path : {"/api/consent", "/api/done", "/api/answers"}) {
      r = post(path,
               {{"agree", true}, {"step", "instructions"}, {"answers", nlohmann::json::object()}},
               t);
      EXPECT_EQ(r->status, 401) << path << " " << t << ": " << r->body;
    }
  }
  // A participant's token opens no admin route.
  for (const char* path : {"/api/admin/dashboard", "/api/admin/download"}) {
    EXPECT_EQ(client().Get(path, bearer(ta))->status, 401) << path;
    EXPECT_EQ(client().Get(path)->status, 401) << path;
  }
  EXPECT_EQ(get_json("/api/me", ta)["position"], 0);
  EXPECT_EQ(get_json("/api/me", tb)["position"], 2);
}

TEST_F(StudyHttpTest, AParticipantWalksToTheCompletionCodeAndTheDashboardShowsIt) {
  const std::string t = arrive("alice")["token"];
  ASSERT_EQ(post("/api/consent", {{"agree", true}}, t)->status, 200);
  ASSERT_EQ(post("/api/done", {{"step", "instructions"}}, t)->status, 200);
  nlohmann::json me = get_json("/api/me", t);
  ASSERT_EQ(me["step"]["type"], "session");
  ASSERT_EQ(post("/api/done", {{"step", me["step"]["id"]}}, t)->status, 200);
  me = get_json("/api/me", t);
  ASSERT_EQ(post("/api/done", {{"step", me["step"]["id"]}}, t)->status, 200);
  me = get_json("/api/me", t);
  ASSERT_EQ(me["step"]["id"], "tlx");
  EXPECT_EQ(me["step"]["items"].size(), 3u);
  auto r = post("/api/answers", {{"step", "tlx"}, {"answers", {{"mental", 40}}}}, t);
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(r->body.find("item 'mental' must be an integer in [1, 21]"), std::string::npos)
      << r->body;
  r = post("/api/answers", {{"step", "tlx"}, {"answers", {{"mental", 4}, {"keys", "good/bad"}}}},
           t);
  ASSERT_EQ(r->status, 200) << r->body;
  me = nlohmann::json::parse(r->body);
  EXPECT_EQ(me["step"]["type"], "completion");
  EXPECT_EQ(me["step"]["code"], "DONE-42");
  EXPECT_TRUE(me["completed"]);
  const std::string tb = arrive("bob")["token"];
  ASSERT_EQ(post("/api/consent", {{"agree", false}}, tb)->status, 200);
  EXPECT_TRUE(get_json("/api/me", tb)["declined"]);
  EXPECT_FALSE(get_json("/api/me", tb).contains("step"));
  arrive("carol");

  const nlohmann::json d = get_json("/api/admin/dashboard", kAdmin);
  EXPECT_EQ(d["arrivals"], 3);
  EXPECT_EQ(d["declined"], 1);
  ASSERT_EQ(d["participants"].size(), 3u);
  EXPECT_EQ(d["participants"][0]["participant"], "alice");
  EXPECT_EQ(d["participants"][0]["step"], "completion");
  EXPECT_TRUE(d["participants"][0]["completed"]);
  EXPECT_EQ(d["participants"][1]["consent"], "declined");
  EXPECT_EQ(d["participants"][2]["step"], "consent");
  const std::string cond = d["participants"][0]["condition"];
  EXPECT_EQ(d["conditions"][cond]["assigned"], 1);
  EXPECT_EQ(d["conditions"][cond]["completed"], 1);
  const nlohmann::json dl = get_json("/api/admin/download?t=" + kAdmin, "");
  EXPECT_EQ(dl["study"], "unit");
  EXPECT_EQ(dl["steps"].size(), 6u);
  // The header, alice's arrival, consent, 3 steps done and answers, bob's arrival and decline,
  // carol's arrival.
  ASSERT_EQ(dl["records"].size(), 10u);
  EXPECT_EQ(dl["records"][6]["record"], "answers");
  EXPECT_EQ(dl["records"][6]["answers"], (nlohmann::json{{"mental", 4}, {"keys", "good/bad"}}));
  EXPECT_EQ(dl.dump().find(t), std::string::npos);  // tokens are not in the store, only hashes
}

TEST_F(StudyHttpTest, BadRequestsAreRefusedWithTheSharedBounds) {
  const std::string t = arrive("alice")["token"];
  auto r = client().Post("/api/consent", bearer(t), "{\"agree\": true}", "text/plain");
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(r->body.find("Content-Type must be application/json"), std::string::npos);
  r = post("/api/consent", {{"agree", "yes"}}, t);
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(r->body.find("field 'agree' must be true or false"), std::string::npos) << r->body;
  r = client().Post("/api/consent", bearer(t), "{\"agree\": tru", "application/json");
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(client().Get("/api/consent", bearer(t))->status, 405);
  EXPECT_EQ(client().Get("/api/nothing", bearer(t))->status, 404);
  // A body over max_body is answered 413 before it is read (the transport's bound).
  r = post("/api/answers", {{"step", "x"}, {"answers", {{"notes", std::string(5000, 'x')}}}}, t);
  EXPECT_EQ(r->status, 413);
  // A POST from another site's page.
  httplib::Headers h = bearer(t);
  h.emplace("Origin", "http://evil.example");
  r = client().Post("/api/consent", h, "{\"agree\": true}", "application/json");
  EXPECT_EQ(r->status, 403);
  EXPECT_EQ(get_json("/api/me", t)["position"], 0);  // nothing of the refused requests happened
}

TEST_F(StudyHttpTest, ARestartedServerOnTheSameStoreContinuesEveryParticipant) {
  const std::string ta = arrive("alice")["token"], tb = arrive("bob")["token"];
  ASSERT_EQ(post("/api/consent", {{"agree", true}}, ta)->status, 200);
  ASSERT_EQ(post("/api/done", {{"step", "instructions"}}, ta)->status, 200);
  const nlohmann::json before = get_json("/api/me", ta);
  stop();
  start();
  EXPECT_EQ(get_json("/api/me", ta), before);
  EXPECT_EQ(get_json("/api/me", tb)["position"], 0);
  EXPECT_EQ(arrive("alice", 409)["status"], 409);
  EXPECT_EQ(arrive("carol")["participant"], "carol");
  EXPECT_EQ(get_json("/api/admin/dashboard", kAdmin)["arrivals"], 3);
}

}  // namespace
}  // namespace gairl::test
