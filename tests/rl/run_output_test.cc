// Run folder files: the SB3 Monitor format, progress.csv, resuming them, summary.json and the
// default folder name.
#include "gairl/rl/run_output.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <regex>

#include "gairl/core/error.h"

namespace gairl {
namespace {
namespace fs = std::filesystem;

std::vector<std::string> lines(const fs::path& f) {
  std::ifstream in(f);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

fs::path output_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("gairl_run_output_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(RunOutput, MonitorCsvHasSb3sLayout) {
  const fs::path d = output_dir("monitor");
  const double before = unix_time();
  MonitorCsv m(d / "monitor.csv", "CartPole-v1");
  m.add(21.0, 21);
  m.add(-3.1234567, 200);
  const auto l = lines(d / "monitor.csv");
  ASSERT_EQ(l.size(), 4u);
  ASSERT_EQ(l[0][0], '#');
  const auto head = nlohmann::json::parse(l[0].substr(1));
  EXPECT_EQ(head.at("env_id"), "CartPole-v1");
  EXPECT_NEAR(head.at("t_start").get<double>(), before, 5.0);
  EXPECT_EQ(l[1], "r,l,t");
  EXPECT_TRUE(std::regex_match(l[2], std::regex(R"(21\.0,21,[0-9.e-]+)"))) << l[2];
  EXPECT_TRUE(std::regex_match(l[3], std::regex(R"(-3\.123457,200,[0-9.e-]+)"))) << l[3];
  fs::remove_all(d);
}

TEST(RunOutput, ResumeTruncatesToTheCheckpointedSize) {
  const fs::path d = output_dir("resume");
  uint64_t bytes;
  double t0;
  {
    MonitorCsv m(d / "monitor.csv", "X");
    m.add(1, 1);
    bytes = m.bytes();
    t0 = m.t_start();
    m.add(2, 2);  // written after the checkpoint
  }
  MonitorCsv r = MonitorCsv::resume(d / "monitor.csv", bytes, t0);
  r.add(3, 3);
  const auto l = lines(d / "monitor.csv");
  ASSERT_EQ(l.size(), 4u);
  EXPECT_EQ(l[2].substr(0, 4), "1.0,");
  EXPECT_EQ(l[3].substr(0, 4), "3.0,");
  EXPECT_THROW(MonitorCsv::resume(d / "monitor.csv", 1 << 20, t0), IoError);
  EXPECT_THROW(MonitorCsv::resume(d / "missing.csv", 0, t0), IoError);
  fs::remove_all(d);
}

TEST(RunOutput, ARunFolderIsHeldByOneLockAtATime) {
  const fs::path dir =
      fs::temp_directory_path() / ("gairl_lock_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  {
    const RunFolderLock held(dir);  // creates the folder
    EXPECT_TRUE(fs::exists(dir / "run.lock"));
    // A second hold (its own open file, as another process would have) is refused, naming the
    // folder.
    try {
      RunFolderLock second(dir);
      ADD_FAILURE() << "a second lock was granted";
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("another gairl process"), std::string::npos) << e.what();
    }
  }
  // Released with the first: the folder can be held again.
  EXPECT_NO_THROW(RunFolderLock again(dir));
  fs::remove_all(dir);
}

TEST(RunOutput, ProgressCsvWritesHeaderRowsAndEmptyCellsForNaN) {
  const fs::path d = output_dir("progress");
  ProgressCsv p(d / "progress.csv", {"a", "b", "c"});
  p.add({1, NAN, 2.5});
  EXPECT_THROW(p.add({1, 2}), ShapeError);
  const auto l = lines(d / "progress.csv");
  ASSERT_EQ(l.size(), 2u);
  EXPECT_EQ(l[0], "a,b,c");
  EXPECT_EQ(l[1], "1,,2.5");
  fs::remove_all(d);
}

TEST(RunOutput, SummaryHasTheRequiredKeys) {
  const fs::path d = output_dir("summary");
  RunSummary s;
  s.algo = "dqn";
  s.env = "CartPole-v1";
  s.seed = 3;
  s.env_steps = 100;
  s.updates = 40;
  s.wall_s = 1.5;
  s.eval.episodes = 2;
  s.eval.mean = 10;
  s.eval.std = 1;
  s.extra["note"] = "x";
  write_summary(d, s);
  std::ifstream in(d / "summary.json");
  const auto j = nlohmann::json::parse(in);
  for (const char* k : {"algo", "env", "seed", "env_steps", "updates", "wall_s", "eval", "config"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["eval"]["episodes"], 2);
  EXPECT_EQ(j["eval"]["mean"], 10.0);
  EXPECT_EQ(j["note"], "x");
  fs::remove_all(d);
}

TEST(RunOutput, DefaultRunDirFollowsTheCleanRlPattern) {
  const std::string p = default_run_dir("Hopper-v4", "td3", 7).string();
  EXPECT_TRUE(std::regex_match(p, std::regex(R"(runs/Hopper-v4__td3__7__\d{8}-\d{6})"))) << p;
}

}  // namespace
}  // namespace gairl
