// The two-part GAIRL trainer (paper, Algorithm 1) and the five agents one run compares:
//   Part 1  the GAIL loop (TRPO generator, discriminator D) with feedback: the feedback source
//           watches the generator's steps, H learns from B1, TRPO is shaped by c_gail + α₁·H
//           (small α₁); ends by D's 0.99/0.99 accuracy rule or the Part 1 budget.
//   Part 2  DQN (Discrete actions) or TD3 (Box) on c_gairl = c_gail + α·H with D frozen, H still
//           learning from B2 as feedback arrives on the agent's own steps.
// Agents, all from the same Part 1: gairl; gail (TRPO continues on the live c_gail);
// dqnd/td3d (c_gail only); dqnh/td3h (H only, as Part 1 left it, frozen); bc.
//
// Configuration (TOML; every key optional, unknown keys are errors naming file and key):
//   env = "CartPole-v1"   seed = 0
//   demos = ""            dataset folder; "" = the shipped data/demos/<env>/<demo_quality>;
//                         "builtin" = demonstrations of the hand-written CartPole controller
//   demo_quality = "suboptimal"   "optimal" or "suboptimal"
//   demo_episodes = 10    alpha = the task's (task_profile)   alpha1 = 0.05
//   [feedback] FeedbackSettings   [hrn] HumanRewardNetConfig   [gail] GailConfig (Part 1)
//   [part2] Part2Settings         [dqn] DqnConfig   [td3] Td3Config   [bc] BcConfig
//   [eval] PipelineEvalConfig
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gairl/core/settings.h"
#include "gairl/envs/env.h"
#include "gairl/feedback/feedback_source.h"
#include "gairl/feedback/human_reward_net.h"
#include "gairl/feedback/simulated_trainer.h"
#include "gairl/imitation/bc.h"
#include "gairl/imitation/gail.h"
#include "gairl/rl/dqn.h"
#include "gairl/rl/evaluate.h"
#include "gairl/rl/off_policy.h"
#include "gairl/rl/td3.h"

namespace gairl {

// Where a run's feedback comes from: the simulated trainer, a recorded log played back, or a
// source the caller hands the run (GairlRunOptions::source: Python's gairl.run(feedback=…)).
enum class FeedbackSourceKind { kSimulated, kReplay, kExternal };
inline SettingNames<FeedbackSourceKind> setting_names(FeedbackSourceKind) {
  static constexpr SettingName<FeedbackSourceKind> names[] = {
      {FeedbackSourceKind::kSimulated, "simulated"},
      {FeedbackSourceKind::kReplay, "replay"},
      {FeedbackSourceKind::kExternal, "external"}};
  return names;
}

// [feedback]: the feedback source's keys, then the simulated trainer's knobs, which are
// SimulatedTrainerSettings (feedback/simulated_trainer.h) as they are: listed, defaulted and
// checked there only, and handed to the trainer whole.
struct FeedbackSettings : SimulatedTrainerSettings {
  // "simulated", "replay" or "external" (only where the caller supplies the source)
  FeedbackSourceKind source = FeedbackSourceKind::kSimulated;
  std::string replay_log = "";  // source = "replay": the feedback.jsonl to play back
  // simulated: the optimal demonstrator whose judgement the trainer imitates (a policy folder;
  // "" = data/demonstrators/<env>/optimal). Discrete: its Q-values (good iff Q(s,a) is within
  // `margin` of max_b Q(s,b)); continuous: distance to its action. "controller" = the
  // hand-written CartPole-v1 controller (good iff the action is the controller's).
  std::string expert = "";
  double fps = 15;        // display rate the steps are shown at (the web page's)
  int train_every = 200;  // env steps between H updates on the feedback that arrived
  bool part2 = true;      // feedback also in Part 2 (Algorithm 1, Part 2)
  template <class V>
  void visit(V& v) {
    v("source", source);
    v("replay_log", replay_log);
    v("expert", expert);
    v("fps", fps);
    v("train_every", train_every, limits::kSteps);
    v("part2", part2);
    SimulatedTrainerSettings::visit(v);  // feedback_probability, …, outcome_probability
  }
  void validate(const SettingsContext& c) const;
};

// What the GAIRL agent's replay buffer holds before Part 2's first step: nothing (the paper's
// form), the demonstrations' transitions, or those and Part 1's generator steps. Their rewards
// are c_gairl's like every other transition's: the loop relabels each batch when it samples it.
enum class Part2Prefill { kNone, kDemos, kDemosPart1 };
inline SettingNames<Part2Prefill> setting_names(Part2Prefill) {
  static constexpr SettingName<Part2Prefill> names[] = {{Part2Prefill::kNone, "none"},
                                                        {Part2Prefill::kDemos, "demos"},
                                                        {Part2Prefill::kDemosPart1, "demos+part1"}};
  return names;
}

// [part2]: the off-policy loop's keys (OffPolicyConfig, shared with the DQND/DQNH baselines and
// GAIL's extra steps) and `prefill`, which only the GAIRL agent's buffer takes.
struct Part2Settings : OffPolicyConfig {
  Part2Prefill prefill = Part2Prefill::kNone;
  template <class V>
  void visit(V& v) {
    OffPolicyConfig::visit(v);
    v("prefill", prefill);
  }
  void validate(const SettingsContext& c) const { OffPolicyConfig::validate(c); }
};

struct PipelineEvalConfig {
  int final_episodes = 100;   // episodes of the final evaluation (the paper's metric: mean return
                              // per 100 episodes)
  int test_runs = 10;         // test runs of the final policy for its variance (paper, stability)
  int curve_episodes = 10;    // episodes per learning-curve point during training
  int64_t curve_freq = 5000;  // env steps between learning-curve points
  int64_t seed = 1'000'000;   // first evaluation episode's seed (episode i: seed + i)
  template <class V>
  void visit(V& v) {
    v("final_episodes", final_episodes, limits::kEpisodes);
    v("test_runs", test_runs, limits::kEpisodes);
    v("curve_episodes", curve_episodes, limits::kEpisodes);
    v("curve_freq", curve_freq, limits::kSteps);
    v("seed", seed, limits::kSeed);
  }
  void validate(const SettingsContext& c) const;
};

struct GairlRunConfig {
  std::string env = "CartPole-v1";  // task id
  int64_t seed = 0;                 // the run's seed: every stream is split off it
  std::string demos = "";  // dataset folder; "" = data/demos/<env>/<demo_quality> (shipped);
                           // "builtin" = the hand-written CartPole controller's
  std::string demo_quality = "suboptimal";  // optimal | suboptimal
  int demo_episodes = 10;  // the first N demonstrated episodes (paper: 10); 0 = all
  double alpha = -1;       // α of Part 2; left out: the task's (paper's learning curves)
  double alpha1 = 0.05;    // α₁ of Part 1: small, so H barely shapes TRPO (paper)
  FeedbackSettings feedback;
  HumanRewardNetConfig hrn;
  GailConfig gail;        // Part 1; gail.total_steps is Part 1's budget
  Part2Settings part2;  // Part 2 and the DQND/DQNH agents; total_steps each; also GAIL's
                        // extra TRPO steps after Part 1
  DqnConfig dqn;
  Td3Config td3;
  BcConfig bc;
  PipelineEvalConfig eval;
  template <class V>
  void visit(V& v) {
    v("env", env);
    v("seed", seed, limits::kSeed);
    v("demos", demos);
    v("demo_quality", demo_quality);
    v("demo_episodes", demo_episodes, limits::kEpisodesOrZero);
    v("alpha", alpha);
    v("alpha1", alpha1);
    v("feedback", feedback);
    v("hrn", hrn);
    v("gail", gail);
    v("part2", part2);
    v("dqn", dqn);
    v("td3", td3);
    v("bc", bc);
    v("eval", eval);
  }
  void validate(const SettingsContext& c) const;
};

// The task's α (the paper's learning curves), from its row in envs/task_profile.cc. ConfigError
// for an id without a row.
double default_alpha(const std::string& env_id);

// The built-in default (`gairl run` without a file): CartPole-v1, suboptimal demonstrations, the
// simulated trainer, budgets that finish in minutes on 2 cores.
GairlRunConfig default_gairl_config();

// Loads CONFIG (empty: the built-in default) with `--set` overrides onto default_gairl_config(),
// resolves alpha, and checks everything a run needs before it starts — env id, demonstrations
// (folder present, recorded on this env), replay log present — so a bad config fails before any
// training, with a message naming the file and the key.
GairlRunConfig load_gairl_config(const std::filesystem::path& file,
                                 const std::vector<std::string>& overrides);

// A step of the agent that learns from feedback (the generator in Part 1, the GAIRL agent in
// Part 2), as the live page shows it: `env` is after the step, so env.scene() draws it.
struct LiveStep {
  const char* phase;  // "part1" or "part2"
  int episode;        // episode index in the run (Part 2 continues Part 1's numbering)
  int step;           // 0-based step inside the episode
  const Env& env;
  double reward;  // the true reward (shown, never learnt from)
  bool terminated, truncated;
  double alpha;  // the weight of H in the reward being optimised (α₁ in Part 1, α in Part 2)
  // The reward the agent optimises for this step, c_gail + α·H (α₁ in Part 1), with D and H as
  // they are now; the live page plots it beside the true reward.
  double gairl_reward;
};

// What the learners report while the run goes, for the live page: after H learnt from feedback
// (its loss) and after each discriminator round of Part 1 (D's accuracies). A field without news
// in this report is empty.
struct LiveMetrics {
  const char* phase;                  // "part1" or "part2"
  std::optional<double> hrn_loss;     // L_hrn of H's last minibatch
  int64_t h_updates = 0;              // RMSprop steps of H driven by feedback so far
  std::optional<double> d_expert;     // D's accuracy on the demonstrations
  std::optional<double> d_generator;  // D's accuracy on the generator's pairs
};

// A learning-curve evaluation of the feedback-trained agent (its greedy policy), for the page.
struct LiveEval {
  const char* phase;  // "part1" or "part2"
  double mean_return;
  int episodes;
  int64_t env_steps;  // the part's env steps
};

// The policy the feedback-trained agent acts by now (Part 1: the generator's mode; Part 2: the
// GAIRL agent's greedy policy), a copy of its own that another thread may act with: the live
// page's session-paced display shows it.
struct LivePolicy {
  const char* phase;  // "part1" or "part2"
  ActFn act;
  int64_t env_steps;  // the part's env steps when it was taken
};

struct GairlRunOptions {
  std::filesystem::path out_dir;  // run folder; created; must not hold a feedback log already
  bool progress = false;          // a progress line per stage on stderr
  std::function<void(const std::string&)> log;  // progress sink (default: stderr)
  // Replaces config.feedback.source when set (the web page's source); must outlive the run.
  FeedbackSource* source = nullptr;
  // Called after every step of the feedback-trained agent, after the feedback source saw it.
  // The live server paces the run here (it may block: pause, frame rate).
  std::function<void(const LiveStep&)> on_step;
  // Called with H's loss after each update from feedback and with D's accuracies after each
  // Part 1 round (the live page's metrics). Runs on the training thread.
  std::function<void(const LiveMetrics&)> on_metrics;
  // Called with each learning-curve evaluation of the feedback-trained agent (training thread).
  std::function<void(const LiveEval&)> on_eval;
  // Called with a copy of the agent's current policy: at Part 1's start and after each GAIL round
  // (TRPO update), at Part 2's first step and every policy_every of its steps. Training thread.
  std::function<void(const LivePolicy&)> on_policy;
  int64_t policy_every = 500;
  // Called with H at Part 1's start and right after it learnt from feedback (training thread; H
  // may be copied).
  std::function<void(const HumanRewardNet&)> on_h;
  // Called with the discriminator D at Part 1's start and after each GAIL round (training
  // thread; D may be copied): with H, the reward the agent optimises (Part 2's c_gail is D as
  // Part 1 left it, frozen: the last one handed over).
  std::function<void(const Discriminator&)> on_d;
  // When true (the live server) only Part 1 and the GAIRL agent train: the baselines are skipped.
  bool gairl_only = false;
  // When true (the live server's session pace) the GAIRL agent's result is its best Part 2 policy
  // by the curve's evaluations, not its last (Part2Context::keep_best; its summary entry says so
  // in "kept"). `gairl run` keeps the last.
  bool keep_best_part2 = false;
  // Continue the run in out_dir (killed, or stopped by stop_after): Part 1 is computed again —
  // the same, because every stream is seeded, which is checked — and the agents whose stage
  // finished (out_dir/stages/<agent>.json) are not trained again; the feedback log is cut back
  // to Part 1's events when the GAIRL agent trains again. The settings must be the run's
  // (ConfigError naming the first key that differs). A folder without Part 1's record starts
  // afresh. Without resume a folder holding a feedback log is refused.
  bool resume = false;
  // The live server's --resume of a killed session's run in out_dir (needs `source`): the run is
  // computed again from its start (the source gives the recorded feedback again at the steps it
  // arrived at, then the page's), with the settings it was started with (ConfigError naming the
  // first key that differs); its feedback.jsonl is reopened and never cut: the events it holds
  // are checked as the run gives them again (FeedbackLog::expect_again), new ones appended.
  bool continue_live = false;
  // Ends the run with InvalidState right after this stage's record was saved ("bc", "gairl",
  // "dqnd", "td3d", "dqnh", "td3h", "gail"), or inside an agent right after its first checkpoint
  // at or past env step N ("dqnd@N", "td3d@N", "dqnh@N", "td3h@N"): the tests' stand-in for a
  // killed run.
  std::string stop_after;
  // Env steps between the checkpoints inside the DQND/TD3D and DQNH/TD3H agents' training (their
  // reward is fixed; the GAIRL agent's H and feedback, and GAIL's TRPO, resume by stage only);
  // 0 = none. A resumed run continues such an agent from its last checkpoint.
  int64_t checkpoint_every = 100'000;
  // Threads the agents after Part 1 train on (BC, GAIRL, DQND/TD3D, DQNH/TD3H, GAIL: each on
  // one thread, start to end, with its own random streams, so every file of the run is the same
  // whatever the number; only wall times differ). 1: one after the other in that order.
  // `gairl run --jobs` defaults to the cores available (pipeline/agent_jobs.h).
  int jobs = 1;
};

struct GairlRunResult {
  nlohmann::json summary;  // what summary.json holds
  std::filesystem::path run_dir;
  Vec h_params;  // H after the run (replay test compares these bitwise)
};

// --resume: ConfigError naming `what` and the first setting that differs when OUT_DIR/stages/
// config.json (a run's resolved settings; keys it lacks take their defaults) is not `config`.
// Nothing to compare (no record yet) passes.
void check_resumed_settings(const std::filesystem::path& out_dir, const GairlRunConfig& config,
                            const std::string& what);

// Trains the five agents, writes DIR/summary.json, DIR/feedback.jsonl, DIR/curves/<agent>.csv,
// DIR/stages/ (what --resume continues from) and DIR/policies/gairl.
GairlRunResult run_gairl(const GairlRunConfig& config, const GairlRunOptions& options);

// The simulated trainer of `config.feedback` for `config.env`, judging with the expert of
// [feedback] expert (the optimal demonstrator by default); ConfigError/IoError naming the
// folder when it is missing. Used by run_gairl and by `gairl serve --simulated`.
std::unique_ptr<FeedbackSource> make_simulated_trainer(const GairlRunConfig& config, uint64_t seed);

// The table of a summary: demonstrations and the five agents, mean ± std of the true return,
// env steps, wall time, feedback events.
std::string format_gairl_table(const nlohmann::json& summary);

}  // namespace gairl
