// The report's built-in normalisation references: the tasks' rows in envs/task_profile.cc with
// the optimal demonstrators' measured returns read from their shipped policy.json.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/core/paths.h"
#include "gairl/envs/task_profile.h"
#include "gairl/experiment/report.h"
#include "test_dir.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

// The shipped record itself, read here without the code under test.
nlohmann::json shipped_reference_eval(const std::string& env) {
  const fs::path file =
      find_data("data/demonstrators/" + env + "/optimal") / "policy.json";
  return read_json_file(file).at("extra").at("reference_eval");
}

TEST(ReportReferenceTest, DemonstratorReferencesAreTheShippedMeasuredReturns) {
  int demonstrators = 0;
  for (const TaskProfile& p : task_profiles()) {
    if (p.reference.kind != ReferenceKind::kDemonstrator) continue;
    SCOPED_TRACE(p.id);
    ++demonstrators;
    const nlohmann::json rec = shipped_reference_eval(p.id);
    const TaskReference r = builtin_reference(p.id);
    EXPECT_EQ(r.optimal, rec.at("mean").get<double>());
    EXPECT_EQ(r.low, p.reference.low);
    EXPECT_EQ(r.optimal_variance, -1);
    // docs/reproduction.md's protocol: 100 episodes from seed 4000000.
    EXPECT_EQ(rec.at("episodes"), 100);
    EXPECT_EQ(rec.at("seed"), 4'000'000);
    const DemonstratorReturn d = demonstrator_return(p.id);
    EXPECT_EQ(d.mean, r.optimal);
    EXPECT_EQ(d.std, rec.at("std").get<double>());
    EXPECT_EQ(d.episodes, 100);
    EXPECT_EQ(d.seed, 4'000'000u);
    EXPECT_NE(r.source.find(fmt::format("{:.1f} ± {:.1f} over 100 episodes", d.mean, d.std)),
              std::string::npos)
        << r.source;
    EXPECT_EQ(r.source.find("{}"), std::string::npos) << r.source;
  }
  EXPECT_EQ(demonstrators, 4);  // MountainCar, LunarLander, InvertedDoublePendulum, HalfCheetah
  EXPECT_EQ(builtin_reference("MountainCar-v0").low, -200);
}

TEST(ReportReferenceTest, FixedReferencesQuoteTheDemonstratorsRecordWhereTheirNoteAsks) {
  const TaskReference hopper = builtin_reference("Hopper-v4");
  EXPECT_EQ(hopper.optimal, 3800);
  const nlohmann::json hop = shipped_reference_eval("Hopper-v4");
  EXPECT_NE(hopper.source.find(fmt::format("the shipped demonstrator scores {:.1f} ± {:.1f} over "
                                           "100 episodes)",
                                           hop.at("mean").get<double>(),
                                           hop.at("std").get<double>())),
            std::string::npos)
      << hopper.source;
  const TaskReference cartpole = builtin_reference("CartPole-v1");
  EXPECT_EQ(cartpole.optimal, 500);  // the maximum return, not the demonstrator's
  EXPECT_EQ(cartpole.optimal_variance, 0);
  EXPECT_EQ(cartpole.source.rfind("maximum return (500 steps); the optimal DQN demonstrator scores ",
                                  0),
            0u)
      << cartpole.source;
  // No demonstrator is shipped for the continuous lander; none is read.
  EXPECT_EQ(builtin_reference("LunarLanderContinuous-v2").optimal, 200);
  EXPECT_EQ(builtin_reference("LunarLanderContinuous-v2").source,
            "Gymnasium reward_threshold 200 (stand-in)");
  EXPECT_THROW(builtin_reference("Pong-v5"), ConfigError);
}

// Points GAIRL_DATA_DIR at a data root for the life of the object.
class ScopedDataDir {
 public:
  explicit ScopedDataDir(const fs::path& root) {
    if (const char* had = std::getenv("GAIRL_DATA_DIR")) before_ = had;
    ::setenv("GAIRL_DATA_DIR", root.c_str(), 1);
  }
  ~ScopedDataDir() {
    if (before_.empty())
      ::unsetenv("GAIRL_DATA_DIR");
    else
      ::setenv("GAIRL_DATA_DIR", before_.c_str(), 1);
  }

 private:
  std::string before_;
};

TEST(ReportReferenceTest, AMissingOrBadRecordIsAnIoErrorNamingTheFile) {
  const fs::path root = testing::fresh_dir("report-reference");
  const fs::path file = root / "data/demonstrators/LunarLander-v2/optimal/policy.json";
  ScopedDataDir data(root);
  auto expect_io_error = [&](const std::string& policy_json, const std::string& part) {
    testing::write_file(file, policy_json);
    try {
      builtin_reference("LunarLander-v2");
      ADD_FAILURE() << "no error for " << policy_json;
    } catch (const IoError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind(file.string() + ": ", 0), 0u) << msg;
      EXPECT_NE(msg.find(part), std::string::npos) << msg;
    }
  };
  expect_io_error(R"({"extra": {"quality": "optimal"}})", "no extra.reference_eval");
  expect_io_error(R"({"env_id": "LunarLander-v2"})", "no extra.reference_eval");
  expect_io_error(R"({"extra": {"reference_eval": {"episodes": 100, "seed": 1, "std": 1}}})",
                  "extra.reference_eval.mean must be a finite number (got nothing)");
  expect_io_error(
      R"({"extra": {"reference_eval": {"episodes": 0, "seed": 1, "mean": 1, "std": 1}}})",
      "episodes >= 1");
  testing::write_file(
      file, R"({"extra": {"reference_eval": {"episodes": 3, "seed": 7, "mean": 12.5, "std": 2}}})");
  const TaskReference r = builtin_reference("LunarLander-v2");
  EXPECT_EQ(r.optimal, 12.5);
  EXPECT_NE(r.source.find("12.5 ± 2.0 over 3 episodes"), std::string::npos) << r.source;
  fs::remove_all(root);
}

TEST(ReportReferenceTest, ASweepsOwnOptimumNeedsNoDemonstratorRecord) {
  // The record is read only where the built-in reference is used: a sweep that gives the task's
  // `optimal` reports it even when the demonstrator's folder lacks the record.
  const fs::path root = testing::fresh_dir("sweep-optimum");
  testing::write_file(root / "data/demonstrators/LunarLander-v2/optimal/policy.json", "{}");
  testing::write_file(root / "runs/sweep-x.json",
                      R"({"tasks": [{"label": "LL", "env": "LunarLander-v2", "optimal": 250},
                                   {"label": "MC", "env": "MountainCar-v0", "optimal": -90}]})");
  testing::write_file(root / "runs/LL__s0/summary.json",
                      R"({"env": "LunarLander-v2", "seed": 0, "agents": {}})");
  ScopedDataDir data(root);
  const LoadedResults loaded = load_results({root / "runs"});
  EXPECT_EQ(loaded.references.at("LL").optimal, 250);
  EXPECT_EQ(loaded.references.at("LL").low, 0);
  EXPECT_EQ(loaded.references.at("MC").low, -200);  // the task's low stays with its optimum
  EXPECT_THROW(builtin_reference("LunarLander-v2"), IoError);
  fs::remove_all(root);
}

}  // namespace
}  // namespace gairl
