// [feedback]: one set of the simulated trainer's settings (SimulatedTrainerSettings), whose
// defaults are a run's as they were, whose keys reach the trainer, and whose names (source,
// delay) are parsed once and written back as the same strings.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/feedback/simulated_trainer.h"
#include "gairl/pipeline/gairl_trainer.h"

namespace gairl {
namespace {

// The trainer `gairl run` (and `gairl serve --simulated`) builds for `c`.
SimulatedTrainerConfig trainer_config(const GairlRunConfig& c) {
  std::unique_ptr<FeedbackSource> s = make_simulated_trainer(c, 0);
  const auto* t = dynamic_cast<const SimulatedTrainer*>(s.get());
  EXPECT_NE(t, nullptr);
  return t ? t->config() : SimulatedTrainerConfig{};
}

std::string feedback_set_error(const std::vector<std::string>& sets) {
  try {
    load_gairl_config({}, sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

// The [feedback] table of a default run as runs wrote it into summary.json and stages/
// config.json before the trainer's settings were folded into one struct (at 8adb1e0): the
// same keys, values and strings, so old run folders still resume.
TEST(FeedbackSettings, DefaultsAndTheirJsonAreTheRunsOfBefore) {
  const nlohmann::json j = settings_to_json(default_gairl_config().feedback);
  EXPECT_EQ(j.dump(),
            R"({"budget":4000,"delay":"uniform","expert":"","feedback_probability":0.1,)"
            R"("fps":15.0,"margin":-1.0,"max_delay":1.0,"min_delay":0.2,)"
            R"("mistake_probability":0.05,"outcome_feedback":true,"outcome_probability":1.0,)"
            R"("part1_budget":-1,"part2":true,"replay_log":"","source":"simulated",)"
            R"("train_every":200})");
  // The trainer a default run builds: these numbers, the task's margin (0: CartPole is discrete),
  // presses attributed to the judged step.
  const SimulatedTrainerConfig t = trainer_config(load_gairl_config({}, {}));
  EXPECT_EQ(t.feedback_probability, 0.1);
  EXPECT_EQ(t.mistake_probability, 0.05);
  EXPECT_EQ(t.delay, DelayKind::kUniform);
  EXPECT_EQ(t.min_delay, 0.2);
  EXPECT_EQ(t.max_delay, 1.0);
  EXPECT_EQ(t.budget, 4000);
  EXPECT_EQ(t.part1_budget, -1);
  EXPECT_EQ(t.margin, 0.0);
  EXPECT_TRUE(t.outcome_feedback);
  EXPECT_EQ(t.outcome_probability, 1.0);
  EXPECT_EQ(t.attribution, Attribution::kJudged);
}

TEST(FeedbackSettings, EveryKeyOfTheTableReachesTheTrainer) {
  const GairlRunConfig c = load_gairl_config(
      {}, {"feedback.feedback_probability=0.25", "feedback.mistake_probability=0.2",
           "feedback.delay=none", "feedback.min_delay=0.5", "feedback.max_delay=2",
           "feedback.budget=70", "feedback.part1_budget=30", "feedback.margin=0.125",
           "feedback.outcome_feedback=false", "feedback.outcome_probability=0.5"});
  const SimulatedTrainerConfig t = trainer_config(c);
  EXPECT_EQ(t.feedback_probability, 0.25);
  EXPECT_EQ(t.mistake_probability, 0.2);
  EXPECT_EQ(t.delay, DelayKind::kNone);
  EXPECT_EQ(t.min_delay, 0.5);
  EXPECT_EQ(t.max_delay, 2.0);
  EXPECT_EQ(t.budget, 70);
  EXPECT_EQ(t.part1_budget, 30);
  EXPECT_EQ(t.margin, 0.125);
  EXPECT_FALSE(t.outcome_feedback);
  EXPECT_EQ(t.outcome_probability, 0.5);
  // Written back under the same keys and names.
  const nlohmann::json j = settings_to_json(c.feedback);
  EXPECT_EQ(j["delay"], "none");
  EXPECT_EQ(j["feedback_probability"], 0.25);
}

TEST(FeedbackSettings, AContinuousTaskGetsItsDefaultMargin) {
  GairlRunConfig c = default_gairl_config();
  c.env = "Hopper-v4";
  c.feedback.expert = "data/demonstrators/Hopper-v4/optimal";
  EXPECT_EQ(trainer_config(c).margin, 0.25);
}

TEST(FeedbackSettings, NamesAreCheckedOnceWhereTheyAreRead) {
  EXPECT_EQ(feedback_set_error({"feedback.source=log"}),
            "--set: [feedback] source must be \"simulated\", \"replay\" or \"external\" (got "
            "\"log\")");
  EXPECT_EQ(feedback_set_error({"feedback.delay=gaussian"}),
            "--set: [feedback] delay must be \"none\" or \"uniform\" (got \"gaussian\")");
  EXPECT_EQ(feedback_set_error({"gail.discriminator.reward=logits"}),
            "--set: [gail.discriminator] reward must be \"paper\", \"logit\" or \"negative\" (got "
            "\"logits\"; did you mean \"logit\"?)");
  EXPECT_EQ(feedback_set_error({"dqn.loss=l2"}),
            "--set: [dqn] loss must be \"huber\" or \"mse\" (got \"l2\")");
  EXPECT_EQ(feedback_set_error({"feedback.margin=-0.5"}),
            "--set: [feedback] margin must be >= 0 (or -1: the task's default) (got -0.5)");
  // A run's resolved settings read back as they were written (what --resume compares).
  const GairlRunConfig c = load_gairl_config(
      {}, {"gail.discriminator.reward=negative", "dqn.loss=mse", "bc.continuous_loss=mse"});
  const nlohmann::json j = settings_to_json(c);
  EXPECT_EQ(j["gail"]["discriminator"]["reward"], "negative");
  EXPECT_EQ(j["dqn"]["loss"], "mse");
  EXPECT_EQ(j["bc"]["continuous_loss"], "mse");
  GairlRunConfig back = default_gairl_config();
  settings_from_json(j, back, SettingsContext{"config.json", "", nullptr});
  EXPECT_EQ(settings_to_json(back), j);
  EXPECT_EQ(back.gail.discriminator.reward, GailReward::kNegative);
}

}  // namespace
}  // namespace gairl
