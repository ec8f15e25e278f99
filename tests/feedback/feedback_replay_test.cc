// Replaying a feedback log: the header's environment must be the run's, the events must be in the
// order a writer appends them and never repeat a line; the coverage account; and a log that a run
// computed again gives once more (FeedbackLog::expect_again) keeps its lines.
#include "gairl/feedback/feedback_replay.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "gairl/core/error.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

class ReplayLogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("gairl-replay-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // A CartPole log of `events`, written as the pipeline writes one.
  fs::path write_log(const std::vector<FeedbackEvent>& events,
                     const std::string& env = "CartPole-v1") {
    const fs::path p = dir_ / "feedback.jsonl";
    fs::remove(p);
    FeedbackLogHeader h;
    h.run = "run-a";
    h.env = env;
    h.scale = feedback_scale(env);
    auto log = FeedbackLog::create(p, h);
    log->append(events);
    return p;
  }
  fs::path dir_;
};

// Press i, received at episode 0 step 10 i, credited to the step before.
FeedbackEvent replay_test_event(int i) {
  FeedbackEvent e;
  e.run = "run-a";
  e.episode = 0;
  e.step = 10 * i + 9;
  e.value = i % 2 ? 1 : -1;
  e.press = i;
  e.received_at = {0, 10 * i + 10};
  return e;
}

std::vector<FeedbackEvent> replay_test_events(int n) {
  std::vector<FeedbackEvent> v;
  for (int i = 0; i < n; ++i) v.push_back(replay_test_event(i));
  return v;
}

template <class E>
std::string replay_error_of(const fs::path& p, const std::string& env) {
  try {
    FeedbackReplay::from_log(p, env);
  } catch (const E& e) {
    return e.what();
  }
  return "(no error)";
}

TEST_F(ReplayLogTest, AnotherEnvironmentsLogIsRefusedNamingBoth) {
  const fs::path p = write_log(replay_test_events(3), "MountainCar-v0");
  EXPECT_EQ(replay_error_of<ConfigError>(p, "CartPole-v1"),
            p.string() +
                ": the log was recorded on MountainCar-v0 (its header's env), but this run is on "
                "CartPole-v1; replay a log of the same environment");
  EXPECT_EQ(FeedbackReplay::from_log(p, "MountainCar-v0").total(), 3);
}

TEST_F(ReplayLogTest, ReversedOrDuplicatedLinesAreRefusedNamingTheLine) {
  std::vector<FeedbackEvent> ev = replay_test_events(4);
  std::swap(ev[1], ev[2]);  // lines 3 and 4 (the header is line 1)
  fs::path p = write_log(ev);
  EXPECT_EQ(replay_error_of<IoError>(p, "CartPole-v1"),
            p.string() +
                ":4: received at episode 0 step 20, before line 3 (episode 0 step 30): a feedback "
                "log's events must be in the order they arrived (received step non-decreasing)");
  ev = replay_test_events(3);
  FeedbackEvent repeated = ev[1];
  repeated.received_at = ev[2].received_at;
  ev.push_back(repeated);  // line 5 repeats line 3's press and step
  p = write_log(ev);
  EXPECT_EQ(replay_error_of<IoError>(p, "CartPole-v1"),
            p.string() +
                ":5: repeats line 3 (press 1 on episode 0 step 19): a duplicated line would be "
                "learnt from twice");
  ev = replay_test_events(4);
  const FeedbackEvent twice = ev[1];
  ev.insert(ev.begin() + 2, twice);  // press 1's record credits step 19 twice
  p = write_log(ev);
  EXPECT_EQ(
      replay_error_of<IoError>(p, "CartPole-v1"),
      p.string() + ":3: credits press 1 to episode 0 step 19 twice: it would be learnt from twice");
  // One press credited to several steps (deep_tamer) at one received step is not a repeat.
  ev = replay_test_events(2);
  FeedbackEvent split = ev[1];
  split.step -= 1;
  split.weight = 0.5;
  ev[1].weight = 0.5;
  ev.push_back(split);
  p = write_log(ev);
  EXPECT_EQ(FeedbackReplay::from_log(p, "CartPole-v1").total(), 3);
}

TEST(ReplayCoverage, NoneDeliveredFailsSomeWarnsAllIsQuiet) {
  bool partial = true;
  EXPECT_EQ(replay_coverage("a.jsonl", 188, 188, &partial), "a.jsonl: 188 of 188 events delivered");
  EXPECT_FALSE(partial);
  const std::string some = replay_coverage("a.jsonl", 100, 188, &partial);
  EXPECT_TRUE(partial);
  EXPECT_EQ(some.rfind("a.jsonl: 100 of 188 events delivered; the other 88 arrived at steps", 0),
            0u)
      << some;
  try {
    replay_coverage("a.jsonl", 0, 188, &partial);
    ADD_FAILURE() << "0 of 188 passed";
  } catch (const InvalidState& e) {
    EXPECT_NE(std::string(e.what()).find("a.jsonl: 0 of 188 events delivered"), std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(replay_coverage("empty.jsonl", 0, 0, &partial));  // nothing to deliver
}

ShownStep replay_test_shown(int episode, int step) {
  ShownStep s;
  s.run = "run-b";
  s.episode = episode;
  s.step = step;
  return s;
}

// A run that passes every step its log's events arrived at without showing one fails at that
// step, naming the log, not after its training; one that reached some of them goes on.
TEST_F(ReplayLogTest, ARunThatCanDeliverNothingFailsAsSoonAsThatIsCertain) {
  const fs::path p = write_log(replay_test_events(3));  // arrive at episode 0 steps 10, 20, 30
  FeedbackReplay missed = FeedbackReplay::from_log(p, "CartPole-v1");
  missed.observe(replay_test_shown(0, 5));  // before the first arrival: nothing is decided yet
  try {
    missed.observe(replay_test_shown(1, 0));  // the recorded run's episode 0 had 30+ steps
    ADD_FAILURE() << "passing every arrival step did not fail";
  } catch (const InvalidState& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(p.string() + ": none of its 3 events can be delivered"), std::string::npos)
        << m;
    EXPECT_NE(m.find("reached episode 1 step 0"), std::string::npos) << m;
    EXPECT_NE(m.find("the last at episode 0 step 30"), std::string::npos) << m;
  }
  FeedbackReplay some = FeedbackReplay::from_log(p, "CartPole-v1");
  some.observe(replay_test_shown(0, 10));
  EXPECT_NO_THROW(some.observe(replay_test_shown(1, 0)));  // 1 reached, 2 passed: a partial replay
  EXPECT_EQ(some.take_feedback().size(), 1u);
  EXPECT_EQ(some.remaining(), 2);
}

TEST_F(ReplayLogTest, EventsGivenAgainAreCheckedNotWrittenTwice) {
  const fs::path p = write_log(replay_test_events(3));
  std::ifstream in(p, std::ios::binary);
  const std::string before(std::istreambuf_iterator<char>(in), {});
  LoadedFeedbackLog was;
  auto log = FeedbackLog::reopen(p, &was);
  log->expect_again(was.events);
  log->append(std::vector<FeedbackEvent>{replay_test_event(0), replay_test_event(1)});
  log->append(std::vector<FeedbackEvent>{replay_test_event(2), replay_test_event(3)});
  const LoadedFeedbackLog after = load_feedback_log(p);
  ASSERT_EQ(after.events.size(), 4u);  // the three once, then the new one
  EXPECT_EQ(after.events[3], replay_test_event(3));
  EXPECT_EQ(log->events(), 4);
  std::ifstream again(p, std::ios::binary);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(again), {}).substr(0, before.size()),
            before);
  // A run that gives another event than the log's is stopped at that line.
  auto other = FeedbackLog::reopen(p, &was);
  other->expect_again(was.events);
  FeedbackEvent changed = replay_test_event(0);
  changed.value = 1;
  try {
    other->append(changed);
    ADD_FAILURE() << "a different event passed";
  } catch (const InvalidState& e) {
    EXPECT_EQ(
        std::string(e.what()).rfind(p.string() + ": event 1 of the log: the run computed again", 0),
        0u)
        << e.what();
  }
  EXPECT_EQ(load_feedback_log(p).events.size(), 4u);
}

}  // namespace
}  // namespace gairl
