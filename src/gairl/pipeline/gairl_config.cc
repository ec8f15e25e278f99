// GAIRL run settings: validation, the per-task α, the built-in default, and loading a config so
// that everything a run needs is checked before it starts.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "gairl/core/error.h"
#include "gairl/core/paths.h"
#include "gairl/envs/registry.h"
#include "gairl/envs/task_profile.h"
#include "gairl/feedback/feedback_event.h"
#include "gairl/feedback/feedback_replay.h"
#include "gairl/feedback/outcome.h"
#include "gairl/imitation/dataset.h"
#include "gairl/pipeline/gairl_trainer.h"

namespace gairl {

namespace fs = std::filesystem;

void FeedbackSettings::validate(const SettingsContext& c) const {
  if (source == FeedbackSourceKind::kReplay)
    c.require(!replay_log.empty(), "replay_log", "a feedback log path when source = \"replay\"",
              replay_log);
  c.require(fps > 0 && std::isfinite(fps), "fps", "> 0", fps);
  c.require(train_every >= 1, "train_every", ">= 1", train_every);
  SimulatedTrainerSettings::validate(c);
}

void PipelineEvalConfig::validate(const SettingsContext& c) const {
  c.require(final_episodes >= 1, "final_episodes", ">= 1", final_episodes);
  c.require(test_runs >= 1, "test_runs", ">= 1", test_runs);
  c.require(curve_episodes >= 1, "curve_episodes", ">= 1", curve_episodes);
  c.require(curve_freq >= 1, "curve_freq", ">= 1", curve_freq);
  c.require(seed >= 0, "seed", ">= 0", seed);
}

void GairlRunConfig::validate(const SettingsContext& c) const {
  c.require(seed >= 0, "seed", ">= 0", seed);
  c.require(demo_episodes >= 0, "demo_episodes", ">= 0", demo_episodes);
  if (demo_quality != "optimal" && demo_quality != "suboptimal")
    c.fail("demo_quality",
           fmt::format("must be \"optimal\" or \"suboptimal\" (got \"{}\")", demo_quality));
  // −1 is the "task default" marker of the built-in config; load_gairl_config refuses it when a
  // file or --set gives it.
  c.require(alpha >= 0 || alpha == -1, "alpha", ">= 0", alpha);
  c.require(std::isfinite(alpha), "alpha", "finite", alpha);
  c.require(alpha1 >= 0 && std::isfinite(alpha1), "alpha1", ">= 0", alpha1);
}

double default_alpha(const std::string& env_id) {
  return task_profile(env_id, "alpha: no task default (set alpha)").default_alpha;
}

GairlRunConfig default_gairl_config() {
  GairlRunConfig c;
  // Part 1: GAIL with the CartPole budget of a quick run (the paper's 1M is for full runs).
  c.gail.total_steps = 30'000;
  c.gail.trpo.timesteps_per_batch = 1024;
  // Part 2 and the DQN baselines: rl-baselines3-zoo's tuned CartPole-v1 DQN (configs/dqn), with
  // Double DQN, learning rate 1e-3 instead of 2.3e-3 and 80k instead of 50k steps. The zoo's
  // setting oscillates between ~120 and 500 once learnt (its final evaluation lands on either);
  // these three changes, measured on seed 0 against lr 6e-4, Double DQN at 1e-3 for 50k, and
  // 5e-4 with 64 gradient steps, were the only variant whose last evaluations stayed at 500.
  c.part2.total_steps = 80'000;
  c.part2.learning_starts = 1000;
  c.part2.train_freq = 256;
  c.part2.gradient_steps = 128;
  c.part2.eval_freq = 5000;
  c.part2.eval_episodes = 10;
  c.dqn.learning_rate = 1e-3;
  c.dqn.double_dqn = true;
  c.dqn.batch_size = 64;
  c.dqn.buffer_size = 100'000;
  c.dqn.target_update_interval = 10;
  c.dqn.exploration_fraction = 0.16;
  c.dqn.exploration_final_eps = 0.04;
  c.dqn.net.hidden = {256, 256};
  c.dqn.net.activation = Activation::kRelu;
  return c;
}

namespace {

// A relative folder: as given if it exists, else among the installed data files.
fs::path locate_data_folder(const std::string& p) {
  fs::path dir = p;
  if (!fs::exists(dir) && dir.is_relative()) {
    try {
      dir = find_data(p);
    } catch (const IoError&) {
    }
  }
  return dir;
}

// The env exists and has its row of per-task facts (N, the goal/failure rules, α, …); α left
// out becomes the task's.
void check_env_and_alpha(GairlRunConfig& c, const ConfigFile& doc, const SettingsContext& top) {
  if (doc.has("alpha") && c.alpha < 0)
    top.fail("alpha", fmt::format("must be >= 0 (got {})", c.alpha));
  try {
    (void)make_env(c.env);
    (void)task_profile(c.env);
  } catch (const ConfigError& e) {
    top.fail("env", fmt::format("= \"{}\": {}", c.env, e.what()));
  }
  if (c.alpha < 0) c.alpha = default_alpha(c.env);
}

// `demos`: the shipped dataset of `demo_quality` when empty; "builtin" only for CartPole-v1; a
// dataset folder recorded on this env otherwise.
void resolve_demos(GairlRunConfig& c, const SettingsContext& top) {
  if (c.demos.empty()) c.demos = fmt::format("data/demos/{}/{}", c.env, c.demo_quality);
  if (c.demos == "builtin") {
    if (c.env != "CartPole-v1")
      top.fail("demos",
               fmt::format("= \"builtin\": built-in demonstrations exist only for CartPole-v1; "
                           "give a dataset folder for {} (e.g. data/demos/{}/{})",
                           c.env, c.env, c.demo_quality));
    return;
  }
  const fs::path dir = locate_data_folder(c.demos);
  if (!fs::is_directory(dir))
    top.fail("demos",
             fmt::format("= \"{}\": no such dataset folder (scripts/make-demonstrators.sh makes "
                         "them)",
                         c.demos));
  DatasetInfo info;
  try {
    info = read_dataset_info(dir);
  } catch (const Error& e) {
    top.fail("demos", fmt::format("= \"{}\": {}", c.demos, e.what()));
  }
  if (info.env_id != c.env)
    top.fail("demos",
             fmt::format("= \"{}\": recorded on {}, not {} (env)", c.demos, info.env_id, c.env));
}

// [feedback]: a replay log that exists and is this env's, in order; the simulated trainer's
// expert (the optimal demonstrator by default) a policy folder, or CartPole-v1's controller.
void check_feedback_source(GairlRunConfig& c, const SettingsContext& fb) {
  if (c.feedback.source == FeedbackSourceKind::kReplay) {
    if (!fs::exists(c.feedback.replay_log))
      fb.fail("replay_log", fmt::format("= \"{}\": no such file", c.feedback.replay_log));
    try {
      (void)FeedbackReplay::from_log(c.feedback.replay_log, c.env);  // its env and order
    } catch (const Error& e) {
      fb.fail("replay_log", e.what());
    }
  }
  if (c.feedback.source != FeedbackSourceKind::kSimulated) return;
  if (c.feedback.expert.empty())
    c.feedback.expert = fmt::format("data/demonstrators/{}/optimal", c.env);
  if (c.feedback.expert == "controller") {
    if (c.env != "CartPole-v1")
      fb.fail("expert", fmt::format("= \"controller\": the hand-written controller is "
                                    "CartPole-v1's, not {}'s",
                                    c.env));
    return;
  }
  const fs::path dir = locate_data_folder(c.feedback.expert);
  if (!fs::exists(dir / "policy.json"))
    fb.fail("expert", fmt::format("= \"{}\": no policy folder there (the simulated trainer "
                                  "judges with the optimal demonstrator; "
                                  "scripts/make-demonstrators.sh makes it)",
                                  c.feedback.expert));
  c.feedback.expert = dir.string();
}

}  // namespace

GairlRunConfig load_gairl_config(const fs::path& file, const std::vector<std::string>& overrides) {
  ConfigFile doc = file.empty() ? ConfigFile() : ConfigFile::load(file);
  doc.set_all(overrides);
  GairlRunConfig c = default_gairl_config();
  doc.section("", c);
  // Messages name the file, or "--set" for a key given there.
  const SettingsContext top = doc.context();
  check_env_and_alpha(c, doc, top);
  resolve_demos(c, top);
  check_feedback_source(c, top.nested("feedback"));
  return c;
}

}  // namespace gairl
