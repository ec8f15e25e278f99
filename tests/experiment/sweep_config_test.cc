// Sweep configs: grid expansion, stable names, overrides, profiles, and a message naming the key
// for every bad config (experiment/sweep_config.h). Also: every shipped configs/paper sweep loads.
#include "gairl/experiment/sweep_config.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "gairl/core/error.h"
#include "gairl/core/paths.h"
#include "test_dir.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::write_file;

const char* kSweep = R"(
name = "demo"
seeds = [0, 1]
set = ["eval.final_episodes=5"]
[[tasks]]
label = "C"
config = "base.toml"
qualities = ["optimal", "suboptimal"]
alphas = [0.5, 1.0]
set = ["part2.total_steps=2000"]
[[tasks]]
label = "M"
config = "base.toml"
set = ["env=\"MountainCar-v0\""]
demos = "data/demos/MountainCar-v0/{quality}"
qualities = ["suboptimal"]
[fast]
seeds = [7]
set = ["gail.total_steps=1000"]
[slurm]
mem = "1G"
)";

class SweepConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fresh_dir("cfg");
    write_file(dir_ / "base.toml", "env = \"CartPole-v1\"\n[gail]\ntotal_steps = 3000\n");
  }
  void TearDown() override { fs::remove_all(dir_); }
  SweepConfig parse(const std::string& text) { return parse_sweep_config(text, "s.toml", dir_); }
  // The ConfigError message of a bad config.
  std::string error_of(const std::string& text) {
    try {
      SweepConfig c = parse(text);
      (void)expand_sweep(c);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "(no error)";
  }
  fs::path dir_;
};

TEST_F(SweepConfigTest, ExpandsTaskQualityAlphaSeedInOrder) {
  const SweepGrid g = expand_sweep(parse(kSweep));
  // C: 2 qualities × 2 α × 2 seeds; M: 1 quality × the paper's α (1) × 2 seeds.
  ASSERT_EQ(g.runs.size(), 10u);
  EXPECT_EQ(g.out, fs::path("runs/demo"));
  EXPECT_EQ(g.runs[0].name, "C__CartPole-v1__optimal__alpha0.5__seed0");
  EXPECT_EQ(g.runs[1].name, "C__CartPole-v1__optimal__alpha0.5__seed1");
  EXPECT_EQ(g.runs[2].name, "C__CartPole-v1__optimal__alpha1__seed0");
  EXPECT_EQ(g.runs[4].name, "C__CartPole-v1__suboptimal__alpha0.5__seed0");
  EXPECT_EQ(g.runs[8].name, "M__MountainCar-v0__suboptimal__alpha1__seed0");
  EXPECT_EQ(g.runs[8].env, "MountainCar-v0");
  EXPECT_EQ(g.runs[0].dir, fs::path("runs/demo") / g.runs[0].name);
  std::set<std::string> names;
  for (const RunSpec& r : g.runs) names.insert(r.name);
  EXPECT_EQ(names.size(), g.runs.size());
}

TEST_F(SweepConfigTest, OverridesAreSweepThenTaskThenGrid) {
  const SweepGrid g = expand_sweep(parse(kSweep));
  const std::vector<std::string> want = {"eval.final_episodes=5", "part2.total_steps=2000",
                                         "seed=1", "alpha=0.5", "demo_quality=\"optimal\""};
  EXPECT_EQ(g.runs[1].overrides, want);
  EXPECT_EQ(g.runs[8].overrides.back(), "demos=\"data/demos/MountainCar-v0/suboptimal\"");
  const std::vector<std::string> args = g.runs[1].args(3);
  EXPECT_EQ(args.front(), "run");
  EXPECT_EQ(fs::path(args[1]), (dir_ / "base.toml").lexically_normal());
  EXPECT_EQ(args[args.size() - 3], "--out");
  EXPECT_EQ(args[args.size() - 2], g.runs[1].dir.string());
  EXPECT_EQ(args.back(), "--resume");  // a killed run continues where it was
  // The run's share of the sweep's cores, not gairl run's default (every core).
  EXPECT_EQ(args[args.size() - 5], "--jobs");
  EXPECT_EQ(args[args.size() - 4], "3");
  // Its identity leaves --jobs out: the same run on any number of threads.
  EXPECT_EQ(run_identity_args(g.runs[1].to_json(3)["args"]),
            run_identity_args(g.runs[1].to_json(1)["args"]));
  EXPECT_NE(g.runs[1].to_json(3)["args"], g.runs[1].to_json(1)["args"]);
  EXPECT_EQ(run_identity_args(nlohmann::json::parse(R"(["run", "c", "--jobs", "2", "--out", "d"])")),
            nlohmann::json::parse(R"(["run", "c", "--out", "d"])"));
  EXPECT_EQ(run_identity_args(nlohmann::json::parse(R"(["run", "--jobs"])")),
            nlohmann::json::parse(R"(["run", "--jobs"])"));
  EXPECT_EQ(run_identity_args(nlohmann::json("x")), nlohmann::json("x"));
}

TEST_F(SweepConfigTest, BaselinesOnceTrainsTheOtherAgentsAtThePaperAlphaOnly) {
  // C sweeps α 0.5 and 1 (CartPole's paper α); with baselines_once the α = 0.5 runs train GAIRL
  // only. M has the paper's α alone: every run is full.
  const SweepGrid plain = expand_sweep(parse(kSweep));
  for (const RunSpec& r : plain.runs) EXPECT_FALSE(r.gairl_only) << r.name;
  const SweepGrid g = expand_sweep(parse("baselines_once = true\n" + std::string(kSweep)));
  ASSERT_EQ(g.runs.size(), plain.runs.size());
  for (size_t i = 0; i < g.runs.size(); ++i) {
    const RunSpec& r = g.runs[i];
    EXPECT_EQ(r.name, plain.runs[i].name);  // the same run folders
    EXPECT_EQ(r.gairl_only, r.alpha == 0.5) << r.name;
    const std::vector<std::string> args = r.args(1);
    EXPECT_EQ(std::find(args.begin(), args.end(), "--gairl-only") != args.end(), r.gairl_only)
        << r.name;
    EXPECT_EQ(args.back(), "--resume");
    EXPECT_EQ(r.to_json(1)["gairl_only"], r.gairl_only);
  }
  EXPECT_EQ(g.meta["baselines_once"], true);
  // Without the paper's α in the list, the first α trains every agent.
  const std::string no_paper = R"(
name = "x"
baselines_once = true
alphas = [0.25, 2.0]
[[tasks]]
label = "C"
config = "base.toml"
)";
  const SweepGrid h = expand_sweep(parse(no_paper));
  ASSERT_EQ(h.runs.size(), 6u);
  for (const RunSpec& r : h.runs) EXPECT_EQ(r.gairl_only, r.alpha == 2.0) << r.name;
  EXPECT_NE(error_of("baselines_once = 1\n" + std::string(kSweep)).find("baselines_once"),
            std::string::npos);
}

TEST_F(SweepConfigTest, TasksCanBeSelectedByLabel) {
  SweepGrid g = expand_sweep(parse(kSweep));
  select_tasks(g, {"M"});
  ASSERT_EQ(g.runs.size(), 2u);
  for (const RunSpec& r : g.runs) EXPECT_EQ(r.label, "M");
  SweepGrid h = expand_sweep(parse(kSweep));
  try {
    select_tasks(h, {"C", "X"});
    ADD_FAILURE() << "unknown label accepted";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("\"X\""), std::string::npos) << m;
    EXPECT_NE(m.find("C, M"), std::string::npos) << m;
  }
  EXPECT_EQ(h.runs.size(), 10u);  // unchanged by the refused selection
}

TEST_F(SweepConfigTest, NamesAreStableAcrossExpansions) {
  const SweepGrid a = expand_sweep(parse(kSweep)), b = expand_sweep(parse(kSweep));
  for (size_t i = 0; i < a.runs.size(); ++i) EXPECT_EQ(a.runs[i].name, b.runs[i].name);
  EXPECT_EQ(run_name("HP", "Hopper-v4", "suboptimal", 0.25, 2),
            "HP__Hopper-v4__suboptimal__alpha0.25__seed2");
}

TEST_F(SweepConfigTest, FastProfileHasItsSeedsOverridesAndFolder) {
  const SweepGrid g = expand_sweep(parse(kSweep), "fast");
  ASSERT_EQ(g.runs.size(), 5u);  // one seed
  EXPECT_EQ(g.out, fs::path("runs/demo-fast"));
  EXPECT_EQ(g.runs[0].seed, 7);
  EXPECT_NE(
      std::find(g.runs[0].overrides.begin(), g.runs[0].overrides.end(), "gail.total_steps=1000"),
      g.runs[0].overrides.end());
  EXPECT_THROW(expand_sweep(parse(kSweep), "slow"), ConfigError);
}

TEST_F(SweepConfigTest, MetaListsTasksAndRuns) {
  const SweepGrid g = expand_sweep(parse(kSweep));
  EXPECT_EQ(g.meta["name"], "demo");
  EXPECT_EQ(g.meta["runs"].size(), 10u);
  EXPECT_EQ(g.meta["tasks"][1]["env"], "MountainCar-v0");
}

TEST_F(SweepConfigTest, EveryBadConfigNamesItsKey) {
  const std::string task = "[[tasks]]\nlabel = \"C\"\nconfig = \"base.toml\"\n";
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {"name = \"x\"\nseedz = [1]\n" + task, "unknown key 'seedz'"},
      {"name = \"x\"\n" + task + "labl = \"y\"\n", "[tasks[0]] unknown key 'labl'"},
      {"name = \"x\"\n" + task + "[fast]\nseed = [1]\n", "[fast] unknown key 'seed'"},
      {"name = \"x\"\n" + task + "[slurm]\nmemory = \"1G\"\n", "[slurm] unknown key 'memory'"},
      {"name = \"x\"\n" + task + "[slurm]\ncpus_per_task = 0\n", "[slurm] cpus_per_task"},
      {"name = \"x\"\nseeds = \"0\"\n" + task, "seeds"},
      {"name = \"x\"\nseeds = []\n" + task, "seeds must be a non-empty list"},
      {"name = \"x\"\nseeds = [1, 1]\n" + task, "seeds must not repeat"},
      {"name = \"x\"\nalphas = [-1.0]\n" + task, "alphas must be values >= 0"},
      {"name = \"x\"\nset = [\"novalue\"]\n" + task, "set entries must look like key=value"},
      {"name = \"x\"\nfigure = \"pie\"\n" + task, "figure must be"},
      {"name = \"x\"\nagents = [\"dqn\"]\n" + task, "agents entries must be"},
      {task, "name is required"},
      {"name = \"a b\"\n" + task, "name must be letters"},
      {"name = \"x\"\n", "tasks must list at least one task"},
      {"name = \"x\"\ntasks = 3\n", "tasks must be an array"},
      {"name = \"x\"\n[[tasks]]\nconfig = \"base.toml\"\n", "[tasks[0]] label is required"},
      {"name = \"x\"\n[[tasks]]\nlabel = \"C\"\n", "[tasks[0]] config is required"},
      {"name = \"x\"\n[[tasks]]\nlabel = \"C__D\"\nconfig = \"base.toml\"\n", "label must not"},
      {"name = \"x\"\n" + task + task, "[tasks[1]] label \"C\" is used by an earlier task"},
      {"name = \"x\"\n[[tasks]]\nlabel = \"C\"\nconfig = \"nope.toml\"\n",
       "[tasks[0]] config \"nope.toml\": no such file"},
      {"name = \"x\"\n" + task + "qualities = [\"great\"]\n", "[tasks[0]] qualities entries"},
      {"name = \"x\"\n" + task + "set = [\"dqn.batch_sise=3\"]\n",
       "[tasks[0]] config \"base.toml\""},
      {"name = \"x\"\n" + task + "set = [\"env=\\\"Pong-v5\\\"\"]\nalphas = []\n",
       "[tasks[0]] alphas"},
      {"name = \"x\"\n" + task + "optimal = 1.0\nlow = 1.0\n", "[tasks[0]] optimal"},
      {"name = \"x\"\nseeds = [0\n" + task, "s.toml:"},
  };
  for (const Case& c : cases) {
    const std::string msg = error_of(c.text);
    EXPECT_NE(msg.find("s.toml"), std::string::npos) << c.text << "\n→ " << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.text << "\n→ " << msg;
  }
}

TEST_F(SweepConfigTest, BaseConfigWithUnknownKeyIsNamed) {
  write_file(dir_ / "bad.toml", "env = \"CartPole-v1\"\n[gail]\ntotal_stepz = 3\n");
  const std::string msg =
      error_of("name = \"x\"\n[[tasks]]\nlabel = \"C\"\nconfig = \"bad.toml\"\n");
  EXPECT_NE(msg.find("bad.toml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("total_stepz"), std::string::npos) << msg;
}

// Every sweep of the paper (configs/paper/*.toml) loads and expands, full and fast.
TEST(PaperSweeps, AllLoadAndExpand) {
  const fs::path dir = find_data("configs/paper");
  int sweeps = 0;
  // Sweeps share folders (Figs. 1–9 write runs/paper/curves): a run folder that several sweeps
  // name must get the same arguments from each, or the second would find a "finished run with
  // other arguments".
  std::map<fs::path, std::pair<std::string, std::vector<std::string>>> folders;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".toml") continue;
    SCOPED_TRACE(e.path().string());
    const SweepConfig c = load_sweep_config(e.path());
    const SweepGrid full = expand_sweep(c), fast = expand_sweep(c, "fast");
    EXPECT_FALSE(full.runs.empty());
    EXPECT_FALSE(fast.runs.empty());
    EXPECT_LE(fast.runs.size(), full.runs.size());
    for (const RunSpec& r : full.runs) EXPECT_GE(r.seed, 0);
    for (const SweepGrid* g : {&full, &fast})
      for (const RunSpec& r : g->runs) {
        const auto [it, fresh] = folders.emplace(r.dir, std::pair{e.path().string(), r.args(1)});
        if (!fresh) {
          EXPECT_EQ(it->second.second, r.args(1))
              << r.dir << " also in " << it->second.first << " with other arguments";
        }
      }
    ++sweeps;
  }
  EXPECT_GE(sweeps, 9);  // Fig. 1, Figs. 2–8, Fig. 9
}

}  // namespace
}  // namespace gairl
