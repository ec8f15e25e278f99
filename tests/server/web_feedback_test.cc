// Tests for server/web_feedback.h: validation, credit assignment on the server clock, the durable
// web log and delivery to the run.
#include "gairl/server/web_feedback.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <limits>
#include <utility>
#include <vector>

#include "gairl/core/error.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

class WebFeedbackTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("gairl-webfb-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::unique_ptr<WebFeedbackSource> source(CreditMode mode) {
    FeedbackLogHeader h;
    h.run = "run-0";
    h.env = "CartPole-v1";
    h.scale = 2;
    CreditConfig c;
    c.mode = mode;
    return std::make_unique<WebFeedbackSource>("run-0", "CartPole-v1", c,
                                               FeedbackLog::create(log_path(), h));
  }
  fs::path log_path() const { return dir_ / "feedback-web.jsonl"; }

  // Frames 0…9 of episode 3 (steps 0…9), shown every 0.5 s from t = 0.5 s.
  static void show_ten(WebFeedbackSource& s) {
    for (int k = 0; k < 10; ++k) s.shown(k, StepId{3, k}, 0.5 * (k + 1));
  }
  fs::path dir_;
};

TEST_F(WebFeedbackTest, DeepTamerWeightsOnTheServerClock) {
  auto s = source(CreditMode::kDeepTamer);
  show_ten(*s);
  // The page pressed 0.0 s after frame 9 (shown at 5.0 s) appeared: the press is at 5.0 s, the
  // example of docs/feedback.md: steps shown at 1.0 … 4.0 get 0.5/3.8, the one at 4.5 gets
  // 0.3/3.8, the one at 0.5 (gone at 1.0) nothing.
  PressRequest r;
  r.value = -1;
  r.frame = 9;
  r.client_time = 100.0;
  r.client_shown_time = 100.0;
  const PressResult p = s->press(r, 6.0, 1.7e9);
  ASSERT_EQ(p.weights.size(), 8u);
  EXPECT_EQ(p.weights.front().id, (StepId{3, 1}));
  for (int i = 0; i < 7; ++i) EXPECT_NEAR(p.weights[i].weight, 0.5 / 3.8, 1e-12) << i;
  EXPECT_EQ(p.weights.back().id, (StepId{3, 8}));
  EXPECT_NEAR(p.weights.back().weight, 0.3 / 3.8, 1e-12);
  EXPECT_EQ(p.received_at, (StepId{3, 9}));

  // Durable at once: the log holds the eight pieces of press 0 before anything is taken.
  const LoadedFeedbackLog log = load_feedback_log(log_path());
  ASSERT_EQ(log.events.size(), 8u);
  double total = 0;
  for (const FeedbackEvent& e : log.events) {
    EXPECT_EQ(e.press, 0);
    EXPECT_EQ(e.value, -1.0);
    EXPECT_EQ(e.source, FeedbackOrigin::kPerson);
    EXPECT_EQ(e.time_given, 100.0);
    EXPECT_EQ(e.time_received, 1.7e9);
    total += e.weight;
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
}

TEST_F(WebFeedbackTest, PageDelayMovesThePress) {
  auto s = source(CreditMode::kDeepTamer);
  show_ten(*s);
  // Pressed 0.7 s after frame 4 (shown at 2.5 s) appeared: t = 3.2 s; the window [t-4, t-0.2]
  // covers what was on screen from 0.5 s to 3.0 s: frames 0…4 (frame 4 only until 3.0 s).
  PressRequest r;
  r.value = 1;
  r.frame = 4;
  r.client_time = 10.7;
  r.client_shown_time = 10.0;
  const PressResult p = s->press(r, 6.0, 0);
  // Frames 0…4 are each on screen for 0.5 s of the window (frame 5, shown at 3.0 s, only less
  // than 0.2 s before the press): 2.5 s of mass, normalised to 0.2 each.
  ASSERT_EQ(p.weights.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(p.weights[i].id, (StepId{3, i}));
    EXPECT_NEAR(p.weights[i].weight, 0.2, 1e-12);
  }
}

TEST_F(WebFeedbackTest, ShownModeCreditsTheReportedFrame) {
  auto s = source(CreditMode::kShown);
  show_ten(*s);
  PressRequest r;
  r.value = 2;  // +N of CartPole
  r.frame = 6;
  r.client_time = 1;
  const PressResult p = s->press(r, 6.0, 0);
  ASSERT_EQ(p.weights.size(), 1u);
  EXPECT_EQ(p.weights[0].id, (StepId{3, 6}));
  EXPECT_EQ(p.weights[0].weight, 1.0);
  EXPECT_EQ(s->stats().goal, 1);
  EXPECT_EQ(s->stats().presses, 1);
}

TEST_F(WebFeedbackTest, BadPressesChangeNothing) {
  auto s = source(CreditMode::kShown);
  PressRequest r;
  r.value = 1;
  r.frame = 0;
  r.client_time = 1;
  EXPECT_THROW(s->press(r, 1, 0), ConfigError);  // nothing shown yet
  show_ten(*s);
  for (double v : {0.0, 3.0, -3.0, 0.5, 6.0}) {
    r.value = v;
    EXPECT_THROW(s->press(r, 6, 0), ConfigError) << v;
  }
  r.value = 1;
  r.frame = 10;  // not shown yet
  EXPECT_THROW(s->press(r, 6, 0), ConfigError);
  r.frame = -1;
  EXPECT_THROW(s->press(r, 6, 0), ConfigError);
  r.frame = 3;
  r.client_time = std::numeric_limits<double>::infinity();
  EXPECT_THROW(s->press(r, 6, 0), ConfigError);
  EXPECT_EQ(load_feedback_log(log_path()).events.size(), 0u);
  EXPECT_EQ(s->stats().presses, 0);
  EXPECT_TRUE(s->take_feedback().empty());
}

TEST_F(WebFeedbackTest, RunTakesEventsAfterItsNextStep) {
  auto s = source(CreditMode::kShown);
  show_ten(*s);
  ShownStep st;
  st.run = "run-0";
  st.episode = 3;
  st.step = 9;
  s->observe(st);
  PressRequest r;
  r.value = -2;
  r.frame = 8;
  r.client_time = 4;
  s->press(r, 6, 0);
  r.value = 1;
  r.frame = 9;
  s->press(r, 6, 0);
  st.step = 10;
  s->observe(st);
  const std::vector<FeedbackEvent> got = s->take_feedback();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].value, -2.0);
  EXPECT_EQ(got[0].step_id(), (StepId{3, 8}));
  EXPECT_EQ(got[0].press, 0);
  EXPECT_EQ(got[1].press, 1);
  // Delivered after step 10 was observed: that is where a replay must hand them out.
  EXPECT_EQ(got[0].received_at, (StepId{3, 10}));
  EXPECT_TRUE(s->take_feedback().empty());
  EXPECT_EQ(s->stats().delivered, 2);
  EXPECT_EQ(s->stats().fail, 1);
  EXPECT_EQ(s->stats().good, 1);
}

TEST_F(WebFeedbackTest, FramesMustBeConsecutive) {
  auto s = source(CreditMode::kShown);
  s->shown(5, StepId{0, 0}, 0.1);
  EXPECT_THROW(s->shown(7, StepId{0, 1}, 0.2), InvalidState);
  EXPECT_EQ(s->frames_shown(), 6);
}

// A scripted extra source: +1 on every step it is shown, and -1 on step 2 named from step 4.
class ScriptedExtraSource : public FeedbackSource {
 public:
  void observe(const ShownStep& s) override {
    seen.push_back(s.id());
    FeedbackEvent e;
    e.episode = s.episode;
    e.step = s.step;
    e.value = 1;
    e.weight = weight;
    ready.push_back(e);
    if (s.step == 4) {
      e.step = 2;
      e.value = -1;
      ready.push_back(e);
    }
  }
  std::vector<FeedbackEvent> take_feedback() override { return std::exchange(ready, {}); }
  std::vector<StepId> seen;
  std::vector<FeedbackEvent> ready;
  double weight = 1.0;
};

TEST_F(WebFeedbackTest, AnExtraSourcesPressesAreMadeAsPagePressesWithItsTag) {
  auto s = source(CreditMode::kShown);
  auto extra = std::make_unique<ScriptedExtraSource>();
  ScriptedExtraSource* script = extra.get();
  s->set_extra_source(std::move(extra), "Scripted");
  for (int k = 0; k < 5; ++k) {
    ShownStep step;
    step.episode = 3;
    step.step = k;
    s->observe(step);
    EXPECT_EQ(s->last_observed_step().id(), (StepId{3, k}));
    s->shown(k, StepId{3, k}, 0.5 * (k + 1));
    const std::vector<PressResult> r = s->ask_extra_source(step, 0.5 * (k + 1), 1.7e9 + k);
    ASSERT_EQ(r.size(), k == 4 ? 2u : 1u);
    EXPECT_EQ(r[0].press, k);  // numbered with the page's presses
    ASSERT_EQ(r[0].weights.size(), 1u);
    EXPECT_EQ(r[0].weights[0].id, (StepId{3, k}));  // credit "shown": the step it named
  }
  EXPECT_EQ(script->seen.size(), 5u);
  const LoadedFeedbackLog log = load_feedback_log(log_path());
  ASSERT_EQ(log.events.size(), 6u);
  ASSERT_EQ(log.controls.size(), 6u);  // each press tagged by the control record before it
  for (size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(log.events[k].source, FeedbackOrigin::kSimulated);
    EXPECT_EQ(log.events[k].press, static_cast<int64_t>(k));
    EXPECT_EQ(log.controls[k], (nlohmann::json{{"control", "source"},
                                               {"press", k},
                                               {"tag", "Scripted"},
                                               {"source", "simulated"}}));
  }
  EXPECT_EQ(log.events.back().step_id(), (StepId{3, 2}));
  EXPECT_EQ(log.events.back().value, -1.0);
  EXPECT_EQ(log.events.back().time_given, 2.5);  // made when step 4 was shown
  const WebFeedbackStats st = s->stats();
  EXPECT_EQ(st.presses, 6);
  EXPECT_EQ(st.tagged, 6);
  EXPECT_EQ(s->take_feedback().size(), 6u);  // the run learns from them as from the page's

  // A weight of its own is refused (serve's credit shares presses out), naming the source.
  script->weight = 0.5;
  ShownStep next;
  next.episode = 3;
  next.step = 5;
  s->shown(5, StepId{3, 5}, 3.0);
  try {
    s->ask_extra_source(next, 3.0, 1.7e9);
    FAIL() << "a weighted press was taken";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("Scripted: a press to gairl.serve takes no weight"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace gairl
