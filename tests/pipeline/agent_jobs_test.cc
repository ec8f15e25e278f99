// `gairl run --jobs N`: the scheduler (first error, the others stopped), the cores it defaults to,
// and a tiny run on 2 and 3 threads writing the files of the run on one (`make test-tsan` runs
// the GairlJobs tests under ThreadSanitizer).
#include "gairl/pipeline/agent_jobs.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "gairl/pipeline/gairl_trainer.h"
#include "tiny_run.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

TEST(AgentJobs, CgroupCpuMaxGivesTheCoresOfItsQuota) {
  EXPECT_EQ(cgroup_cpu_max_cores("150000 100000"), 2);  // 1.5 cores: two threads may run
  EXPECT_EQ(cgroup_cpu_max_cores("200000 100000"), 2);
  EXPECT_EQ(cgroup_cpu_max_cores("50000 100000"), 1);
  EXPECT_EQ(cgroup_cpu_max_cores("max 100000"), std::nullopt);  // no limit
  for (const char* bad : {"", "100000", "abc 100000", "1e5 100000", "-5 100000", "100000 0"})
    EXPECT_EQ(cgroup_cpu_max_cores(bad), std::nullopt) << bad;
}

TEST(AgentJobs, AvailableCoresAreTheAffinityMasksAtMost) {
  const int n = available_cores();
  EXPECT_GE(n, 1);
  cpu_set_t set;
  ASSERT_EQ(sched_getaffinity(0, sizeof(set), &set), 0);
  EXPECT_LE(n, CPU_COUNT(&set));
}

TEST(AgentJobs, OneThreadRunsTheJobsInOrderAndStopsAtTheFirstError) {
  std::vector<int> ran;
  JobStop stop;
  std::vector<std::function<void()>> jobs = {[&] { ran.push_back(0); }, [&] { ran.push_back(1); },
                                             [&] {
                                               ran.push_back(2);
                                               throw IoError("job 2");
                                             },
                                             [&] { ran.push_back(3); }};
  EXPECT_THROW(run_jobs(1, jobs, stop), IoError);
  EXPECT_EQ(ran, (std::vector<int>{0, 1, 2}));
}

// Job 0 trains until it is told to stop; job 1 fails: the caller gets job 1's error as thrown
// (not job 0's AgentStopped), job 2 never starts, and job 0 was joined before run_jobs returned.
TEST(AgentJobs, TheFirstErrorStopsTheOthersAndReachesTheCaller) {
  JobStop stop;
  std::atomic<bool> job0_ended{false}, job2_ran{false};
  std::vector<std::function<void()>> jobs = {
      [&] {
        while (!stop.requested()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        job0_ended = true;
        stop.check("zero");
      },
      [&] { throw ConfigError("job 1 failed"); }, [&] { job2_ran = true; }};
  try {
    run_jobs(2, jobs, stop);
    ADD_FAILURE() << "no error";
  } catch (const AgentStopped& e) {
    ADD_FAILURE() << "the stopped job's error reached the caller: " << e.what();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "job 1 failed");
  }
  EXPECT_TRUE(job0_ended);
  EXPECT_FALSE(job2_ran);
  EXPECT_THROW(stop.check("zero"), AgentStopped);
}

TEST(AgentJobs, EveryJobRunsOnceOnAsManyThreads) {
  JobStop stop;
  std::atomic<int> count[7] = {};
  std::vector<std::function<void()>> jobs;
  for (int i = 0; i < 7; ++i) jobs.emplace_back([&count, i] { ++count[i]; });
  run_jobs(3, jobs, stop);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(count[i].load(), 1) << i;
}

std::string jobs_file_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// `j` without its wall-clock times ("wall_s" at any depth).
nlohmann::json without_wall_times(nlohmann::json j) {
  if (j.is_object()) {
    j.erase("wall_s");
    for (auto& [k, v] : j.items()) v = without_wall_times(v);
  }
  return j;
}

struct JobsRun {
  fs::path dir;
  nlohmann::json summary;
  std::vector<std::string> lines;  // its progress lines, sorted
};

// A tiny run on `jobs` threads in TMP/gairl_jobs_<pid>_<jobs>/run (one folder name: the feedback
// log's header names it; the pid: CTest runs the tests at once, each in a process of its own).
JobsRun tiny_run_on(int jobs, const std::string& stop_after = "") {
  JobsRun r;
  r.dir =
      fs::temp_directory_path() /
      fmt::format("gairl_jobs_{}_{}{}", ::getpid(), jobs, stop_after.empty() ? "" : "_stopped") /
      "run";
  fs::remove_all(r.dir.parent_path());
  std::mutex mu;
  GairlRunOptions o;
  o.out_dir = r.dir;
  o.jobs = jobs;
  o.checkpoint_every = 500;
  o.stop_after = stop_after;
  o.log = [&](const std::string& line) {
    std::lock_guard<std::mutex> lock(mu);
    if (line.rfind("part 1:", 0) != 0) r.lines.push_back(line);  // (its line has a wall time)
  };
  if (!stop_after.empty()) {
    try {
      run_gairl(load_gairl_config({}, testing::tiny_run_settings()), o);
      ADD_FAILURE() << "stop_after " << stop_after << " did not stop the run";
    } catch (const AgentStopped& e) {
      ADD_FAILURE() << "a stopped agent's error reached the caller: " << e.what();
    } catch (const InvalidState& e) {
      EXPECT_NE(std::string(e.what()).find("(stop_after)"), std::string::npos) << e.what();
    }
    return r;
  }
  r.summary =
      without_wall_times(run_gairl(load_gairl_config({}, testing::tiny_run_settings()), o).summary);
  std::sort(r.lines.begin(), r.lines.end());
  return r;
}

// The files of a run under `dir` (curves/, policies/), relative path → bytes.
std::vector<std::pair<std::string, std::string>> run_files(const fs::path& dir) {
  std::vector<std::pair<std::string, std::string>> files;
  for (const char* sub : {"curves", "policies"})
    for (const auto& e : fs::recursive_directory_iterator(dir / sub))
      if (e.is_regular_file())
        files.emplace_back(fs::relative(e.path(), dir).string(), jobs_file_text(e.path()));
  std::sort(files.begin(), files.end());
  return files;
}

// The feedback log less its header's creation time.
std::string feedback_log_text(const fs::path& dir) {
  const std::string text = jobs_file_text(dir / "feedback.jsonl");
  const size_t eol = text.find('\n');
  nlohmann::json header = nlohmann::json::parse(text.substr(0, eol));
  header.erase("created");
  return header.dump() + text.substr(eol);
}

TEST(GairlJobs, TwoAndThreeThreadsWriteTheFilesOfOne) {
  const JobsRun one = tiny_run_on(1);
  ASSERT_EQ(one.summary["agents"].size(), 5u);
  for (int jobs : {2, 3}) {
    const JobsRun many = tiny_run_on(jobs);
    EXPECT_EQ(one.summary, many.summary) << jobs << " threads";
    const auto a = run_files(one.dir), b = run_files(many.dir);
    EXPECT_EQ(a.size(), 5u + 2u);  // five curves, the GAIRL policy's two files
    EXPECT_TRUE(a == b) << jobs << " threads";
    EXPECT_EQ(feedback_log_text(one.dir), feedback_log_text(many.dir)) << jobs << " threads";
    // The same progress lines, each whole, in another order.
    EXPECT_EQ(one.lines, many.lines) << jobs << " threads";
    fs::remove_all(many.dir.parent_path());
  }
  fs::remove_all(one.dir.parent_path());
}

// An agent that fails (here stop_after's stand-in for a kill inside DQND) ends the run with its
// error; the others are stopped mid-way, keep their last checkpoints, and --resume on two threads
// ends with the summary of a run never stopped.
TEST(GairlJobs, AFailedAgentStopsTheOthersAndTheRunResumes) {
  const JobsRun whole = tiny_run_on(1);
  const JobsRun stopped = tiny_run_on(2, "dqnd@500");
  EXPECT_FALSE(fs::exists(stopped.dir / "summary.json"));
  EXPECT_TRUE(fs::exists(stopped.dir / "stages" / "dqnd.checkpoint.safetensors"));
  GairlRunOptions again;
  again.out_dir = stopped.dir;
  again.resume = true;
  again.jobs = 2;
  const nlohmann::json resumed = without_wall_times(
      run_gairl(load_gairl_config({}, testing::tiny_run_settings()), again).summary);
  EXPECT_EQ(whole.summary["agents"], resumed["agents"]);
  EXPECT_EQ(whole.summary["feedback"], resumed["feedback"]);
  EXPECT_EQ(run_files(whole.dir), run_files(stopped.dir));
  fs::remove_all(whole.dir.parent_path());
  fs::remove_all(stopped.dir.parent_path());
}

}  // namespace
}  // namespace gairl
