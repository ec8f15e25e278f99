// The local sweep runner with a fake `gairl run` (a shell script): every run in its folder,
// finished runs skipped, a failing run reported without stopping the others, a killed worker's
// run resumed in its folder (--resume), a killed sweep leaving no workers behind and resuming
// (sweep_runner.h).
#include "gairl/experiment/sweep_runner.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include "gairl/core/error.h"
#include "test_dir.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::read_file;
using testing::write_file;

// Stands in for `gairl run CONFIG --set … --out DIR`: logs its call, writes its pid, fails or
// kills itself when a marker file asks, sleeps as long as <root>/sleep says, writes summary.json.
const char* kFakeRun = R"SH(#!/bin/sh
out=""; prev=""
for a in "$@"; do [ "$prev" = "--out" ] && out="$a"; prev="$a"; done
name=$(basename "$out"); root=$(dirname "$out")
echo "$name" >> "$root/invocations"
echo "$@" > "$out/argv"
for a in "$@"; do [ "$a" = "--resume" ] && echo "$name" >> "$root/resumes"; done
echo attempt >> "$out/attempts"
echo $$ > "$out/pid"
echo "training $name"
if [ -f "$root/fail-$name" ]; then echo "boom in $name" >&2; exit 3; fi
if [ -f "$root/kill-$name" ]; then rm -f "$root/kill-$name"; kill -9 $$; fi
sleep "$(cat "$root/sleep" 2>/dev/null || echo 0.05)"
echo '{"agents": {"gairl": {}}}' > "$out/summary.json"
)SH";

class SweepRunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fresh_dir("run");
    write_file(dir_ / "fake-run.sh", kFakeRun);
    grid_.name = "t";
    grid_.out = dir_ / "out";
    for (int i = 0; i < 5; ++i) {
      RunSpec r;
      r.label = "C";
      r.env = "CartPole-v1";
      r.quality = "optimal";
      r.alpha = 1;
      r.seed = i;
      r.name = run_name(r.label, r.env, r.quality, r.alpha, r.seed);
      r.dir = grid_.out / r.name;
      r.config = dir_ / "base.toml";
      r.overrides = {"seed=" + std::to_string(i)};
      grid_.runs.push_back(r);
    }
    grid_.meta = {{"name", "t"}};
    fs::create_directories(grid_.out);
    opt_.program = {"/bin/sh", (dir_ / "fake-run.sh").string()};
    opt_.plan = {2, 2, 1};  // 2 cores: 2 runs at a time, 1 thread each
    opt_.poll_s = 0.01;
    opt_.log = [this](const std::string& s) { log_ += s + "\n"; };
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::map<std::string, int> invocations() const {
    std::map<std::string, int> n;
    std::stringstream ss(read_file(grid_.out / "invocations"));
    std::string line;
    while (std::getline(ss, line)) ++n[line];
    return n;
  }
  fs::path dir_;
  SweepGrid grid_;
  SweepRunOptions opt_;
  std::string log_;
};

TEST_F(SweepRunnerTest, RunsEveryRunInItsFolderThenSkipsThem) {
  SweepRunResult r = run_sweep(grid_, opt_);
  EXPECT_EQ(r.done, 5);
  EXPECT_EQ(r.failed, 0);
  for (const RunSpec& s : grid_.runs) {
    EXPECT_TRUE(run_finished(s.dir)) << s.name;
    EXPECT_NE(read_file(s.dir / "run.log").find("training " + s.name), std::string::npos);
    std::ifstream f(s.dir / "run.json");
    EXPECT_EQ(nlohmann::json::parse(f)["args"], s.to_json(1)["args"]);
  }
  EXPECT_TRUE(fs::exists(grid_.out / "sweep-t.json"));
  EXPECT_NE(log_.find("ETA"), std::string::npos);
  r = run_sweep(grid_, opt_);
  EXPECT_EQ(r.skipped, 5);
  EXPECT_EQ(r.done, 0);
  for (const auto& [name, n] : invocations()) EXPECT_EQ(n, 1) << name;
}

TEST_F(SweepRunnerTest, AFailingRunIsReportedAndTheOthersGoOn) {
  write_file(grid_.out / ("fail-" + grid_.runs[1].name), "");
  const SweepRunResult r = run_sweep(grid_, opt_);
  EXPECT_EQ(r.done, 4);
  EXPECT_EQ(r.failed, 1);
  EXPECT_EQ(r.runs[1].outcome, RunOutcome::kFailed);
  EXPECT_EQ(r.runs[1].detail, "exit 3");
  EXPECT_NE(log_.find("FAILED " + grid_.runs[1].name + " (exit 3)"), std::string::npos);
  EXPECT_NE(log_.find("boom in " + grid_.runs[1].name), std::string::npos);  // its last line
  EXPECT_TRUE(run_finished(grid_.runs[4].dir));
}

TEST_F(SweepRunnerTest, AKilledWorkersRunIsResumed) {
  write_file(grid_.out / ("kill-" + grid_.runs[2].name), "");
  SweepRunResult r = run_sweep(grid_, opt_);
  EXPECT_EQ(r.failed, 1);
  EXPECT_EQ(r.runs[2].detail, "killed by signal 9");
  EXPECT_TRUE(fs::exists(grid_.runs[2].dir / "pid"));  // the unfinished folder is left
  EXPECT_FALSE(run_finished(grid_.runs[2].dir));
  r = run_sweep(grid_, opt_);
  EXPECT_EQ(r.skipped, 4);
  EXPECT_EQ(r.done, 1);
  EXPECT_TRUE(r.runs[2].resumed);
  EXPECT_TRUE(run_finished(grid_.runs[2].dir));
  EXPECT_EQ(invocations()[grid_.runs[2].name], 2);
  EXPECT_EQ(invocations()[grid_.runs[0].name], 1);
  // Continued in its folder (what the first attempt left is still there), with --resume.
  EXPECT_EQ(read_file(grid_.runs[2].dir / "attempts"), "attempt\nattempt\n");
  EXPECT_NE(read_file(grid_.out / "resumes").find(grid_.runs[2].name), std::string::npos);
}

bool process_gone(pid_t pid) {
  if (::kill(pid, 0) != 0) return true;
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const size_t close = stat.rfind(')');
  return close == std::string::npos || stat.substr(close + 2, 1) == "Z";  // a zombie is dead
}

TEST_F(SweepRunnerTest, AKilledSweepLeavesNoWorkersAndResumes) {
  write_file(grid_.out / "sleep", "30");
  const pid_t sweep = ::fork();
  ASSERT_GE(sweep, 0);
  if (sweep == 0) {
    SweepRunOptions o = opt_;
    o.log = nullptr;
    if (!::freopen("/dev/null", "w", stderr)) ::_exit(1);
    run_sweep(grid_, o);
    ::_exit(0);
  }
  // Wait for both workers to be training, then kill the sweep with SIGKILL.
  std::vector<pid_t> workers;
  for (int i = 0; i < 500 && workers.size() < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    workers.clear();
    for (int k = 0; k < 2; ++k) {
      const std::string pid = read_file(grid_.runs[k].dir / "pid");
      if (!pid.empty() && pid.back() == '\n') workers.push_back(std::stoi(pid));
    }
  }
  ASSERT_EQ(workers.size(), 2u);
  ::kill(sweep, SIGKILL);
  int status = 0;
  ::waitpid(sweep, &status, 0);
  for (pid_t w : workers) {
    bool gone = false;
    for (int i = 0; i < 300 && !gone; ++i) {
      gone = process_gone(w);
      if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_TRUE(gone) << "worker " << w << " outlived the sweep";
  }
  EXPECT_FALSE(run_finished(grid_.runs[0].dir));
  fs::remove(grid_.out / "sleep");
  const SweepRunResult r = run_sweep(grid_, opt_);
  EXPECT_EQ(r.done, 5);
  EXPECT_TRUE(r.runs[0].resumed);
  EXPECT_TRUE(r.runs[1].resumed);
  EXPECT_FALSE(r.runs[4].resumed);
  for (const RunSpec& s : grid_.runs) EXPECT_TRUE(run_finished(s.dir));
}

// gairl.sweep's Ctrl-C (python/bindings_experiment.cc): stop_requested ends the running runs
// (SIGTERM, waited for) and starts no other; the next sweep continues the stopped ones.
TEST_F(SweepRunnerTest, StopRequestedEndsTheRunningRunsAndTheNextSweepResumesThem) {
  write_file(grid_.out / "sleep", "30");
  std::vector<std::pair<int, int>> progress;
  opt_.progress = [&](int ended, int total) { progress.emplace_back(ended, total); };
  opt_.stop_requested = [&] {  // once both workers are training
    return fs::exists(grid_.runs[0].dir / "pid") && fs::exists(grid_.runs[1].dir / "pid");
  };
  const auto t0 = std::chrono::steady_clock::now();
  SweepRunResult r = run_sweep(grid_, opt_);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(20));  // not the 30-s runs
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.failed, 2);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(r.runs[k].outcome, RunOutcome::kFailed);
    EXPECT_EQ(r.runs[k].detail, "interrupted");
    EXPECT_TRUE(process_gone(std::stoi(read_file(grid_.runs[k].dir / "pid"))));
    EXPECT_FALSE(run_finished(grid_.runs[k].dir));
  }
  for (int k = 2; k < 5; ++k) {
    EXPECT_EQ(r.runs[k].outcome, RunOutcome::kNotStarted);
    EXPECT_FALSE(fs::exists(grid_.runs[k].dir / "run.json"));
  }
  EXPECT_NE(log_.find("interrupted " + grid_.runs[0].name), std::string::npos);
  fs::remove(grid_.out / "sleep");
  opt_.stop_requested = nullptr;
  progress.clear();
  r = run_sweep(grid_, opt_);
  EXPECT_FALSE(r.interrupted);
  EXPECT_EQ(r.done, 5);
  EXPECT_TRUE(r.runs[0].resumed);
  EXPECT_TRUE(r.runs[1].resumed);
  ASSERT_FALSE(progress.empty());
  EXPECT_EQ(progress.back(), std::make_pair(5, 5));
}

TEST_F(SweepRunnerTest, AFinishedRunWithOtherArgumentsIsAConflict) {
  run_sweep(grid_, opt_);
  grid_.runs[3].overrides.push_back("part2.total_steps=10");
  const SweepRunResult r = run_sweep(grid_, opt_);
  EXPECT_EQ(r.runs[3].outcome, RunOutcome::kConflict);
  EXPECT_NE(r.runs[3].detail.find("other arguments"), std::string::npos);
  EXPECT_EQ(r.skipped, 4);
  EXPECT_EQ(invocations()[grid_.runs[3].name], 1);  // left alone
}

TEST_F(SweepRunnerTest, EachRunGetsItsShareOfTheCoresAsJobs) {
  opt_.plan = plan_sweep_cores(8, 0, 2, 0, false);  // 2 runs at a time × 4 threads
  const SweepRunResult r = run_sweep(grid_, opt_);
  EXPECT_EQ(r.done, 5);
  EXPECT_NE(log_.find("2 runs at a time × 4 threads each on 8 cores"), std::string::npos) << log_;
  for (const RunSpec& s : grid_.runs) {
    const std::string argv = read_file(s.dir / "argv");
    EXPECT_NE(argv.find(" --jobs 4 "), std::string::npos) << argv;
    EXPECT_EQ(argv.find("--jobs 1"), std::string::npos) << argv;
    const nlohmann::json args = nlohmann::json::parse(read_file(s.dir / "run.json"))["args"];
    EXPECT_EQ(args, s.to_json(4)["args"]);
  }
}

TEST_F(SweepRunnerTest, AFinishedRunMadeWithOtherThreadsIsTheSameRun) {
  run_sweep(grid_, opt_);                           // --jobs 1 each
  opt_.plan = plan_sweep_cores(6, 0, 2, 0, false);  // now --jobs 3 each
  const SweepRunResult r = run_sweep(grid_, opt_);  // results do not depend on --jobs
  EXPECT_EQ(r.skipped, 5);
  EXPECT_EQ(r.failed, 0);
  for (const auto& [name, n] : invocations()) EXPECT_EQ(n, 1) << name;
}

TEST(SweepCorePlan, SplitsTheCoresBetweenProcessesAndThreads) {
  auto same = [](const SweepCorePlan& p, int c, int n, int t) {
    return p.cores == c && p.processes == n && p.threads == t;
  };
  EXPECT_TRUE(same(plan_sweep_cores(8, 0, 1, 0, false), 8, 1, 8));  // the defaults
  EXPECT_TRUE(same(plan_sweep_cores(8, 0, 2, 0, false), 8, 2, 4));
  EXPECT_TRUE(same(plan_sweep_cores(8, 0, 3, 0, false), 8, 3, 2));  // 6 of 8: P·T <= C
  EXPECT_TRUE(same(plan_sweep_cores(8, 0, 8, 0, false), 8, 8, 1));
  EXPECT_TRUE(same(plan_sweep_cores(8, 4, 1, 0, false), 4, 1, 4));  // --cores 4
  EXPECT_TRUE(same(plan_sweep_cores(8, 0, 2, 3, false), 8, 2, 3));  // --threads-per-run 3
  EXPECT_TRUE(same(plan_sweep_cores(0, 0, 1, 0, false), 1, 1, 1));  // at least one core
  EXPECT_EQ(describe_core_plan({8, 2, 4}), "2 runs at a time × 4 threads each on 8 cores");
  EXPECT_EQ(describe_core_plan({1, 1, 1}), "1 run at a time × 1 thread each on 1 core");
}

TEST(SweepCorePlan, MoreThreadsThanCoresAreRefusedUnlessOversubscribed) {
  auto message = [](int available, int cores, int processes, int threads) {
    try {
      plan_sweep_cores(available, cores, processes, threads, false);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("not refused");
  };
  EXPECT_EQ(message(2, 0, 4, 0),
            "--jobs 4 × --threads-per-run 1 = 4 threads on 2 cores: --jobs × --threads-per-run "
            "must be <= the cores (--cores), or give --oversubscribe");
  EXPECT_NE(message(8, 0, 2, 5).find("--jobs 2 × --threads-per-run 5 = 10 threads on 8 cores"),
            std::string::npos);
  EXPECT_NE(message(8, 16, 1, 0).find("--cores 16: this process may use 8 cores"),
            std::string::npos);
  EXPECT_NE(message(8, 0, 0, 0).find("--jobs must be >= 1"), std::string::npos);
  EXPECT_NE(message(8, 0, 1, -1).find("--threads-per-run must be >= 1"), std::string::npos);
  const SweepCorePlan p = plan_sweep_cores(2, 0, 4, 2, true);
  EXPECT_EQ(p.processes * p.threads, 8);
  EXPECT_EQ(plan_sweep_cores(2, 16, 1, 0, true).threads, 16);
}

TEST_F(SweepRunnerTest, BadJobsAndTornSummaries) {
  opt_.plan.processes = 0;
  EXPECT_THROW(run_sweep(grid_, opt_), ConfigError);
  opt_.plan = {2, 1, 0};
  EXPECT_THROW(run_sweep(grid_, opt_), ConfigError);
  fs::create_directories(grid_.runs[0].dir);
  write_file(grid_.runs[0].dir / "summary.json", "{\"agents\": {\"gai");  // torn write
  EXPECT_FALSE(run_finished(grid_.runs[0].dir));
  EXPECT_EQ(format_duration(3725), "1h02m");
  EXPECT_EQ(format_duration(252), "4m12s");
  EXPECT_EQ(format_duration(9), "9s");
}

}  // namespace
}  // namespace gairl

namespace gairl {
namespace {

TEST(SweepEta, UnknownUntilAFreshRunFinishesThenMeanTimesWorkOverWorkers) {
  EXPECT_EQ(sweep_eta_s({}, {120}, 3, 2), -1);  // resumed runs' times do not count
  // Mean 200 s; 2 queued (400 s) and a running run 50 s into its 200 (150 s) over 2 workers.
  EXPECT_DOUBLE_EQ(sweep_eta_s({100, 300}, {50}, 2, 2), 275);
  EXPECT_DOUBLE_EQ(sweep_eta_s({100, 300}, {}, 0, 1), 0);
}

TEST(SweepEta, ARunOutlastingTheEstimateRaisesItInsteadOfFreezingTheEta) {
  // A running run already took 500 s, more than the 200 s mean: the queued run is expected to
  // take 500 s too, and the ETA keeps growing while the run goes on.
  const double at500 = sweep_eta_s({100, 300}, {500}, 1, 2);
  const double at600 = sweep_eta_s({100, 300}, {600}, 1, 2);
  EXPECT_DOUBLE_EQ(at500, 250);
  EXPECT_DOUBLE_EQ(at600, 300);
}

}  // namespace
}  // namespace gairl
