// Press records and control records of a feedback log (feedback/feedback_record.h): a Deep TAMER
// press at 60 fps is one short line that loads back to the same events bit for bit; logs of
// version 1 (one event a line, tests/data/feedback/v1-web-log.jsonl) still load and replay, and a
// reopened one keeps its form; control records are skipped by every reader of events.
#include "gairl/feedback/feedback_record.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/core/rng.h"
#include "gairl/feedback/credit.h"
#include "gairl/feedback/feedback_log.h"
#include "gairl/feedback/feedback_replay.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

class FeedbackRecordTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("gairl-record-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::unique_ptr<FeedbackLog> new_log(const std::string& name) {
    FeedbackLogHeader h;
    h.run = "run-0";
    h.env = "CartPole-v1";
    h.scale = 2;
    return FeedbackLog::create(dir_ / name, h);
  }
  fs::path dir_;
};

std::string record_test_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

fs::path v1_log() { return fs::path(GAIRL_TEST_DATA_DIR) / "feedback" / "v1-web-log.jsonl"; }

// The events of one person press credited as the page does: frames at 60 fps with a few ms of
// jitter over 6 s (episode 0 until step 299, then episode 1), the press at 6 s.
std::vector<FeedbackEvent> press_at_60_fps(int64_t press) {
  Rng rng(5);
  std::vector<ShownTime> shown;
  for (int k = 0; k < 360; ++k)
    shown.push_back(
        {k < 300 ? StepId{0, 40 + k} : StepId{1, k - 300}, k / 60.0 + rng.uniform(-0.003, 0.003)});
  const CreditResult credit = assign_credit(shown, 6.0, CreditConfig{});
  std::vector<FeedbackEvent> events;
  for (const StepWeight& w : credit.weights) {
    FeedbackEvent e;
    e.run = "run-0";
    e.episode = w.id.episode;
    e.step = w.id.step;
    e.value = -1;
    e.source = FeedbackOrigin::kPerson;
    e.time_given = 6.0 + 1.0 / 3.0;
    e.time_received = 1.7645832e9 + 0.123;
    e.weight = w.weight;
    e.press = press;
    e.received_at = {1, 59};
    events.push_back(e);
  }
  return events;
}

TEST_F(FeedbackRecordTest, PressAtSixtyFpsIsOneShortLineThatLoadsBitForBit) {
  const std::vector<FeedbackEvent> events = press_at_60_fps(3);
  ASSERT_GT(events.size(), 220u);  // 3.8 s of 60 fps frames
  size_t v1_bytes = 0;             // what version 1 wrote: one line per credited step
  for (const FeedbackEvent& e : events) v1_bytes += to_json(e).dump().size() + 1;
  auto log = new_log("web.jsonl");
  const size_t header = fs::file_size(log->path());
  log->append(events);
  const std::string text = record_test_text(log->path());
  const size_t v2_bytes = text.size() - header;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2);  // header + one press record
  // Measured: 229 steps, 48,530 bytes in version 1, 5,038 in one record (weights at round-trip
  // precision, ~20 bytes each).
  EXPECT_LT(v2_bytes * 8, v1_bytes) << v2_bytes << " vs " << v1_bytes;
  std::printf(
      "one 60-fps Deep TAMER press: %zu credited steps, %zu bytes (one line per step: "
      "%zu bytes)\n",
      events.size(), v2_bytes, v1_bytes);
  const LoadedFeedbackLog loaded = load_feedback_log(log->path());
  EXPECT_EQ(loaded.header.version, 2);
  ASSERT_EQ(loaded.events.size(), events.size());
  for (size_t i = 0; i < events.size(); ++i) EXPECT_EQ(loaded.events[i], events[i]) << i;
  // The press crosses the episode boundary: two runs of consecutive steps.
  const nlohmann::json record = press_record_json(events);
  ASSERT_EQ(record["credit"].size(), 2u);
  EXPECT_EQ(record["credit"][1][0], 1);
  EXPECT_EQ(record["credit"][1][1], 0);
}

TEST_F(FeedbackRecordTest, BatchesGroupByPressAndKeepLoosePiecesAsEventLines) {
  std::vector<FeedbackEvent> batch = press_at_60_fps(0);
  const size_t first = batch.size();
  for (FeedbackEvent e : press_at_60_fps(1)) batch.push_back(e);
  FeedbackEvent loose = batch.front();
  loose.press = -1;
  loose.weight = 1;
  batch.push_back(loose);
  FeedbackEvent gap = batch.front();  // press 2: steps 5 and 9, not consecutive
  gap.press = 2;
  gap.step = 5;
  batch.push_back(gap);
  gap.step = 9;
  batch.push_back(gap);
  const std::string text = feedback_records_text(batch);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 4);
  auto log = new_log("run.jsonl");
  log->append(batch);
  EXPECT_EQ(log->events(), static_cast<int64_t>(batch.size()));
  const LoadedFeedbackLog loaded = load_feedback_log(log->path());
  ASSERT_EQ(loaded.events.size(), batch.size());
  for (size_t i = 0; i < batch.size(); ++i) EXPECT_EQ(loaded.events[i], batch[i]) << i;
  EXPECT_EQ(loaded.events[first].press, 1);
  EXPECT_EQ(press_record_json({gap, gap})["credit"].size(), 2u);  // same step twice: two runs
}

TEST_F(FeedbackRecordTest, VersionOneLogLoadsReplaysAndStaysVersionOne) {
  const LoadedFeedbackLog old = load_feedback_log(v1_log());
  EXPECT_EQ(old.header.version, 1);
  ASSERT_EQ(old.events.size(), 12u);
  EXPECT_EQ(old.events[0].step, 2);
  EXPECT_DOUBLE_EQ(old.events[0].weight, 0.5 / 3.8);
  EXPECT_EQ(old.events[10].episode, 1);
  EXPECT_EQ(old.events[11].weight, 1.0);
  FeedbackReplay replay = FeedbackReplay::from_log(v1_log(), "CartPole-v1");
  EXPECT_EQ(replay.total(), 12);
  // Reopened (a session resumed), it is appended to in version 1's form, control records left out.
  fs::copy_file(v1_log(), dir_ / "old.jsonl");
  auto log = FeedbackLog::reopen(dir_ / "old.jsonl");
  std::vector<FeedbackEvent> more = old.events;
  for (FeedbackEvent& e : more) e.press += 3;
  log->append(more);
  EXPECT_FALSE(log->append_control({{"control", "pause"}}));
  const std::string text = record_test_text(dir_ / "old.jsonl");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 25);
  EXPECT_EQ(text.find("\"credit\":["), std::string::npos);  // no press record
  EXPECT_EQ(load_feedback_log(dir_ / "old.jsonl").events.size(), 24u);
}

TEST_F(FeedbackRecordTest, ControlRecordsAreSkippedByReaders) {
  auto log = new_log("web.jsonl");
  const std::vector<FeedbackEvent> events = press_at_60_fps(0);
  log->append(events);
  EXPECT_TRUE(log->append_control({{"control", "speed"}, {"fps", 60}, {"from_fps", 15}}));
  EXPECT_THROW(log->append_control({{"fps", 60}}), InvalidState);
  EXPECT_THROW(log->append_control({{"control", ""}}), InvalidState);
  log->append(press_at_60_fps(1));
  EXPECT_EQ(log->events(), static_cast<int64_t>(2 * events.size()));
  const LoadedFeedbackLog loaded = load_feedback_log(log->path());
  EXPECT_EQ(loaded.events.size(), 2 * events.size());
  ASSERT_EQ(loaded.controls.size(), 1u);
  EXPECT_EQ(loaded.controls[0]["fps"], 60);
  FeedbackReplay replay = FeedbackReplay::from_log(log->path(), "CartPole-v1");
  EXPECT_EQ(replay.total(), static_cast<int64_t>(2 * events.size()));
}

TEST_F(FeedbackRecordTest, MalformedRecordsNameTheField) {
  const nlohmann::json good = press_record_json(press_at_60_fps(0));
  auto expect_error = [&](nlohmann::json j, const std::string& part) {
    std::vector<FeedbackEvent> out;
    try {
      feedback_line_events(j, "f.jsonl:2", out);
      ADD_FAILURE() << "accepted: " << j.dump().substr(0, 200);
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("f.jsonl:2: ", 0), 0u) << e.what();
    }
  };
  nlohmann::json j = good;
  j["credit"] = nlohmann::json::array();
  expect_error(j, "'credit'");
  j = good;
  j["credit"][0][2][3] = 0.0;
  expect_error(j, "credit[0] weight 3");
  j = good;
  j["credit"][1][1] = -1;
  expect_error(j, "credit[1] first step");
  j = good;
  j["credit"][0] = {0, 1};
  expect_error(j, "credit[0] must be");
  j = good;
  j["weight"] = 1.0;
  expect_error(j, "'weight'");
  j = good;
  j.erase("received_step");
  expect_error(j, "'received_step'");
  j = good;
  j["press"] = -1;
  expect_error(j, "'press'");
  j = good;
  j["value"] = "x";
  expect_error(j, "'value'");
  j = {{"control", 3}};
  expect_error(j, "'control'");
  std::vector<FeedbackEvent> out;
  feedback_line_events({{"control", "resume"}, {"t", 1.5}}, "f.jsonl:3", out);
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace gairl
