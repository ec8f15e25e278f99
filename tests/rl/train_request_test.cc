// From a `gairl train` request to a run's settings (train_request.h), the steps every trainer
// shares: file and --set, then --env/--seed and the trainer's own flags, then the checks.
#include "gairl/rl/train_request.h"

#include <gtest/gtest.h>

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

// The trainers that write no checkpoints refuse --resume and --checkpoint-every before reading.
TEST(TrainRequest, TrpoRefusesFlagsItHasNoUseFor) {
  TrainRequest req;
  req.checkpoint_every = 10;
  EXPECT_THROW(load_request_config(req, "trpo"), ConfigError);
  req.checkpoint_every = -1;
  req.overrides = {"total_steps=5"};
  EXPECT_TRUE(load_request_config(req, "trpo").has("total_steps"));
}

}  // namespace
}  // namespace gairl
