#include "gairl/feedback/simulated_trainer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>

#include "gairl/core/error.h"
#include "gairl/feedback/feedback_replay.h"
#include "gairl/feedback/outcome.h"

namespace gairl {
namespace {

constexpr double kFps = 15;  // the page's default display rate

// Discrete oracle: action 1 is the expert's choice, any other is worse.
std::shared_ptr<Oracle> prefers_one() {
  return std::make_shared<ActionDistanceOracle>([](const Vec&) { return Action::discrete(1); });
}

ShownStep step_at(int64_t k, int action, int episode_len = 1000000) {
  ShownStep s;
  s.run = "r";
  s.episode = static_cast<int>(k / episode_len);
  s.step = static_cast<int>(k % episode_len);
  s.obs = Vec::Zero(4);
  s.next_obs = Vec::Zero(4);
  s.action = Action::discrete(action);
  s.shown_time = static_cast<double>(k) / kFps;
  return s;
}

// The trainer these tests were written for: an attentive person judging 0.3 of the steps (the
// run's default is 0.1), a discrete task's margin 0 (the run resolves its -1 so).
SimulatedTrainerConfig attentive() {
  SimulatedTrainerConfig c;
  c.feedback_probability = 0.3;
  c.margin = 0;
  return c;
}

// Feeds n ordinary steps (no goal, no failure) with the given action and collects the events.
std::vector<FeedbackEvent> run(SimulatedTrainer& t, int n, int action) {
  std::vector<FeedbackEvent> all;
  for (int k = 0; k < n; ++k) {
    t.observe(step_at(k, action));
    for (auto& e : t.take_feedback()) all.push_back(std::move(e));
  }
  return all;
}

// |observed - expected| within 4 binomial standard deviations.
void expect_rate(int64_t hits, int64_t trials, double p) {
  double sd = std::sqrt(p * (1 - p) / static_cast<double>(trials));
  EXPECT_NEAR(static_cast<double>(hits) / static_cast<double>(trials), p, 4 * sd)
      << hits << " of " << trials;
}

TEST(SimulatedTrainerTest, FeedbackAndMistakeRatesMatchTheKnobs) {
  for (auto [p_feedback, p_mistake] : {std::pair{0.3, 0.05}, std::pair{0.1, 0.2}}) {
    SimulatedTrainerConfig c = attentive();
    c.feedback_probability = p_feedback;
    c.mistake_probability = p_mistake;
    c.budget = -1;
    SimulatedTrainer t("CartPole-v1", prefers_one(), c, 11);
    const int n = 40000;
    // Every action is the expert's: each -1 is a mistake.
    std::vector<FeedbackEvent> events = run(t, n, 1);
    int64_t presses = t.events_used(), negative = 0;
    // A step well after the last delay lets every press arrive (it may make one more, pending).
    t.observe(step_at(n + 100, 1));
    for (auto& e : t.take_feedback()) events.push_back(e);
    for (const auto& e : events) negative += e.value < 0;
    expect_rate(presses, n, p_feedback);
    expect_rate(negative, presses, p_mistake);
    EXPECT_EQ(static_cast<int64_t>(events.size()), presses);
    EXPECT_EQ(t.pending(), t.events_used() - presses);
    EXPECT_GE(t.stats().mistakes, negative);  // the pending press may be a mistake too
    EXPECT_LE(t.stats().mistakes, negative + t.pending());
    // With the non-expert action the judgement flips: now each +1 is a mistake.
    SimulatedTrainer bad("CartPole-v1", prefers_one(), c, 12);
    std::vector<FeedbackEvent> b = run(bad, n, 0);
    int64_t positive = 0;
    for (const auto& e : b) positive += e.value > 0;
    expect_rate(positive, static_cast<int64_t>(b.size()), p_mistake);
  }
}

TEST(SimulatedTrainerTest, BudgetIsRespected) {
  SimulatedTrainerConfig c = attentive();
  c.budget = 50;
  SimulatedTrainer t("CartPole-v1", prefers_one(), c, 3);
  std::vector<FeedbackEvent> events = run(t, 2000, 1);
  t.observe(step_at(3000, 1));
  for (auto& e : t.take_feedback()) events.push_back(e);
  EXPECT_EQ(t.events_used(), 50);
  EXPECT_EQ(events.size(), 50u);
  // A failure after the budget is spent gets no -N either.
  ShownStep fail = step_at(3001, 1);
  fail.terminated = true;
  t.observe(fail);
  EXPECT_EQ(t.events_used(), 50);
  c.budget = 0;
  SimulatedTrainer none("CartPole-v1", prefers_one(), c, 3);
  EXPECT_TRUE(run(none, 500, 1).empty());
}

// part1_budget keeps the rest of the budget for Part 2: presses stop at it until start_part2(),
// then go on to the whole budget; a checkpoint keeps the part.
TEST(SimulatedTrainerTest, Part1BudgetKeepsTheRestForPart2) {
  SimulatedTrainerConfig c = attentive();
  c.budget = 50;
  c.part1_budget = 20;
  c.delay = DelayKind::kNone;
  SimulatedTrainer t("CartPole-v1", prefers_one(), c, 3);
  for (int k = 0; k < 2000; ++k) t.observe(step_at(k, 1));
  EXPECT_EQ(t.events_used(), 20);
  ShownStep fail = step_at(2000, 1);  // no -N either while Part 1's share is spent
  fail.terminated = true;
  t.observe(fail);
  EXPECT_EQ(t.events_used(), 20);
  EXPECT_EQ(t.take_feedback().size(), 20u);
  SimulatedTrainer copy("CartPole-v1", prefers_one(), c, 99);
  t.start_part2();
  copy.load_state(t.save_state(), "state");  // in Part 2, with Part 1's presses counted
  for (SimulatedTrainer* x : {&t, &copy}) {
    for (int k = 3000; k < 5000; ++k) x->observe(step_at(k, 1));
    EXPECT_EQ(x->events_used(), 50);  // the whole budget, not more
  }
  const std::vector<FeedbackEvent> a = t.take_feedback(), b = copy.take_feedback();
  ASSERT_EQ(a.size(), 30u);
  ASSERT_EQ(b.size(), 30u);
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].step_id(), b[i].step_id()) << i;
  c.part1_budget = -2;
  EXPECT_THROW(SimulatedTrainer("CartPole-v1", prefers_one(), c, 3), ConfigError);
}

TEST(SimulatedTrainerTest, DelayIsUniformAndPressesArriveWhenDue) {
  SimulatedTrainerConfig c = attentive();
  c.budget = -1;
  SimulatedTrainer t("CartPole-v1", prefers_one(), c, 5);
  std::vector<FeedbackEvent> events = run(t, 20000, 1);
  ASSERT_GT(events.size(), 1000u);
  double sum = 0;
  for (const auto& e : events) {
    double shown = e.step / kFps;  // the judged step's display time (one long episode)
    double delay = e.time_given - shown;
    EXPECT_GE(delay, 0.2 - 1e-9);
    EXPECT_LE(delay, 1.0 + 1e-9);
    sum += delay;
    // Received at the first step shown at or after the press, never before it.
    double received_shown = e.received_at.step / kFps;
    EXPECT_EQ(e.time_received, received_shown);
    EXPECT_GE(received_shown + 1e-12, e.time_given);
    EXPECT_LT((e.received_at.step - 1) / kFps, e.time_given);
    EXPECT_EQ(e.weight, 1.0);
    EXPECT_EQ(e.source, FeedbackOrigin::kSimulated);
  }
  // Mean of U[0.2, 1.0] is 0.6, sd 0.8 / sqrt(12).
  double n = static_cast<double>(events.size());
  EXPECT_NEAR(sum / n, 0.6, 4 * 0.8 / std::sqrt(12.0) / std::sqrt(n));
  // Zero delay: every press arrives at the step it judges.
  c.delay = DelayKind::kNone;
  SimulatedTrainer now("CartPole-v1", prefers_one(), c, 5);
  for (const auto& e : run(now, 1000, 1)) {
    EXPECT_EQ(e.received_at, e.step_id());
    EXPECT_EQ(e.time_given, e.time_received);
  }
}

TEST(SimulatedTrainerTest, CreditAttributionSplitsEachPressOverTheWindow) {
  SimulatedTrainerConfig c = attentive();
  c.budget = -1;
  c.attribution = Attribution::kCredit;
  SimulatedTrainer t("CartPole-v1", prefers_one(), c, 9);
  std::vector<FeedbackEvent> events = run(t, 3000, 1);
  std::map<int64_t, double> per_press;
  std::map<int64_t, int> pieces;
  for (const auto& e : events) {
    per_press[e.press] += e.weight;
    ++pieces[e.press];
    // Credited steps were shown between 0.2 s and 4 s (+ one frame) before the press.
    double shown = e.step / kFps;
    EXPECT_LE(shown, e.time_given - 0.2 + 1e-9);
    EXPECT_GE(shown, e.time_given - 4.0 - 1.0 / kFps - 1e-9);
  }
  EXPECT_EQ(static_cast<int64_t>(per_press.size()), t.stats().delivered);
  for (const auto& [press, w] : per_press) EXPECT_NEAR(w, 1.0, 1e-9) << press;
  // Away from the start, a press covers 3.8 s × 15 fps ≈ 57 steps.
  EXPECT_GE(pieces.rbegin()->second, 57);
  EXPECT_EQ(t.stats().dropped, 0);
  EXPECT_EQ(t.stats().events, static_cast<int64_t>(events.size()));
}

TEST(SimulatedTrainerTest, GoalAndFailureGivePlusMinusN) {
  SimulatedTrainerConfig c = attentive();
  c.feedback_probability = 0;  // only outcomes
  c.delay = DelayKind::kNone;
  SimulatedTrainer t("CartPole-v1", prefers_one(), c, 1);
  ShownStep fell = step_at(0, 1);
  fell.terminated = true;
  t.observe(fell);
  ShownStep held = step_at(1, 0);  // a non-expert action: the goal still wins
  held.truncated = true;
  t.observe(held);
  auto events = t.take_feedback();
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].value, -2);
  EXPECT_EQ(events[1].value, 2);
  EXPECT_EQ(t.stats().failures, 1);
  EXPECT_EQ(t.stats().goals, 1);
  EXPECT_EQ(t.stats().mistakes, 0);
  c.outcome_feedback = false;
  SimulatedTrainer quiet("CartPole-v1", prefers_one(), c, 1);
  quiet.observe(fell);
  EXPECT_TRUE(quiet.take_feedback().empty());
  // outcome_probability: a sparse watcher presses at that share of the outcomes, no others.
  c.outcome_feedback = true;
  c.outcome_probability = 0.2;
  SimulatedTrainer sparse("CartPole-v1", prefers_one(), c, 4);
  const int n = 5000;
  for (int k = 0; k < n; ++k) {
    ShownStep s = step_at(k, 1, 1);  // every step ends a one-step episode by falling
    s.terminated = true;
    sparse.observe(s);
  }
  expect_rate(sparse.stats().failures, n, 0.2);
  EXPECT_EQ(sparse.stats().presses, sparse.stats().failures);  // a missed fall gets no ±1
  c.outcome_probability = 1.5;
  EXPECT_THROW(SimulatedTrainer("CartPole-v1", prefers_one(), c, 4), ConfigError);
}

TEST(SimulatedTrainerTest, SameSeedSameEventsAndReplayMatches) {
  SimulatedTrainerConfig c = attentive();
  c.attribution = Attribution::kCredit;
  SimulatedTrainer a("CartPole-v1", prefers_one(), c, 77), b("CartPole-v1", prefers_one(), c, 77),
      other("CartPole-v1", prefers_one(), c, 78);
  std::vector<FeedbackEvent> ea = run(a, 2000, 1), eb = run(b, 2000, 1), eo = run(other, 2000, 1);
  EXPECT_EQ(ea, eb);
  EXPECT_NE(ea, eo);
  // Replaying the recorded events into a new run hands out the same events after the same
  // observe() calls.
  FeedbackReplay replay(ea);
  std::vector<FeedbackEvent> replayed;
  std::map<StepId, std::vector<FeedbackEvent>> live;  // what the trainer handed out per step
  for (const auto& e : ea) live[e.received_at].push_back(e);
  for (int k = 0; k < 2000; ++k) {
    ShownStep s = step_at(k, 1);
    replay.observe(s);
    std::vector<FeedbackEvent> got = replay.take_feedback();
    ASSERT_EQ(got, live[s.id()]) << "step " << k;
    replayed.insert(replayed.end(), got.begin(), got.end());
  }
  EXPECT_EQ(replayed, ea);
  EXPECT_EQ(replay.remaining(), 0);
}

TEST(SimulatedTrainerTest, MarginAndQAdvantage) {
  // Advantage of action a is -0.1 * a: with margin 0.25, actions 0, 1 and 2 are good, 3 is bad.
  auto q = std::make_shared<QAdvantageOracle>(
      QAdvantageOracle::from_q_values([](const Vec&) { return Vec::LinSpaced(4, 1.0f, 0.7f); }));
  EXPECT_NEAR(q->advantage(Vec::Zero(1), Action::discrete(0)), 0.0, 1e-6);
  EXPECT_NEAR(q->advantage(Vec::Zero(1), Action::discrete(3)), -0.3, 1e-6);
  EXPECT_THROW(q->advantage(Vec::Zero(1), Action::discrete(4)), InvalidAction);
  SimulatedTrainerConfig c = attentive();
  c.feedback_probability = 1;
  c.mistake_probability = 0;
  c.delay = DelayKind::kNone;
  c.margin = 0.25;
  c.budget = -1;
  SimulatedTrainer t("HalfCheetah-v4", q, c, 0);
  for (int a = 0; a < 4; ++a) {
    t.observe(step_at(a, a));
    auto e = t.take_feedback();
    ASSERT_EQ(e.size(), 1u);
    EXPECT_EQ(e[0].value, a < 3 ? 1 : -1) << a;
  }
}

TEST(SimulatedTrainerTest, BadConfigAndMisuse) {
  auto make = [](SimulatedTrainerConfig c) {
    return SimulatedTrainer("CartPole-v1", prefers_one(), c, 0);
  };
  SimulatedTrainerConfig c = attentive();
  c.feedback_probability = 1.5;
  EXPECT_THROW(make(c), ConfigError);
  c = attentive();
  c.mistake_probability = -0.1;
  EXPECT_THROW(make(c), ConfigError);
  c = attentive();
  c.max_delay = 0.1;
  EXPECT_THROW(make(c), ConfigError);
  c = attentive();
  c.budget = -2;
  EXPECT_THROW(make(c), ConfigError);
  c = attentive();
  c.margin = NAN;
  EXPECT_THROW(make(c), ConfigError);
  EXPECT_THROW(SimulatedTrainer("Pong-v5", prefers_one(), attentive(), 0), ConfigError);
  EXPECT_THROW(SimulatedTrainer("CartPole-v1", nullptr, attentive(), 0), ConfigError);
  SimulatedTrainer t = make(attentive());
  t.observe(step_at(10, 1));
  EXPECT_THROW(t.observe(step_at(9, 1)), InvalidState);  // shown times must not go back
  EXPECT_EQ(setting_from_name<DelayKind>("none"), DelayKind::kNone);
  EXPECT_EQ(attribution_from_string("credit"), Attribution::kCredit);
  EXPECT_THROW(attribution_from_string("guess"), ConfigError);
}

// One list of checks (SimulatedTrainerSettings::validate, which a run's [feedback] table also
// passes), with messages naming the field; the task's default margin (-1) must be resolved
// before a trainer is built.
TEST(SimulatedTrainerTest, ConfigErrorsNameTheField) {
  auto error = [](SimulatedTrainerConfig c) -> std::string {
    try {
      SimulatedTrainer("CartPole-v1", prefers_one(), c, 0);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "(no error)";
  };
  SimulatedTrainerConfig c = attentive();
  c.feedback_probability = 1.5;
  EXPECT_EQ(error(c), "simulated trainer: feedback_probability must be in [0, 1] (got 1.5)");
  c = attentive();
  c.min_delay = 2;
  EXPECT_EQ(error(c), "simulated trainer: min_delay must be in [0, max_delay] (got 2.0)");
  c = attentive();
  c.max_delay = INFINITY;
  EXPECT_EQ(error(c), "simulated trainer: max_delay must be a finite number (got inf)");
  c = attentive();
  c.margin = -1;
  EXPECT_EQ(error(c),
            "simulated trainer: margin must be >= 0 (the task's default, -1, is resolved before: "
            "default_judgement_margin) (got -1.0)");
  EXPECT_EQ(error(SimulatedTrainerConfig{}).find("simulated trainer: margin"), 0u);
  // The settings alone take -1 (a run's [feedback] margin); below that they do not.
  SimulatedTrainerSettings s;
  EXPECT_NO_THROW(validate_settings(s, SettingsContext{"cfg", "feedback", nullptr}));
  s.margin = -2;
  EXPECT_THROW(validate_settings(s, SettingsContext{"cfg", "feedback", nullptr}), ConfigError);
}

TEST(ActionDistanceOracleTest, ContinuousIsMinusRms) {
  ActionDistanceOracle o([](const Vec&) {
    Vec v(2);
    v << 0.5f, -0.5f;
    return Action::box(v);
  });
  Vec a(2);
  a << 0.5f, 0.5f;  // differs by 1 in one of two dimensions: RMS = sqrt(1/2)
  EXPECT_NEAR(o.advantage(Vec::Zero(3), Action::box(a)), -std::sqrt(0.5), 1e-6);
  EXPECT_THROW(o.advantage(Vec::Zero(3), Action::box(Vec::Zero(3))), InvalidAction);
  EXPECT_THROW(o.advantage(Vec::Zero(3), Action::discrete(1)), InvalidAction);
}

ShownStep terminal(bool terminated, bool truncated, std::optional<double> reward = {}) {
  ShownStep s;
  s.terminated = terminated;
  s.truncated = truncated;
  s.reward = reward;
  return s;
}

TEST(OutcomeTest, PerTaskRules) {
  EXPECT_EQ(step_outcome("CartPole-v1", terminal(true, false)), StepOutcome::kFailure);
  EXPECT_EQ(step_outcome("CartPole-v1", terminal(false, true)), StepOutcome::kGoal);
  EXPECT_EQ(step_outcome("CartPole-v1", terminal(true, true)), StepOutcome::kFailure);
  EXPECT_EQ(step_outcome("CartPole-v1", terminal(false, false)), StepOutcome::kNone);
  EXPECT_EQ(step_outcome("MountainCar-v0", terminal(true, false)), StepOutcome::kGoal);
  EXPECT_EQ(step_outcome("MountainCar-v0", terminal(false, true)), StepOutcome::kNone);
  for (const char* ll : {"LunarLander-v2", "LunarLanderContinuous-v2"}) {
    EXPECT_EQ(step_outcome(ll, terminal(true, false, 100.0)), StepOutcome::kGoal);
    EXPECT_EQ(step_outcome(ll, terminal(true, false, -100.0)), StepOutcome::kFailure);
    EXPECT_EQ(step_outcome(ll, terminal(true, false)), StepOutcome::kNone);  // no reward seen
    EXPECT_EQ(step_outcome(ll, terminal(false, true, 3.0)), StepOutcome::kNone);
  }
  EXPECT_EQ(step_outcome("InvertedDoublePendulum-v4", terminal(true, false)),
            StepOutcome::kFailure);
  EXPECT_EQ(step_outcome("Hopper-v4", terminal(true, false)), StepOutcome::kFailure);
  EXPECT_EQ(step_outcome("Hopper-v4", terminal(false, true)), StepOutcome::kNone);
  EXPECT_EQ(step_outcome("HalfCheetah-v4", terminal(false, true)), StepOutcome::kNone);
  ShownStep s = terminal(false, false);
  s.info = {{"goal", true}};
  EXPECT_EQ(step_outcome("HalfCheetah-v4", s), StepOutcome::kGoal);
  s.info = {{"failure", true}};
  EXPECT_EQ(step_outcome("MountainCar-v0", s), StepOutcome::kFailure);
  EXPECT_THROW(step_outcome("Pong-v5", s), ConfigError);
}

}  // namespace
}  // namespace gairl
