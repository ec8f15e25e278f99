// From a `gairl train` request to a run's settings (train_request.h), the steps every trainer
// shares: file and --set, then --env/--seed and the trainer's own flags, then the checks.
#include "gairl/rl/train_request.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "gairl/core/error.h"
#include "gairl/rl/trpo_train.h"

namespace gairl {
namespace {

struct RequestTestRun {
  std::string env;
  int64_t seed = 0;
  int64_t total_steps = 100;
  template <class V>
  void visit(V& v) {
    v("env", env);
    v("seed", seed, limits::kSeed);
    v("total_steps", total_steps, limits::kSteps);
  }
};

std::string request_error(const TrainRequest& req, const ConfigFile& doc) {
  try {
    request_settings<RequestTestRun>(req, doc, [&](RequestTestRun& c) {
      if (req.steps >= 0) c.total_steps = req.steps;
    });
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(TrainRequest, FileThenSetThenFlags) {
  TrainRequest req;
  req.overrides = {"env=CartPole-v1", "seed=4", "total_steps=70"};
  ConfigFile doc = request_config_file(req);
  RequestTestRun c = request_settings<RequestTestRun>(req, doc, [](RequestTestRun&) {});
  EXPECT_EQ(c.seed, 4);
  EXPECT_EQ(c.total_steps, 70);
  EXPECT_EQ(c.env, "CartPole-v1");
  doc = ConfigFile::parse("env = \"CartPole-v1\"\nseed = 3\n", "cfg.toml");
  req.env_id = "MountainCar-v0";
  req.seed = 9;
  req.steps = 500;
  c = request_settings<RequestTestRun>(req, doc, [&](RequestTestRun& r) {
    if (req.steps >= 0) r.total_steps = req.steps;
  });
  EXPECT_EQ(c.env, "MountainCar-v0");
  EXPECT_EQ(c.seed, 9);
  EXPECT_EQ(c.total_steps, 500);
}

TEST(TrainRequest, ErrorsNameTheFileOrTheCommandLine) {
  TrainRequest req;
  EXPECT_EQ(request_error(req, ConfigFile::parse("seed = 1\n", "cfg.toml")),
            "cfg.toml: no environment: give --env ID or env = \"ID\" in the file");
  EXPECT_EQ(request_error(req, ConfigFile()),
            "(built-in defaults): no environment: give --env ID or env = \"ID\" in the file");
  // A flag's value is checked like the file's, after it was applied.
  req.env_id = "CartPole-v1";
  req.steps = 0;
  EXPECT_EQ(request_error(req, ConfigFile()),
            "command line: total_steps must be in [1, 100000000] (got 0)");
  req.steps = -1;
  EXPECT_EQ(request_error(req, ConfigFile::parse("total_steps = 0\n", "cfg.toml")),
            "cfg.toml: total_steps must be in [1, 100000000] (got 0)");
}

// A run folder holding a killed run (its checkpoint) or a finished one is not written over, and
// --resume refuses what it cannot continue, before anything is written.
TEST(TrainRequest, NewRunFolderAndResumeRefuseWhatTheyCannotDo) {
  const std::filesystem::path root =
      std::filesystem::temp_directory_path() / "gairl_train_request_folders";
  std::filesystem::remove_all(root);
  std::filesystem::create_directories(root / "killed");
  std::ofstream(checkpoint_path(root / "killed")) << "x";
  TrainRequest req;
  req.out_dir = root / "killed";
  EXPECT_THROW(new_run_folder(req, "CartPole-v1", "trpo", 0), ConfigError);
  std::filesystem::create_directories(root / "done");
  std::ofstream(root / "done" / "summary.json") << "{}";
  std::ofstream(root / "done" / "config.toml") << "algo = \"trpo\"\n";
  req.out_dir = root / "done";
  EXPECT_THROW(new_run_folder(req, "CartPole-v1", "trpo", 0), ConfigError);
  TrainRequest resume;
  resume.resume = root / "done";
  EXPECT_THROW(read_resumed_run(resume, "f", 1), ConfigError);  // finished
  resume.resume = root / "nothing";
  EXPECT_THROW(read_resumed_run(resume, "f", 1), ConfigError);  // no config.toml
  resume.resume = root / "killed";
  resume.demos = "data/demos/x";
  EXPECT_THROW(read_resumed_run(resume, "f", 1), ConfigError);  // a flag that changes the run
  EXPECT_FALSE(std::filesystem::exists(root / "fresh"));
  std::filesystem::remove_all(root);
}

}  // namespace
}  // namespace gairl
