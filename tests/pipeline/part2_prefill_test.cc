// part2.prefill (beside the paper's form): the GAIRL agent's replay buffer starts with the
// demonstrations' transitions (and Part 1's generator steps), which the loop relabels with the
// agent's reward when it samples them; the setting's validation; the default leaves it empty.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/envs/registry.h"
#include "gairl/pipeline/demos.h"
#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/pipeline/part2.h"
#include "tiny_run.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

// The shipped suboptimal CartPole demonstrations (their episodes mostly fall before 500 steps).
Dataset prefill_test_demos() {
  return read_demos("data/demos/CartPole-v1/suboptimal", *make_env("CartPole-v1"), 0);
}

TransitionBatch prefill_all_of(const ReplayBuffer& b) {
  std::vector<int> slots(static_cast<size_t>(b.size()));
  std::iota(slots.begin(), slots.end(), 0);
  TransitionBatch t;
  b.gather(slots, t);
  return t;
}

TEST(Part2Prefill, DemoTransitionsAreTheDemonstratedStepsWithTheirEnds) {
  const Dataset d = prefill_test_demos();
  const auto env = make_env("CartPole-v1");
  const ExpertData x = expert_data(d, *env, "test demos");
  const ReplayBuffer b = demo_transitions(d, x);
  ASSERT_EQ(b.size(), x.size());
  const TransitionBatch t = prefill_all_of(b);
  int col = 0, terminated = 0, truncated = 0;
  for (const Episode& e : d.episodes) {
    for (int k = 0; k < e.steps(); ++k, ++col) {
      EXPECT_TRUE(t.obs.col(col) == e.observations.col(k)) << col;
      EXPECT_TRUE(t.next_obs.col(col) == e.observations.col(k + 1)) << col;
      const int a = static_cast<int>(e.actions(0, k));
      EXPECT_EQ(t.actions(a, col), 1.0f) << col;
      EXPECT_EQ(t.actions.col(col).sum(), 1.0f) << col;
      EXPECT_FLOAT_EQ(t.env_reward[col], static_cast<float>(e.rewards[k])) << col;
      EXPECT_EQ(t.terminated[col], e.terminations[k]) << col;
      EXPECT_EQ(t.truncated[col], e.truncations[k]) << col;
      // Each episode ends once, at its last step.
      EXPECT_EQ(t.terminated[col] + t.truncated[col], k + 1 == e.steps() ? 1.0f : 0.0f) << col;
      terminated += t.terminated[col] != 0.0f;
      truncated += t.truncated[col] != 0.0f;
    }
  }
  EXPECT_EQ(terminated + truncated, static_cast<int>(d.episodes.size()));
  EXPECT_GT(terminated, 0);  // fallen episodes: no bootstrap from their last step
}

// A reward the test can read back: the first observation value plus the action index, recording
// every column it is asked about (what the agent learns on).
class Part2PrefillRecordingReward : public RewardModel {
 public:
  struct Column {
    std::vector<float> obs, next_obs;
    int action;
    float env_reward;
  };
  void reward(const RewardBatch& b, Vec& out) const override {
    out.resize(b.obs.cols());
    for (Eigen::Index j = 0; j < b.obs.cols(); ++j) {
      Eigen::Index a = 0;
      b.actions.col(j).maxCoeff(&a);
      seen.push_back({{b.obs.col(j).data(), b.obs.col(j).data() + b.obs.rows()},
                      {b.next_obs.col(j).data(), b.next_obs.col(j).data() + b.next_obs.rows()},
                      static_cast<int>(a),
                      b.env_reward[j]});
      out[j] = b.obs(0, j) + static_cast<float>(a);
    }
  }
  std::string name() const override { return "recording"; }
  mutable std::vector<Column> seen;
};

// The buffer's size and its first slots at Part 2's first step.
struct Part2PrefillFirstStep : LoopObserver {
  int size = -1;
  TransitionBatch first;
  void on_step(OffPolicyLoop& loop, const StepEvent& e) override {
    if (e.env_steps != 1) return;
    size = loop.buffer().size();
    if (size > 40) loop.buffer().gather({0, 40}, first);
  }
};

GairlRunConfig prefill_part2_config() {
  GairlRunConfig c = default_gairl_config();
  c.part2.total_steps = 600;
  c.part2.learning_starts = 100;
  c.part2.train_freq = 50;
  c.part2.gradient_steps = 4;
  c.dqn.buffer_size = 5000;
  c.dqn.net.hidden = {16};
  c.eval.curve_freq = 600;
  c.eval.curve_episodes = 1;
  c.eval.final_episodes = 1;
  c.eval.test_runs = 1;
  return c;
}

TEST(Part2Prefill, TheBufferStartsWithThemAndTheAgentLearnsThemOnItsReward) {
  const Dataset d = prefill_test_demos();
  const auto env = make_env("CartPole-v1");
  const ExpertData x = expert_data(d, *env, "test demos");
  const ReplayBuffer demos = demo_transitions(d, x);
  ReplayBuffer part1(40, 4, 2);  // stands for Part 1's steps: observations of 9
  const float left[2] = {1, 0};
  for (int i = 0; i < 40; ++i)
    part1.add(Vec::Constant(4, 9.0f + i), left, 1.0, Vec::Constant(4, 9.5f + i), false, false);
  const GairlRunConfig c = prefill_part2_config();
  const Part2PrefillRecordingReward reward;
  Curve curve("unused", false);
  Part2PrefillFirstStep first;
  Part2Context p{.config = c, .reward = reward, .seed = 3, .name = "gairl", .curve = curve};
  p.observers.push_back(&first);
  p.prefill = {&part1, &demos};
  const Part2Result r = run_part2(p);
  EXPECT_EQ(r.prefilled, 40 + x.size());
  EXPECT_EQ(first.size, 40 + x.size() + 1);  // then the agent's own first step
  EXPECT_FLOAT_EQ(first.first.obs(0, 0), 9.0f);  // Part 1's first, then the demonstrations
  EXPECT_TRUE(first.first.obs.col(1) == x.obs.col(0));
  // The demonstrated transitions reach the updates whole, relabelled by the agent's reward.
  std::map<std::vector<float>, int> demo_col;
  for (int j = 0; j < x.size(); ++j) demo_col[{x.obs.col(j).data(), x.obs.col(j).data() + 4}] = j;
  const TransitionBatch t = prefill_all_of(demos);
  int from_demos = 0, from_part1 = 0;
  for (const auto& s : reward.seen) {
    if (s.obs[0] >= 9.0f) ++from_part1;
    const auto it = demo_col.find(s.obs);
    if (it == demo_col.end()) continue;
    ++from_demos;
    const int j = it->second;
    EXPECT_EQ(s.action, x.action_index[static_cast<size_t>(j)]);
    EXPECT_TRUE(Eigen::Map<const Vec>(s.next_obs.data(), 4) == t.next_obs.col(j));
    EXPECT_EQ(s.env_reward, t.env_reward[j]);
  }
  EXPECT_GT(from_demos, 100);
  EXPECT_GT(from_part1, 0);
}

TEST(Part2Prefill, NoneLeavesTheBufferToTheAgentsOwnSteps) {
  const GairlRunConfig c = prefill_part2_config();
  const EnvReward reward;
  Curve curve("unused", false);
  Part2PrefillFirstStep first;
  Part2Context p{.config = c, .reward = reward, .seed = 3, .name = "gairl", .curve = curve};
  p.observers.push_back(&first);
  const Part2Result r = run_part2(p);
  EXPECT_EQ(r.prefilled, 0);
  EXPECT_EQ(first.size, 1);
}

TEST(Part2Prefill, TheSettingDefaultsToNoneAndNamesItsValues) {
  EXPECT_EQ(load_gairl_config({}, {}).part2.prefill, Part2Prefill::kNone);
  EXPECT_EQ(load_gairl_config({}, {"part2.prefill=demos"}).part2.prefill, Part2Prefill::kDemos);
  EXPECT_EQ(load_gairl_config({}, {"part2.prefill=\"demos+part1\""}).part2.prefill,
            Part2Prefill::kDemosPart1);
  try {
    load_gairl_config({}, {"part2.prefill=demo"});
    ADD_FAILURE() << "part2.prefill = demo loaded";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    for (const char* want : {"prefill", "\"none\"", "\"demos\"", "\"demos+part1\"", "demo"})
      EXPECT_NE(m.find(want), std::string::npos) << want << " in: " << m;
  }
}

// A whole run: the GAIRL agent's buffer started with every demonstrated pair and (demos+part1)
// every Part 1 step, as its summary records; Part 1 is the same either way.
TEST(Part2Prefill, ARunPrefillsTheDemonstrationsAndPart1sSteps) {
  std::vector<nlohmann::json> gairl;
  for (const char* v : {"demos", "\"demos+part1\""}) {
    std::vector<std::string> set = testing::tiny_run_settings();
    set.push_back(std::string("part2.prefill=") + v);
    const fs::path dir = fs::temp_directory_path() /
                         ("gairl_pipeline_prefill_" + std::to_string(gairl.size()) + "_" +
                          std::to_string(::getpid()));
    fs::remove_all(dir);
    GairlRunOptions o;
    o.out_dir = dir;
    o.gairl_only = true;
    const GairlRunConfig c = load_gairl_config({}, set);
    gairl.push_back(run_gairl(c, o).summary["agents"]["gairl"]);
    fs::remove_all(dir);
  }
  const GairlRunConfig c = load_gairl_config({}, testing::tiny_run_settings());
  const auto env = make_env(c.env);
  const int pairs = expert_data(read_demos(c.demos, *env, c.demo_episodes), *env, "demos").size();
  EXPECT_EQ(gairl[0]["prefilled"].get<int64_t>(), pairs);
  const int64_t part1 = gairl[1]["part1"]["env_steps"].get<int64_t>();
  EXPECT_EQ(part1, gairl[0]["part1"]["env_steps"].get<int64_t>());
  EXPECT_GT(part1, 0);
  EXPECT_EQ(gairl[1]["prefilled"].get<int64_t>(), pairs + part1);
}

}  // namespace
}  // namespace gairl
