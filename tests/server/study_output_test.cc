// What a study produced (server/study_output.h, study_replay.h): a study folder made of store
// records written through StudyStore and a session folder of a real session-paced serve run with
// scripted presses exports to a Minari dataset holding exactly the acknowledged presses, which
// gairl's own reader loads; and replaying that session reproduces its run.
#include "gairl/server/study_output.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <tuple>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/feedback/feedback_log.h"
#include "gairl/imitation/dataset.h"
#include "gairl/server/live_display.h"
#include "gairl/server/shown_log.h"
#include "gairl/server/study_replay.h"
#include "gairl/server/study_report.h"
#include "recorded_session.h"
#include "study_fixture.h"

namespace gairl::test {
namespace {

namespace fs = std::filesystem;

// The saved GAIRL policy's weight files of a run folder: name → bytes.
std::map<std::string, std::string> study_test_policy_files(const fs::path& run) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(run / "policies" / "gairl"))
    if (e.path().extension() != ".json") {
      std::ifstream f(e.path(), std::ios::binary);
      out[e.path().filename().string()] = std::string(std::istreambuf_iterator<char>(f), {});
    }
  return out;
}

class StudyOutputTest : public StudyDirTest {
 protected:
  void SetUp() override {
    StudyDirTest::SetUp();
    study_ = load_study_config(study_file());
    store_ = std::make_unique<StudyStore>(study_, out());
    // alice did her first session (the recorded one); bob declined.
    store_->arrive("alice", "token-a");
    const StudyParticipant a = store_->consent("token-a", true);
    store_->step_done("token-a", "instructions");
    session_ = a.order.at(0);
    const RecordedSession& rec = shared_recorded_session();
    ASSERT_EQ(rec.failure, "");
    const fs::path to = study_session_dir(out(), a.arrival, session_);
    fs::create_directories(to);
    fs::copy(rec.dir, to, fs::copy_options::recursive);
    store_->step_done("token-a", session_,
                      {{"serve_dir", fs::relative(to, out()).string()},
                       {"result", read_json_file(to / "run-0" / "summary.json")}});
    store_->arrive("bob", "token-b");
    store_->consent("token-b", false);
  }
  fs::path out() const { return dir_ / "out"; }
  // The participant of `token` does the rest of their sessions (the recorded one each time) and
  // answers the questionnaire.
  void finish(const std::string& token, const nlohmann::json& answers) {
    for (;;) {
      const StudyParticipant p = *store_->find(token);
      const StudyStep& st = study_.steps.at(static_cast<size_t>(store_->steps(p).at(p.step)));
      if (st.type == "questionnaire") break;
      if (st.type == "session") {
        const fs::path to = study_session_dir(out(), p.arrival, st.id);
        if (!fs::exists(to)) {
          fs::create_directories(to);
          fs::copy(shared_recorded_session().dir, to, fs::copy_options::recursive);
        }
      }
      // A live session's end records H's agreement with the presses (study_sessions.cc).
      store_->step_done(token, st.id,
                        st.type == "session"
                            ? nlohmann::json{{"h_agree", {{"share", 0.75}, {"presses", 4}}}}
                            : nlohmann::json());
    }
    store_->answer(token, "tlx", answers);
  }
  StudyConfig study_;
  std::unique_ptr<StudyStore> store_;
  std::string session_;
};

TEST_F(StudyOutputTest, ExportHoldsExactlyTheAcknowledgedPressesAndGairlReadsIt) {
  const RecordedSession& rec = shared_recorded_session();
  EXPECT_EQ(study_session_dir(out(), 3, "first"), out() / "sessions" / "a3" / "first");
  const std::vector<StudySessionFound> found = study_sessions_found(*store_, out());
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].participant.id, "alice");
  EXPECT_EQ(found[0].step_id, session_);

  const fs::path ds = dir_ / "export";
  const StudyExportResult r = export_study(*store_, out(), ds);
  ASSERT_EQ(r.datasets.size(), 1u);
  EXPECT_EQ(r.datasets[0], ds / ("a0-" + session_));
  EXPECT_EQ(r.presses, 8);
  const Dataset d = read_dataset(r.datasets[0]);
  const LoadedShownLog shown = load_shown_log(rec.dir / "run-0" / kShownLogFile);
  EXPECT_EQ(d.episodes.size(), shown.episodes.size());
  EXPECT_EQ(r.steps, d.total_steps());
  EXPECT_EQ(d.info.env_id, "CartPole-v1");
  const nlohmann::json& g = d.info.gairl;
  EXPECT_EQ(g.at("participant"), "alice");
  EXPECT_EQ(g.at("participant_id_from"), "PID");
  EXPECT_EQ(g.at("condition"), store_->by_id("alice")->condition);
  EXPECT_EQ(g.at("study"), "unit");
  EXPECT_EQ(g.at("step"), session_);
  EXPECT_EQ(g.at("runs")[0].at("settings").at("env"), "CartPole-v1");
  EXPECT_EQ(g.at("runs")[0].at("live").at("credit"), "deep_tamer");
  const std::string text = g.dump();
  for (const char* personal : {"token", "arrived", "last_seen", "bob"})
    EXPECT_EQ(text.find(personal), std::string::npos) << personal;

  // Exactly the acknowledged presses, each credited step where the page's answer put it.
  std::set<int64_t> acked, exported;
  // (press, episode, step of the display) → weight: a press's window may span two episodes,
  // whose steps share numbers.
  std::map<std::tuple<int64_t, int64_t, int>, double> credit;
  for (const nlohmann::json& a : rec.acks) {
    acked.insert(a.at("press").get<int64_t>());
    for (const nlohmann::json& c : a.at("credited"))
      credit[{a.at("press").get<int64_t>(), c.at("episode").get<int64_t>(),
              c.at("step").get<int>()}] = c.at("weight").get<double>();
  }
  for (const nlohmann::json& p : g.at("presses")) {
    exported.insert(p.at("press").get<int64_t>());
    ASSERT_TRUE(p.at("episode").is_number()) << p.dump();
    const Episode& e = d.episodes.at(p.at("episode").get<size_t>());
    ASSERT_LT(p.at("step").get<int>(), e.steps());
    const ShownLogEpisode& se = shown.episodes.at(p.at("episode").get<size_t>());
    const ShownLogStep& st = se.steps.at(p.at("step").get<size_t>());
    EXPECT_EQ(p.at("frame").get<int64_t>(), st.frame);
    EXPECT_DOUBLE_EQ(p.at("weight").get<double>(),
                     credit.at({p.at("press").get<int64_t>(), se.episode, st.step}));
  }
  EXPECT_EQ(exported, acked);
  EXPECT_EQ(g.at("presses").size(), credit.size());

  // Never overwritten; a failing export leaves nothing under its name.
  EXPECT_THROW(export_study(*store_, out(), ds), ConfigError);
  EXPECT_TRUE(fs::exists(ds / "index.json"));
  const fs::path broken = study_session_dir(out(), 0, session_) / "run-0" / kShownLogFile;
  std::ofstream(broken, std::ios::app) << "{\"not\": \"an episode\"}\n{}\n";
  EXPECT_THROW(export_study(*store_, out(), dir_ / "export2"), IoError);
  EXPECT_FALSE(fs::exists(dir_ / "export2"));
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().filename().string().find("partial"), std::string::npos);
}

// A session step restarted after a kill (docs/study.md "Restart") holds the new run in
// restart-K/run-N: its runs are found after the step's own, and the study file defaults to the
// one the store's first line names.
TEST_F(StudyOutputTest, RestartedStepsRunsAreFoundAndTheStoreNamesTheStudyFile) {
  const fs::path step = study_session_dir(out(), 0, session_);
  fs::create_directories(step / "restart-1");
  fs::copy(step / "run-0", step / "restart-1" / "run-0", fs::copy_options::recursive);
  fs::create_directories(step / "restart-x" / "run-0");  // not a restart folder: ignored
  const std::vector<StudySessionFound> found = study_sessions_found(*store_, out());
  ASSERT_EQ(found.size(), 1u);
  ASSERT_EQ(found[0].runs.size(), 2u);
  EXPECT_EQ(found[0].runs[0], step / "run-0");
  EXPECT_EQ(found[0].runs[1], step / "restart-1" / "run-0");
  const StudyExportResult r = export_study(*store_, out(), dir_ / "export");
  EXPECT_EQ(r.presses, 16);  // the same 8 presses in each of the two runs

  EXPECT_EQ(load_study_of(out(), "").name, study_.name);  // the store's "file"
  fs::remove(study_file());
  try {
    (void)load_study_of(out(), "");
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("the store's study file"), std::string::npos) << e.what();
  }
}

TEST_F(StudyOutputTest, ReplayWithTheSessionsSettingsReproducesItsRunAndAnotherAlphaChangesIt) {
  const fs::path run = study_session_dir(out(), 0, session_) / "run-0";
  const nlohmann::json live = read_json_file(run / "summary.json");
  StudyReplayRequest q{"alice", session_, {}, dir_ / "replay-same", false};
  const StudyReplayResult same = replay_study_session(*store_, out(), q);
  EXPECT_EQ(same.session_run, run);
  const size_t events = load_feedback_log(run / "feedback.jsonl").events.size();
  EXPECT_GT(events, 8u);  // Deep TAMER spreads each press over several steps
  EXPECT_NE(same.coverage.find(fmt::format("{} of {} events delivered", events, events)),
            std::string::npos)
      << same.coverage;
  const nlohmann::json& s = same.run.summary;
  EXPECT_EQ(s.at("feedback").at("source"), "replay");
  EXPECT_EQ(s.at("feedback").at("events"), live.at("feedback").at("events"));
  EXPECT_EQ(s.at("feedback").at("labels"), live.at("feedback").at("labels"));
  EXPECT_EQ(s.at("feedback").at("unresolved"), 0);
  EXPECT_EQ(s.at("agents").at("gairl").at("eval"), live.at("agents").at("gairl").at("eval"));
  // H learnt the same from the same presses on the same pairs, bit for bit.
  EXPECT_EQ(read_json_file(same.run.run_dir / "stages" / "gairl.json").at("h_params"),
            read_json_file(run / "stages" / "gairl.json").at("h_params"));

  q.set = {"alpha=3"};
  q.out = dir_ / "replay-alpha";
  const StudyReplayResult other = replay_study_session(*store_, out(), q);
  EXPECT_EQ(other.run.summary.at("alpha"), 3.0);
  // Part 2's agent learnt from c_gail + 3·H: its weights differ (the tiny run's 3-episode
  // evaluation may not tell them apart), while the same settings' agent is the recorded one.
  EXPECT_NE(study_test_policy_files(other.run.run_dir), study_test_policy_files(run));
  EXPECT_EQ(study_test_policy_files(same.run.run_dir), study_test_policy_files(run));

  q.participant = "carol";
  EXPECT_THROW(replay_study_session(*store_, out(), q), ConfigError);
  q.participant = "alice";
  q.session = "nope";
  try {
    replay_study_session(*store_, out(), q);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("sessions found: " + session_), std::string::npos)
        << e.what();
  }
}

TEST_F(StudyOutputTest, ReportAggregatesEachConditionsSessionsPressesAndAnswers) {
  finish("token-a", {{"mental", 7}, {"keys", "goal/fail"}});
  store_->arrive("carol", "token-c");
  store_->consent("token-c", true);
  finish("token-c", {{"mental", 14}, {"keys", "good/bad"}, {"notes", "fine"}});
  store_->arrive("dave", "token-d");
  store_->consent("token-d", true);
  finish("token-d", {{"mental", 3}, {"keys", "goal/fail"}});

  const StudyReportFiles f = write_study_report(*store_, out(), dir_ / "report");
  const fs::path run = shared_recorded_session().dir / "run-0";
  const nlohmann::json live = read_json_file(run / "summary.json");
  const LoadedShownLog shown = load_shown_log(run / kShownLogFile);
  const double minutes =
      (shown.episodes.back().steps.back().t - shown.episodes.front().steps.front().t) / 60;
  std::map<std::string, int> per_condition;
  for (const StudyParticipant& p : store_->participants())
    if (!p.condition.empty()) ++per_condition[p.condition];
  const nlohmann::json& sessions = f.report.at("sessions");
  ASSERT_EQ(sessions.size(), 2 * per_condition.size());  // two session steps
  for (const nlohmann::json& g : sessions) {
    const int n = per_condition.at(g.at("condition").get<std::string>());
    EXPECT_EQ(g.at("participants").size(), static_cast<size_t>(n));
    EXPECT_EQ(g.at("final_return").at("n"), n);
    EXPECT_DOUBLE_EQ(g.at("final_return").at("mean").get<double>(),
                     live.at("agents").at("gairl").at("eval").at("mean").get<double>());
    if (n > 1) {
      EXPECT_EQ(g.at("final_return").at("ci95").get<double>(), 0.0);  // the same run
    }
    EXPECT_NEAR(g.at("presses_per_minute").at("mean").get<double>(), 8 / minutes, 1e-9);
    // Every session recorded it but alice's first (made before the record had it).
    const bool alices_first =
        g.at("condition") == store_->by_id("alice")->condition && g.at("step") == session_;
    EXPECT_EQ(g.at("h_agree").at("n"), n - (alices_first ? 1 : 0)) << g.dump();
    if (n > 1 || !alices_first) {
      EXPECT_DOUBLE_EQ(g.at("h_agree").at("mean").get<double>(), 0.75);
    }
    EXPECT_GT(g.at("curve_points").get<int>(), 1);
  }
  // Likert: mean and t CI of 7, 14, 3 (t(0.975, 2) = 4.3027, s = √31); choice: counts.
  const nlohmann::json& mental = f.report.at("questionnaires").at("tlx").at("mental");
  EXPECT_DOUBLE_EQ(mental.at("by_condition").at("all").at("mean").get<double>(), 8.0);
  EXPECT_NEAR(mental.at("by_condition").at("all").at("ci95").get<double>(),
              4.302653 * std::sqrt(31.0) / std::sqrt(3.0), 1e-4);
  EXPECT_EQ(f.report.at("questionnaires").at("tlx").at("keys").at("by_condition").at("all"),
            (nlohmann::json{{"goal/fail", 2}, {"good/bad", 1}}));
  EXPECT_EQ(f.report.at("questionnaires").at("tlx").at("notes").at("by_condition").at("all"),
            (nlohmann::json{{"answered", 1}}));
  EXPECT_TRUE(fs::exists(f.html));
  EXPECT_TRUE(fs::exists(f.figures / "index.html"));
  EXPECT_EQ(read_json_file(f.json), f.report);
  int curves = 0;
  for (const auto& e : fs::directory_iterator(f.figures))
    curves +=
        e.path().filename().string().rfind("curves-", 0) == 0 && e.path().extension() == ".svg";
  EXPECT_EQ(curves, static_cast<int>(sessions.size()));
}

}  // namespace
}  // namespace gairl::test
