// From a TrainRequest to a finished run folder for DQN and TD3: configuration, recording
// (monitor/progress/evaluations/checkpoints), resuming and the final policy and summary.
#include "gairl/rl/off_policy_train.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <tuple>

#include "gairl/core/error.h"
#include "gairl/core/settings.h"
#include "gairl/envs/env.h"
#include "gairl/envs/registry.h"
#include "gairl/rl/agent_state.h"
#include "gairl/rl/run_output.h"
#include "gairl/rl/tensor_file.h"
#include "gairl/rl/train_hooks.h"
#include "gairl/rl/train_request.h"

namespace gairl {
namespace fs = std::filesystem;

void RunConfig::validate(const SettingsContext& c) const {
  c.require(checkpoint_freq >= 0, "checkpoint_freq", ">= 0", checkpoint_freq);
  c.require(progress_interval >= 0, "progress_interval", ">= 0", progress_interval);
}

template <class Agent>
void OffPolicyRunConfig<Agent>::validate(const SettingsContext& c) const {
  c.require(seed >= 0, "seed", ">= 0", seed);
  if (algo != Agent::kSection)
    c.fail("algo", fmt::format("is \"{}\", but this file is read by the {} trainer", algo,
                               Agent::kSection));
}
template struct OffPolicyRunConfig<DqnConfig>;
template struct OffPolicyRunConfig<Td3Config>;

int replay_capacity(int buffer_size, const OffPolicyConfig& loop) {
  return static_cast<int>(std::min<int64_t>(buffer_size, loop.total_steps + loop.train_freq));
}

namespace {
constexpr const char* kCheckpointFormat = "gairl-checkpoint";
constexpr int kCheckpointVersion = 1;

template <class Agent>
struct LearnerOf;
template <>
struct LearnerOf<DqnConfig> {
  using type = Dqn;
};
template <>
struct LearnerOf<Td3Config> {
  using type = Td3;
};

std::string step_name(int64_t steps) { return fmt::format("step_{:09d}", steps); }

void save_policy(const OffPolicyAgent& agent, const fs::path& dir) {
  const TensorMap extra = agent.extra_tensors();
  if (extra.empty())
    agent.policy().save(dir);
  else
    agent.policy().save(dir, "critic.safetensors", extra);
}

// Writes everything a run leaves behind while it trains, and its checkpoints.
class RunRecorder : public LoopObserver {
 public:
  RunRecorder(fs::path dir, const RunConfig& run, bool progress, nlohmann::json config,
              MonitorCsv monitor, ProgressCsv progress_csv)
      : dir_(std::move(dir)),
        run_(run),
        config_(std::move(config)),
        monitor_(std::move(monitor)),
        progress_csv_(std::move(progress_csv)),
        line_(progress, run.progress_interval) {}

  // State carried over from the checkpoint of a resumed run.
  void restore(const nlohmann::json& r, int64_t env_steps, const std::string& source) {
    wall_before_ = json_field<double>(r, "wall_s", source);
    evaluations_ = json_field<nlohmann::json>(r, "evaluations", source);
    best_mean_ = json_field<double>(r, "best_mean", source);
    next_checkpoint_ = json_field<int64_t>(r, "next_checkpoint", source);
    line_.reset_rate(env_steps);
  }

  void start(int64_t env_steps) {
    if (next_checkpoint_ < 0)
      next_checkpoint_ = run_.checkpoint_freq > 0 ? env_steps + run_.checkpoint_freq : -1;
  }

  double wall_s() const { return wall_before_ + clock_.seconds(); }
  const nlohmann::json& evaluations() const { return evaluations_; }

  void on_step(OffPolicyLoop& loop, const StepEvent& e) override {
    if ((e.env_steps & 63) == 0)
      line_.update(loop.env_steps(), loop.config().total_steps, loop.recent_return(), note_);
  }

  void on_episode(OffPolicyLoop&, const EpisodeEvent& e) override {
    monitor_.add(e.env_return, e.length);
  }

  void on_eval(OffPolicyLoop& loop, const EvalEvent& e) override {
    const double sps = line_.steps_per_second(e.env_steps);
    std::vector<double> row = {static_cast<double>(e.env_steps),
                               static_cast<double>(e.updates),
                               static_cast<double>(loop.episodes()),
                               wall_s(),
                               sps,
                               loop.recent_return(),
                               e.result.mean,
                               e.result.std};
    for (double s : loop.agent().take_stats()) row.push_back(s);
    progress_csv_.add(row);
    evaluations_.push_back(
        {{"env_steps", e.env_steps}, {"mean", e.result.mean}, {"std", e.result.std}});
    if (run_.save_eval_policies) save_policy(loop.agent(), dir_ / "evals" / step_name(e.env_steps));
    if (e.result.mean > best_mean_ || evaluations_.size() == 1) {
      best_mean_ = e.result.mean;
      save_policy(loop.agent(), dir_ / "best_policy");
    }
    note_ = fmt::format("eval {:.1f} ± {:.1f}", e.result.mean, e.result.std);
    line_.update(loop.env_steps(), loop.config().total_steps, loop.recent_return(), note_, true);
  }

  void after_phase(OffPolicyLoop& loop, const PhaseEvent& e) override {
    if (next_checkpoint_ >= 0 && e.env_steps >= next_checkpoint_) {
      while (next_checkpoint_ <= e.env_steps) next_checkpoint_ += run_.checkpoint_freq;
      write_checkpoint(loop);
    }
  }

  void write_checkpoint(OffPolicyLoop& loop) {
    TensorMap tensors;
    nlohmann::json state = nlohmann::json::object();
    loop.save_state(tensors, state);
    state["format"] = kCheckpointFormat;
    state["version"] = kCheckpointVersion;
    state["run"] = {{"wall_s", wall_s()},
                    {"evaluations", evaluations_},
                    {"best_mean", best_mean_},
                    {"next_checkpoint", next_checkpoint_},
                    {"monitor_bytes", monitor_.bytes()},
                    {"monitor_t_start", monitor_.t_start()},
                    {"progress_bytes", progress_csv_.bytes()}};
    save_state_file(checkpoint_path(dir_), tensors, state);
    if (run_.keep_checkpoints) {
      ensure_dir(dir_ / "checkpoints");
      save_state_file(dir_ / "checkpoints" / (step_name(loop.env_steps()) + ".safetensors"),
                      tensors, state);
    }
    notify_checkpoint_saved(dir_);
  }

  void finish() { line_.finish(); }

 private:
  fs::path dir_;
  RunConfig run_;
  nlohmann::json config_;
  MonitorCsv monitor_;
  ProgressCsv progress_csv_;
  ProgressLine line_;
  Stopwatch clock_;
  double wall_before_ = 0;
  nlohmann::json evaluations_ = nlohmann::json::array();
  double best_mean_ = -INFINITY;
  int64_t next_checkpoint_ = -1;
  std::string note_;
};

std::vector<std::string> progress_columns(const OffPolicyAgent& agent) {
  std::vector<std::string> c = {"time/env_steps",   "time/updates",     "time/episodes",
                                "time/wall_s",      "time/steps_per_s", "rollout/ep_rew_mean",
                                "eval/mean_reward", "eval/std_reward"};
  for (const std::string& s : agent.stat_names()) c.push_back(s);
  return c;
}

template <class Agent>
OffPolicyRunConfig<Agent> resolve(const TrainRequest& req, const ConfigFile& doc) {
  return request_settings<OffPolicyRunConfig<Agent>>(req, doc, [&](OffPolicyRunConfig<Agent>& c) {
    if (req.steps >= 0) c.loop.total_steps = req.steps;
    if (req.checkpoint_every >= 0) c.run.checkpoint_freq = req.checkpoint_every;
  });
}

template <class Agent>
TrainResult train(const TrainRequest& req) {
  using Learner = typename LearnerOf<Agent>::type;
  const bool resuming = !req.resume.empty();
  ResumedRun resumed;
  if (resuming) resumed = read_resumed_run(req, kCheckpointFormat, kCheckpointVersion);
  const ConfigFile doc = resuming ? resumed.doc : request_config_file(req);
  const OffPolicyRunConfig<Agent> cfg = resolve<Agent>(resuming ? TrainRequest{} : req, doc);

  // Everything the settings can make fail, before the run folder is written to.
  std::unique_ptr<Env> env = make_env(cfg.env);
  std::unique_ptr<Env> eval_env = make_env(cfg.env);
  Rng rng(static_cast<uint64_t>(cfg.seed));
  Learner agent(cfg.agent, env->observation_space(), env->action_space(), cfg.env, rng);
  ReplayBuffer buffer(replay_capacity(cfg.agent.buffer_size, cfg.loop),
                      env->observation_space().flat_dim(), env->action_space().flat_dim());
  EnvReward reward;
  OffPolicyLoop loop(cfg.loop, agent, *env, *eval_env, reward, buffer, rng);
  const fs::path dir =
      run_folder(req, cfg.env, cfg.algo, static_cast<uint64_t>(cfg.seed), settings_to_toml(cfg));

  const nlohmann::json config_json = settings_to_json(cfg);
  std::unique_ptr<RunRecorder> rec;
  if (resumed.from_checkpoint) {
    const std::string& source = resumed.source;
    const nlohmann::json& r = resumed.state.at("run");
    loop.load_state(resumed.tensors, resumed.state, source);
    rec = std::make_unique<RunRecorder>(
        dir, cfg.run, req.progress, config_json,
        MonitorCsv::resume(dir / "monitor.csv", json_field<uint64_t>(r, "monitor_bytes", source),
                           json_field<double>(r, "monitor_t_start", source)),
        ProgressCsv::resume(dir / "progress.csv", progress_columns(agent),
                            json_field<uint64_t>(r, "progress_bytes", source)));
    rec->restore(r, loop.env_steps(), source);
  } else {
    rec = std::make_unique<RunRecorder>(dir, cfg.run, req.progress, config_json,
                                        MonitorCsv(dir / "monitor.csv", cfg.env),
                                        ProgressCsv(dir / "progress.csv", progress_columns(agent)));
    loop.begin(static_cast<uint64_t>(cfg.seed));
  }
  rec->start(loop.env_steps());
  loop.add_observer(rec.get());
  loop.run();

  // The final evaluation, unless the last one was at this very step.
  const nlohmann::json& evals = rec->evaluations();
  if (evals.empty() || evals.back().at("env_steps").get<int64_t>() != loop.env_steps())
    loop.evaluate_now();
  rec->finish();
  save_policy(agent, dir / "policy");
  rec->write_checkpoint(loop);

  RunSummary s;
  s.algo = cfg.algo;
  s.env = cfg.env;
  s.seed = static_cast<uint64_t>(cfg.seed);
  s.env_steps = loop.env_steps();
  s.updates = loop.updates();
  s.episodes = loop.episodes();
  s.wall_s = rec->wall_s();
  s.eval = *loop.last_eval();
  s.config = config_json;
  s.extra["evaluations"] = rec->evaluations();
  s.extra["policy"] = "policy";
  s.extra["reward"] = reward.name();
  write_summary(dir, s);
  return TrainResult{dir, s.to_json()};
}
}  // namespace

TrainResult train_dqn(const TrainRequest& req) { return train<DqnConfig>(req); }
TrainResult train_td3(const TrainRequest& req) { return train<Td3Config>(req); }

}  // namespace gairl
