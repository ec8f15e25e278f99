// The Slurm job-array script: header, one task per run, and each task run here by hand with
// SLURM_ARRAY_TASK_ID and a fake gairl (the real sbatch test is scripts/test-slurm.sh).
#include "gairl/experiment/slurm.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>

#include "gairl/core/error.h"
#include "gairl/experiment/sweep_runner.h"
#include "test_dir.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::read_file;
using testing::write_file;

const char* kFakeGairl = R"(#!/bin/sh
out=""; prev=""
for a in "$@"; do [ "$prev" = "--out" ] && out="$a"; prev="$a"; done
echo "$@" > "$out/args"
echo '{"agents": {}}' > "$out/summary.json"
)";

class SlurmTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fresh_dir("slurm");
    write_file(dir_ / "fake-gairl", kFakeGairl);
    fs::permissions(dir_ / "fake-gairl", fs::perms::owner_all);
    grid_.name = "s";
    grid_.out = "out";  // relative: the tasks cd into the work folder
    for (int i = 0; i < 3; ++i) {
      RunSpec r;
      r.label = "C";
      r.env = "CartPole-v1";
      r.quality = "suboptimal";
      r.alpha = 1;
      r.seed = i;
      r.name = run_name(r.label, r.env, r.quality, r.alpha, r.seed);
      r.dir = grid_.out / r.name;
      r.config = "configs/it's here.toml";  // a quote to escape
      r.overrides = {"seed=" + std::to_string(i), "demo_quality=\"suboptimal\""};
      grid_.runs.push_back(r);
    }
    slurm_.mem = "1G";
    slurm_.time = "0:10:00";
    slurm_.max_parallel = 2;
    slurm_.partition = "debug";
    slurm_.extra = {"--account=lab"};
  }
  void TearDown() override { fs::remove_all(dir_); }
  int run_task(const std::string& script, int task) {
    const std::string cmd =
        "cd '" + dir_.string() + "' && SLURM_ARRAY_TASK_ID=" + std::to_string(task) + " GAIRL='" +
        (dir_ / "fake-gairl").string() + "' bash '" + script + "' > task.out 2>&1";
    const int st = std::system(cmd.c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }
  fs::path dir_;
  SweepGrid grid_;
  SlurmSettings slurm_;
};

TEST_F(SlurmTest, HeaderHasTheArrayAndResources) {
  const std::string s = slurm_script(grid_, slurm_, "/opt/gairl/bin/gairl", dir_);
  EXPECT_EQ(s.rfind("#!/bin/bash\n", 0), 0u);
  for (const std::string& line :
       {std::string("#SBATCH --array=0-2%2\n"), std::string("#SBATCH --mem=1G\n"),
        std::string("#SBATCH --time=0:10:00\n"), std::string("#SBATCH --cpus-per-task=1\n"),
        std::string("#SBATCH --partition=debug\n"), std::string("#SBATCH --account=lab\n"),
        std::string("#SBATCH --output=out/slurm-%A_%a.out\n"),
        std::string("GAIRL=\"${GAIRL:-/opt/gairl/bin/gairl}\"\n")})
    EXPECT_NE(s.find(line), std::string::npos) << line;
  EXPECT_NE(s.find("NAME='C__CartPole-v1__suboptimal__alpha1__seed2'"), std::string::npos);
  EXPECT_THROW(slurm_script(SweepGrid{}, slurm_, "g", dir_), ConfigError);
}

TEST_F(SlurmTest, EachTaskRunsItsRunOnceIntoTheSweepLayout) {
  write_file(dir_ / "job.sh", slurm_script(grid_, slurm_, "/nonexistent/gairl", dir_));
  ASSERT_EQ(run_task("job.sh", 1), 0) << read_file(dir_ / "task.out");
  const fs::path run = dir_ / grid_.runs[1].dir;
  EXPECT_TRUE(run_finished(run));
  EXPECT_FALSE(fs::exists(dir_ / grid_.runs[0].dir));
  EXPECT_EQ(read_file(run / "args"),
            "run configs/it's here.toml --set seed=1 --set demo_quality=\"suboptimal\" --jobs 1 --out "
            "out/C__CartPole-v1__suboptimal__alpha1__seed1 --resume\n");
  EXPECT_EQ(nlohmann::json::parse(read_file(run / "run.json"))["seed"], 1);
  // Again: finished already, not run.
  fs::remove(run / "args");
  ASSERT_EQ(run_task("job.sh", 1), 0);
  EXPECT_FALSE(fs::exists(run / "args"));
  EXPECT_NE(read_file(dir_ / "task.out").find("finished already"), std::string::npos);
  // An unfinished folder is kept and the run resumed in it (--resume).
  fs::create_directories(dir_ / grid_.runs[2].dir);
  write_file(dir_ / grid_.runs[2].dir / "feedback.jsonl", "{}\n");
  ASSERT_EQ(run_task("job.sh", 2), 0);
  EXPECT_TRUE(run_finished(dir_ / grid_.runs[2].dir));
  EXPECT_TRUE(fs::exists(dir_ / grid_.runs[2].dir / "feedback.jsonl"));
  EXPECT_NE(read_file(dir_ / grid_.runs[2].dir / "args").find("--resume"), std::string::npos);
  EXPECT_EQ(run_task("job.sh", 7), 2);  // no such task
}

TEST_F(SlurmTest, EachTasksJobsIsItsCpusPerTask) {
  slurm_.cpus_per_task = 4;
  const std::string s = slurm_script(grid_, slurm_, "/opt/gairl/bin/gairl", dir_);
  EXPECT_NE(s.find("#SBATCH --cpus-per-task=4\n"), std::string::npos);
  write_file(dir_ / "job.sh", s);
  ASSERT_EQ(run_task("job.sh", 0), 0) << read_file(dir_ / "task.out");
  const fs::path run = dir_ / grid_.runs[0].dir;
  EXPECT_NE(read_file(run / "args").find(" --jobs 4 --out "), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(read_file(run / "run.json"))["args"],
            grid_.runs[0].to_json(4)["args"]);
}

TEST(ShellQuote, QuotesEverything) {
  EXPECT_EQ(shell_quote("a b"), "'a b'");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
  EXPECT_EQ(shell_quote("$HOME"), "'$HOME'");
}

}  // namespace
}  // namespace gairl
