// The command line itself (apps/): the built `gairl` executable run as a user runs it, for what
// only the command line decides — which words are commands, which option values are refused,
// what a refused command leaves on disk, and what its messages say.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "gairl/pipeline/gairl_trainer.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int rc = -1;
  std::string out, err;
};

std::string shell_word(const std::string& s) {
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

fs::path scratch(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("gairl-cli-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(d);
  return d;
}

// `gairl ARGS…` with stdout and stderr captured.
CliRun gairl_cli(const std::vector<std::string>& args) {
  const fs::path out = scratch("stdout"), err = scratch("stderr");
  std::string cmd = shell_word(GAIRL_EXE);
  for (const std::string& a : args) cmd += " " + shell_word(a);
  cmd += " >" + shell_word(out.string()) + " 2>" + shell_word(err.string()) + " </dev/null";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(out);
  r.err = slurp(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(Cli, AnUnknownCommandIsAnErrorNamingItAndTheKnownOnes) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"nosuch", "--help"}, {"nosuch"}, {"--help", "nosuch"}}) {
    const CliRun r = gairl_cli(args);
    EXPECT_EQ(r.rc, 2) << args[0];
    EXPECT_TRUE(has(r.err, "gairl: error: unknown command 'nosuch' (known: ")) << r.err;
    EXPECT_TRUE(has(r.err, "run") && has(r.err, "train") && has(r.err, "serve")) << r.err;
    EXPECT_FALSE(has(r.out, "Usage")) << r.out;
  }
  const CliRun g = gairl_cli({"bench", "nosuch", "--help"});
  EXPECT_EQ(g.rc, 2);
  EXPECT_TRUE(has(g.err, "unknown command 'bench nosuch' (known: ")) << g.err;
  // Known commands still show their help; the version is no error either.
  EXPECT_EQ(gairl_cli({"run", "--help"}).rc, 0);
  EXPECT_EQ(gairl_cli({"--help"}).rc, 0);
  EXPECT_EQ(gairl_cli({"--version"}).rc, 0);
  // CLI11's own refusals are usage errors too: an unknown option, a missing value.
  const CliRun u = gairl_cli({"run", "--no-such-option"});
  EXPECT_EQ(u.rc, 2);
  EXPECT_TRUE(has(u.err, "--no-such-option")) << u.err;
  EXPECT_EQ(gairl_cli({"run", "--out"}).rc, 2);
}

TEST(Cli, TrainRefusesNegativeStepsAndSeedsAndAnUnknownEnvWritesNothing) {
  const fs::path dir = scratch("train");
  for (const char* opt : {"--steps", "--seed"}) {
    const CliRun r = gairl_cli(
        {"train", "--algo", "dqn", "--env", "CartPole-v1", opt, "-5", "--out", dir.string(), "-q"});
    EXPECT_EQ(r.rc, 2) << opt;  // a usage error, as gairl's own (CLI11's own code was 105)
    EXPECT_TRUE(has(r.err, opt) && has(r.err, "-5")) << r.err;
    EXPECT_FALSE(fs::exists(dir)) << opt;
  }
  const CliRun r =
      gairl_cli({"train", "--algo", "dqn", "--env", "Nope-v0", "--out", dir.string(), "-q"});
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(has(r.err, "Nope-v0")) << r.err;
  EXPECT_FALSE(fs::exists(dir / "config.toml"));
  fs::remove_all(dir);
}

TEST(Cli, EvalRefusesAnEndlessNumberOfEpisodes) {
  const CliRun r =
      gairl_cli({"eval", "data/demonstrators/CartPole-v1/optimal", "--episodes", "1000000000"});
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(has(r.err, "--episodes") && has(r.err, "100000")) << r.err;
}

TEST(Cli, RunErrorsNameTheSetAndARefusedRunLeavesNoFolder) {
  const fs::path dir = scratch("run");
  CliRun r = gairl_cli({"run", "--set", "alpha=-1", "--out", dir.string()});
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(has(r.err, "gairl: error: --set: alpha must be >= 0 (got -1)")) << r.err;
  r = gairl_cli({"run", "--set", "env=Nope-v0", "--out", dir.string()});
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(has(r.err, "gairl: error: --set: env = \"Nope-v0\": ")) << r.err;
  r = gairl_cli({"run", "--set", "dqn.learning_rate=inf", "--out", dir.string()});
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(has(r.err, "--set: [dqn] learning_rate must be in (0, 1] (got inf)")) << r.err;
  r = gairl_cli({"run", "--jobs", "0", "--out", dir.string()});  // threads for the agents
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(has(r.err, "--jobs: Value 0 not in range 1 to 1024")) << r.err;
  EXPECT_FALSE(fs::exists(dir));
  // Refused after the folder lock was taken (a replay log that is no feedback log): neither
  // run.lock nor stages/config.json stays.
  const fs::path bad_log = scratch("bad.jsonl");
  std::ofstream(bad_log) << "not a feedback log\n";
  r = gairl_cli({"run", "-q", "--set", "feedback.source=replay", "--set",
                 "feedback.replay_log=\"" + bad_log.string() + "\"", "--out", dir.string()});
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_FALSE(fs::exists(dir)) << "left: " << (fs::exists(dir) ? dir.string() : "");
  fs::remove(bad_log);
  fs::remove_all(dir);
}

TEST(Cli, ResumingAFinishedRunChecksItsSettingsAsForAnUnfinishedOne) {
  // A finished run folder as `gairl run` leaves it, as far as --resume reads it.
  const fs::path dir = scratch("finished");
  fs::create_directories(dir / "stages");
  std::ofstream(dir / "stages" / "config.json")
      << settings_to_json(load_gairl_config({}, {})).dump(1) << "\n";
  const nlohmann::json eval = {{"mean", 500.0}, {"std", 0.0}};
  std::ofstream(dir / "summary.json")
      << nlohmann::json{{"demonstrations", {{"mean", 271.2}, {"std", 39.1}}},
                        {"feedback", {{"events", 4000}, {"part1_events", 3214}}},
                        {"agents",
                         {{"gairl", {{"eval", eval}, {"env_steps", 110848}, {"wall_s", 44.5}}}}}}
             .dump();
  CliRun r = gairl_cli({"run", "--resume", "--out", dir.string()});
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(has(r.out, "finished already")) << r.out;
  r = gairl_cli({"run", "--resume", "--out", dir.string(), "--set", "alpha=0.5"});
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(has(r.err, "the run was started with other settings ('alpha' differs)")) << r.err;
  EXPECT_FALSE(has(r.out, "finished already")) << r.out;
  // Another task: its dataset folder is the first key that differs.
  r = gairl_cli({"run", "--resume", "--out", dir.string(), "--set", "env=MountainCar-v0"});
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(has(r.err, "the run was started with other settings ('demos' differs)")) << r.err;
  fs::remove_all(dir);
}

// A one-run sweep config over the CartPole run config.
void write_cartpole_sweep(const fs::path& file) {
  std::ofstream(file) << "name = \"clitest\"\nseeds = [0]\n[[tasks]]\nlabel = \"C\"\n"
                      << "config = \"" << fs::absolute("configs/gairl/cartpole.toml").string()
                      << "\"\n";
}

TEST(Cli, ASlurmScriptThatCannotBeWrittenLeavesNoSweepFiles) {
  const fs::path dir = scratch("sweep");
  fs::create_directories(dir);
  write_cartpole_sweep(dir / "s.toml");
  const CliRun r =
      gairl_cli({"sweep", (dir / "s.toml").string(), "--slurm",
                 (dir / "no" / "such" / "job.sh").string(), "--out", (dir / "out").string()});
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_TRUE(has(r.err, "job.sh")) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out")) << "sweep folder or sweep-*.json left";
  fs::remove_all(dir);
}

TEST(Cli, SweepSplitsItsCoresBetweenRunsAndTheirThreads) {
  const fs::path dir = scratch("sweepcores");
  fs::create_directories(dir);
  write_cartpole_sweep(dir / "s.toml");
  const std::string cfg = (dir / "s.toml").string(), out = (dir / "out").string();
  // More threads than cores: refused before anything is written.
  CliRun r = gairl_cli({"sweep", cfg, "--out", out, "--cores", "1", "--jobs", "2",
                        "--threads-per-run", "1"});
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_TRUE(has(r.err, "--jobs 2 × --threads-per-run 1 = 2 threads on 1 core")) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  // The runs' command lines carry their share (--oversubscribe lets 3 × 3 pass on any machine).
  r = gairl_cli({"sweep", cfg, "--out", out, "--dry-run", "--cores", "1", "--jobs", "3",
                 "--threads-per-run", "3", "--oversubscribe"});
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(has(r.out, "'--jobs' '3' '--out'")) << r.out;
  r = gairl_cli({"sweep", cfg, "--slurm", (dir / "job.sh").string(), "--threads-per-run", "2"});
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(has(r.err, "slurm.cpus_per_task (1")) << r.err;
  fs::remove_all(dir);
}

TEST(Cli, DemosSelectRecordsTheOptimalPolicysMeasuredReturnForTheReport) {
  // A short CartPole run that keeps its evaluation policies (its best evaluation beats random).
  const fs::path dir = scratch("select");
  CliRun r = gairl_cli({"train", "--algo", "dqn", "--config", "configs/dqn/CartPole-v1.toml",
                        "--steps", "4000", "--set", "loop.eval_freq=1000", "--set",
                        "run.save_eval_policies=true", "--out", (dir / "run").string(), "-q"});
  ASSERT_EQ(r.rc, 0) << r.err;
  r = gairl_cli({"demos", "select", (dir / "run").string(), "--fraction", "1", "--episodes", "2",
                 "--reference-episodes", "3", "--reference-seed", "7", "--out",
                 (dir / "sel").string()});
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto extra = [&](const char* quality) {
    return nlohmann::json::parse(slurp(dir / "sel" / quality / "policy.json")).at("extra");
  };
  // The record is what `gairl eval` measures over the same episodes.
  r = gairl_cli({"eval", (dir / "sel" / "optimal").string(), "--episodes", "3", "--seed", "7"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const nlohmann::json eval = nlohmann::json::parse(r.out);
  const nlohmann::json rec = extra("optimal").at("reference_eval");
  EXPECT_EQ(rec.at("episodes"), 3);
  EXPECT_EQ(rec.at("seed"), 7);
  EXPECT_EQ(rec.at("mean"), eval.at("mean"));
  EXPECT_EQ(rec.at("std"), eval.at("std"));
  EXPECT_FALSE(extra("suboptimal").contains("reference_eval"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gairl
