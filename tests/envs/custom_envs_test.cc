// Environments registered at run time (envs/custom_envs.h): make_env and task_profile find a
// registered id after the built-in table, the registration ends with its object, and bad ids,
// built-in ids and duplicates are refused with a ConfigError naming the id.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "gairl/core/error.h"
#include "gairl/envs/custom_envs.h"
#include "gairl/envs/registry.h"
#include "gairl/envs/task_profile.h"

namespace gairl {
namespace {

// One cell to the goal: any action ends the episode with reward 1.
class OneStepEnv final : public Env {
 public:
  explicit OneStepEnv(const std::string& id)
      : Env({id, 0, 0}, Space::box(1, 0.f, 1.f), Space::discrete(2)) {}
  Scene scene() const override { return Scene(); }

 protected:
  Vec reset_impl() override { return Vec::Zero(1); }
  StepResult step_impl(const Action&) override {
    StepResult r;
    r.obs = Vec::Ones(1);
    r.reward = 1;
    r.terminated = true;
    return r;
  }
};

TaskProfile custom_env_test_profile(const std::string& id) {
  TaskProfile p;
  p.id = id;
  p.feedback_scale = 3;
  p.default_alpha = 0.5;
  return p;
}

TEST(CustomEnvs, RegisteredIdIsMadeAndHasItsProfileUntilTheRegistrationEnds) {
  int made = 0;
  {
    CustomEnvRegistration reg(custom_env_test_profile("OneStep-v0"), [&made] {
      ++made;
      return std::unique_ptr<Env>(std::make_unique<OneStepEnv>("OneStep-v0"));
    });
    std::unique_ptr<Env> a = make_env("OneStep-v0"), b = make_env("OneStep-v0");
    EXPECT_EQ(made, 2);  // a fresh environment per call
    EXPECT_NE(a.get(), b.get());
    a->reset(0);
    EXPECT_EQ(a->step(Action::discrete(1)).reward, 1);
    EXPECT_EQ(task_profile("OneStep-v0").feedback_scale, 3);
    EXPECT_EQ(task_profile("OneStep-v0").default_alpha, 0.5);
    EXPECT_THROW(make_env("OneStep-v0", {{"reward", "paper"}}), ConfigError);  // no options
    // The built-in ids are untouched.
    EXPECT_EQ(make_env("CartPole-v1")->id(), "CartPole-v1");
    EXPECT_EQ(find_task_profile("CartPole-v1")->feedback_scale, 2);
  }
  EXPECT_EQ(find_task_profile("OneStep-v0"), nullptr);
  EXPECT_THROW(make_env("OneStep-v0"), ConfigError);
}

void expect_custom_env_refused(const std::string& id, const std::string& words) {
  try {
    CustomEnvRegistration reg(custom_env_test_profile(id),
                              [id] { return std::unique_ptr<Env>(std::make_unique<OneStepEnv>(id)); });
    FAIL() << "registered '" << id << "'";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(CustomEnvs, BadBuiltInAndDuplicateIdsAreRefused) {
  expect_custom_env_refused("CartPole-v1", "'CartPole-v1' is a built-in task's");
  expect_custom_env_refused("runs/../x", "'runs/../x': expected 1 to 64 letters");
  expect_custom_env_refused("", "expected 1 to 64 letters");
  expect_custom_env_refused(std::string(65, 'a'), "expected 1 to 64 letters");
  CustomEnvRegistration first(custom_env_test_profile("Twice-v0"), [] {
    return std::unique_ptr<Env>(std::make_unique<OneStepEnv>("Twice-v0"));
  });
  expect_custom_env_refused("Twice-v0", "'Twice-v0' is registered already");
  EXPECT_NE(find_task_profile("Twice-v0"), nullptr);  // the refused one removed nothing
  EXPECT_THROW(CustomEnvRegistration(custom_env_test_profile("NoFactory-v0"), nullptr), ConfigError);
}

}  // namespace
}  // namespace gairl
