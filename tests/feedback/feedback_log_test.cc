#include "gairl/feedback/feedback_log.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "gairl/core/error.h"
#include "gairl/feedback/feedback_replay.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

// A fresh folder per test, removed afterwards.
class FeedbackLogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("gairl-feedback-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

FeedbackLogHeader header() {
  FeedbackLogHeader h;
  h.run = "run-7";
  h.env = "CartPole-v1";
  h.scale = feedback_scale(h.env);
  h.meta = {{"seed", 7}};
  return h;
}

// Event i of a deterministic stream: values cycle through +2, +1, -1, -2.
FeedbackEvent event(int i) {
  static const double kValues[] = {2, 1, -1, -2};
  FeedbackEvent e;
  e.run = "run-7";
  e.episode = i / 100;
  e.step = i % 100;
  e.value = kValues[i % 4];
  e.source = i % 3 == 0 ? FeedbackOrigin::kPerson : FeedbackOrigin::kSimulated;
  e.time_given = 0.1 * i + 1.0 / 3.0;
  e.time_received = 0.1 * i + 0.5;
  e.press = i;
  e.received_at = {e.episode, e.step};
  return e;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void write_text(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << s;
}

TEST_F(FeedbackLogTest, AppendThenLoadGivesTheSameEvents) {
  fs::path p = dir_ / "sub" / "feedback.jsonl";
  auto log = FeedbackLog::create(p, header());
  for (int i = 0; i < 10; ++i) log->append(event(i));
  log->append(std::vector<FeedbackEvent>{event(10), event(11)});
  EXPECT_EQ(log->events(), 12);
  LoadedFeedbackLog loaded = load_feedback_log(p);
  EXPECT_FALSE(loaded.torn_tail);
  EXPECT_TRUE(loaded.warning.empty());
  EXPECT_EQ(loaded.header.run, "run-7");
  EXPECT_EQ(loaded.header.env, "CartPole-v1");
  EXPECT_EQ(loaded.header.scale, 2);
  EXPECT_EQ(loaded.header.meta["seed"], 7);
  EXPECT_FALSE(loaded.header.created.empty());
  ASSERT_EQ(loaded.events.size(), 12u);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(loaded.events[i], event(i)) << i;
  EXPECT_EQ(loaded.good_bytes, static_cast<int64_t>(fs::file_size(p)));
  // One event per line, header first: 13 newline-terminated lines.
  std::string text = read_text(p);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 13);
  EXPECT_NE(text.find("\"format\":\"gairl-feedback-log\""), std::string::npos);
}

TEST_F(FeedbackLogTest, NeverOverwritesAndRejectsBadEvents) {
  fs::path p = dir_ / "f.jsonl";
  auto log = FeedbackLog::create(p, header());
  EXPECT_THROW(FeedbackLog::create(p, header()), IoError);
  FeedbackEvent bad = event(0);
  bad.value = 3;  // CartPole's N is 2
  EXPECT_THROW(log->append(bad), ConfigError);
  bad = event(0);
  bad.weight = 0;
  EXPECT_THROW(log->append(bad), ConfigError);
  bad = event(0);
  bad.time_given = INFINITY;
  EXPECT_THROW(log->append(bad), ConfigError);
  // A rejected batch writes nothing, not even its valid events.
  bad = event(1);
  bad.value = 0.5;
  EXPECT_THROW(log->append(std::vector<FeedbackEvent>{event(0), bad}), ConfigError);
  EXPECT_EQ(load_feedback_log(p).events.size(), 0u);
  FeedbackLogHeader h = header();
  h.scale = 0;
  EXPECT_THROW(FeedbackLog::create(dir_ / "g.jsonl", h), ConfigError);
  // No temporary file is left behind.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) files += entry.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST_F(FeedbackLogTest, TornLastLineIsReportedNotFatal) {
  fs::path p = dir_ / "f.jsonl";
  {
    auto log = FeedbackLog::create(p, header());
    for (int i = 0; i < 5; ++i) log->append(event(i));
  }
  std::string good = read_text(p);
  std::string line = to_json(event(5)).dump();
  // Half a line without its newline: what a writer killed inside write() leaves.
  write_text(p, good + line.substr(0, line.size() / 2));
  LoadedFeedbackLog l = load_feedback_log(p);
  EXPECT_TRUE(l.torn_tail);
  EXPECT_EQ(l.events.size(), 5u);
  EXPECT_EQ(l.good_bytes, static_cast<int64_t>(good.size()));
  EXPECT_NE(l.warning.find(p.string() + ":7"), std::string::npos) << l.warning;
  EXPECT_NE(l.warning.find("no trailing newline"), std::string::npos) << l.warning;
  // A complete JSON object without its newline was not acknowledged either.
  write_text(p, good + line);
  l = load_feedback_log(p);
  EXPECT_TRUE(l.torn_tail);
  EXPECT_EQ(l.events.size(), 5u);
  // Zero bytes with a newline (a file system's leftover after a power cut): not JSON, last line.
  write_text(p, good + std::string(12, '\0') + "\n");
  l = load_feedback_log(p);
  EXPECT_TRUE(l.torn_tail);
  EXPECT_NE(l.warning.find("not valid JSON"), std::string::npos) << l.warning;
  EXPECT_EQ(l.events.size(), 5u);
}

TEST_F(FeedbackLogTest, CorruptMiddleLineIsAnIoErrorWithFileAndLine) {
  fs::path p = dir_ / "f.jsonl";
  {
    auto log = FeedbackLog::create(p, header());
    for (int i = 0; i < 5; ++i) log->append(event(i));
  }
  std::string text = read_text(p);
  // Break the 3rd line (2nd event) by cutting its closing brace.
  size_t first = text.find('\n'), second = text.find('\n', first + 1),
         third = text.find('\n', second + 1);
  std::string broken = text.substr(0, third - 1) + text.substr(third);
  write_text(p, broken);
  try {
    load_feedback_log(p);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string() + ":3"), std::string::npos) << e.what();
  }
  // A valid JSON line that is not an event, in the middle: also an error naming the line.
  write_text(p, text.substr(0, third + 1) + "{\"hello\": 1}\n" + text.substr(third + 1));
  try {
    load_feedback_log(p);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string() + ":4"), std::string::npos) << e.what();
  }
  // An out-of-scale value on disk.
  std::string bad = text;
  size_t at = bad.find("\"value\":2.0");
  ASSERT_NE(at, std::string::npos);
  bad.replace(at, 11, "\"value\":4.0");
  write_text(p, bad);
  EXPECT_THROW(load_feedback_log(p), IoError);
  // Not a log at all, or an empty file, or a newer version.
  write_text(p, "{\"run\": 1}\n");
  EXPECT_THROW(load_feedback_log(p), IoError);
  write_text(p, "");
  EXPECT_THROW(load_feedback_log(p), IoError);
  nlohmann::json h = to_json(header());
  h["version"] = 99;
  write_text(p, h.dump() + "\n");
  try {
    load_feedback_log(p);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("version 99"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_feedback_log(dir_ / "missing.jsonl"), IoError);
}

TEST_F(FeedbackLogTest, ReopenCutsTheTornTailAndAppends) {
  fs::path p = dir_ / "f.jsonl";
  {
    auto log = FeedbackLog::create(p, header());
    for (int i = 0; i < 3; ++i) log->append(event(i));
  }
  write_text(p, read_text(p) + "{\"run\":\"run-7\",\"epis");
  LoadedFeedbackLog before;
  auto log = FeedbackLog::reopen(p, &before);
  EXPECT_TRUE(before.torn_tail);
  EXPECT_EQ(log->events(), 3);
  log->append(event(3));
  LoadedFeedbackLog after = load_feedback_log(p);
  EXPECT_FALSE(after.torn_tail);
  ASSERT_EQ(after.events.size(), 4u);
  EXPECT_EQ(after.events[3], event(3));
}

// The durability test: a child appends events as fast as it can and reports each acknowledged
// index through a pipe; the parent SIGKILLs it mid-stream, then every acknowledged event must be
// in the log, and the log must load (a torn last line reported, not fatal).
TEST_F(FeedbackLogTest, SurvivesWriterKilledBySigkill) {
  fs::path p = dir_ / "f.jsonl";
  constexpr int kKillAfter = 60;      // acknowledged events before the kill
  constexpr int kMaxEvents = 100000;  // the child stops by itself if never killed
  for (int round = 0; round < 3; ++round) {
    fs::remove(p);
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      // Child: no gtest macros, no exceptions escaping, leave with _exit.
      ::close(fds[0]);
      int code = 0;
      try {
        auto log = FeedbackLog::create(p, header());
        for (int32_t i = 0; i < kMaxEvents; ++i) {
          log->append(event(i));
          if (::write(fds[1], &i, sizeof i) != sizeof i) break;
        }
      } catch (...) {
        code = 3;
      }
      ::_exit(code);
    }
    ::close(fds[1]);
    int32_t last_ack = -1, idx = 0;
    while (last_ack + 1 < kKillAfter + round * 17 && ::read(fds[0], &idx, sizeof idx) == sizeof idx)
      last_ack = idx;
    // Vary the moment a little so the kill lands at different points of an append.
    std::this_thread::sleep_for(std::chrono::microseconds(300 * round));
    ASSERT_EQ(::kill(pid, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    // Acknowledgements already in the pipe still count.
    while (::read(fds[0], &idx, sizeof idx) == sizeof idx) last_ack = idx;
    ::close(fds[0]);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
        << "child was not killed mid-stream (status " << status << ")";
    ASSERT_GE(last_ack, kKillAfter - 1);

    LoadedFeedbackLog l = load_feedback_log(p);
    EXPECT_EQ(l.torn_tail, !l.warning.empty());
    // Every acknowledged event is there, in order; at most the one being appended is extra.
    ASSERT_GE(static_cast<int64_t>(l.events.size()), last_ack + 1);
    ASSERT_LE(static_cast<int64_t>(l.events.size()), last_ack + 2);
    for (int i = 0; i < static_cast<int>(l.events.size()); ++i) ASSERT_EQ(l.events[i], event(i));

    // The replay hands out exactly these events at the steps where they arrived.
    FeedbackReplay replay(l.events);
    size_t seen = 0;
    for (const auto& e : l.events) {
      ShownStep s;
      s.run = "replayed";
      s.episode = e.received_at.episode;
      s.step = e.received_at.step;
      replay.observe(s);
      auto got = replay.take_feedback();
      ASSERT_EQ(got.size(), 1u);
      FeedbackEvent want = e;
      want.run = "replayed";
      EXPECT_EQ(got[0], want);
      ++seen;
    }
    EXPECT_EQ(seen, l.events.size());
    EXPECT_EQ(replay.remaining(), 0);
    // A log left by a killed writer can be reopened and extended.
    auto log = FeedbackLog::reopen(p);
    log->append(event(static_cast<int>(l.events.size())));
    EXPECT_EQ(load_feedback_log(p).events.size(), l.events.size() + 1);
  }
}

TEST_F(FeedbackLogTest, ConcurrentAppendsKeepWholeLines) {
  fs::path p = dir_ / "f.jsonl";
  auto log = FeedbackLog::create(p, header());
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 10; ++i) log->append(event(t * 10 + i));
    });
  for (auto& th : threads) th.join();
  LoadedFeedbackLog l = load_feedback_log(p);
  EXPECT_FALSE(l.torn_tail);
  ASSERT_EQ(l.events.size(), 40u);
  std::vector<bool> seen(40, false);
  for (const auto& e : l.events) seen[e.press] = true;
  EXPECT_EQ(std::count(seen.begin(), seen.end(), true), 40);
}

// Found by fuzz/feedback_log_fuzz.cc: a line nested 100,000 deep overflowed the stack (the
// header's meta was copied, an event's bad field written into the message, both recursively).
TEST_F(FeedbackLogTest, DeeplyNestedLinesAreIoErrorsNotCrashes) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const fs::path p = dir_ / "deep.jsonl";
  const std::string head = to_json(header()).dump();
  nlohmann::json h = to_json(header());
  h["meta"] = "META";
  std::string deep_head = h.dump();
  deep_head.replace(deep_head.find("\"META\""), 6, R"({"x":)" + deep + "}");
  write_text(p, deep_head + "\n" + to_json(event(0)).dump() + "\n");
  try {
    load_feedback_log(p);
    FAIL() << "loaded";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string() + ":1: line is not valid JSON"),
              std::string::npos)
        << e.what();
  }
  write_text(p, head + "\n" + R"({"run":)" + deep + "}\n" + to_json(event(1)).dump() + "\n");
  try {
    load_feedback_log(p);
    FAIL() << "loaded";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string() + ":2:"), std::string::npos) << e.what();
  }
}

// Found by fuzz/feedback_log_fuzz.cc: a header whose "format" is a number escaped as nlohmann's
// type_error (the process died) instead of an IoError naming the file.
TEST_F(FeedbackLogTest, HeaderFormatOfAnotherTypeIsAnIoError) {
  for (const char* format : {"1", "null", "[\"gairl-feedback-log\"]"}) {
    const fs::path p = dir_ / "f.jsonl";
    write_text(p, std::string(R"({"created":"x","env":"CartPole-v1","format":)") + format +
                      R"(,"meta":{},"run":"r","scale":2,"version":2})" + "\n");
    try {
      load_feedback_log(p);
      ADD_FAILURE() << format << " passed";
    } catch (const IoError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(p.string() + ":1: not a gairl feedback log", 0), 0u)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace gairl
