// From a TrainRequest to a finished TRPO run folder, and the on-policy run recorder.
#include "gairl/rl/trpo_train.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "gairl/core/error.h"
#include "gairl/envs/registry.h"
#include "gairl/rl/agent_state.h"
#include "gairl/rl/tensor_file.h"
#include "gairl/rl/train_hooks.h"
#include "gairl/rl/train_request.h"

namespace gairl {
namespace fs = std::filesystem;

void OnPolicyEvalConfig::validate(const SettingsContext& c) const {
  c.require(eval_freq >= 0, "eval_freq", ">= 0", eval_freq);
  c.require(eval_episodes > 0, "eval_episodes", "> 0", eval_episodes);
  c.require(eval_seed >= 0, "eval_seed", ">= 0", eval_seed);
  c.require(recent_episodes > 0, "recent_episodes", "> 0", recent_episodes);
  c.require(progress_interval >= 0, "progress_interval", ">= 0", progress_interval);
}

void TrpoRunConfig::validate(const SettingsContext& c) const {
  c.require(seed >= 0, "seed", ">= 0", seed);
  c.require(total_steps > 0, "total_steps", "> 0", total_steps);
  if (algo != "trpo")
    c.fail("algo", fmt::format("is \"{}\", but this file is read by the trpo trainer", algo));
}

EvalResult evaluate_stochastic(const StochasticPolicy& policy, Env& env, int episodes,
                               uint64_t seed) {
  StochasticPolicy pi = policy;  // mode() uses the policy's scratch space
  Vec raw;
  return evaluate(
      env,
      [&](const Vec& obs) {
        const int i = pi.mode(obs, raw);
        return pi.discrete() ? Action::discrete(i) : Action::box(raw);
      },
      episodes, seed);
}

OnPolicyRecorder::OnPolicyRecorder(fs::path dir, std::string algo, const std::string& env_id,
                                   const OnPolicyEvalConfig& config, bool progress,
                                   int64_t total_steps, std::vector<std::string> columns,
                                   OnPolicyRunSection checkpoints, const nlohmann::json* resumed,
                                   const std::string& source)
    : dir_(std::move(dir)),
      algo_(std::move(algo)),
      config_(config),
      total_steps_(total_steps),
      eval_env_(make_env(env_id)),
      monitor_(resumed ? MonitorCsv::resume(dir_ / "monitor.csv",
                                            json_field<uint64_t>(*resumed, "monitor_bytes", source),
                                            json_field<double>(*resumed, "monitor_t_start", source))
                       : MonitorCsv(dir_ / "monitor.csv", env_id)),
      progress_([&] {
        std::vector<std::string> c = {
            "time/env_steps",      "time/updates",     "time/episodes",
            "time/wall_s",         "time/steps_per_s", "rollout/ep_rew_mean",
            "eval/mean_reward",    "eval/std_reward",  "train/reward_mean",
            "train/entropy",       "train/kl",         "train/surrogate_gain",
            "train/step_fraction", "train/value_loss", "train/explained_variance"};
        c.insert(c.end(), columns.begin(), columns.end());
        const fs::path file = dir_ / "progress.csv";
        return resumed
                   ? ProgressCsv::resume(file, std::move(c),
                                         json_field<uint64_t>(*resumed, "progress_bytes", source))
                   : ProgressCsv(file, std::move(c));
      }()),
      line_(progress, config.progress_interval),
      checkpoints_(checkpoints),
      next_checkpoint_(checkpoints.checkpoint_freq),
      next_eval_(config.eval_freq) {
  if (resumed) restore(*resumed, source);
}

// The recorder's state as write_checkpoint saves it under "run".
void OnPolicyRecorder::restore(const nlohmann::json& r, const std::string& source) {
  wall_before_ = json_field<double>(r, "wall_s", source);
  next_checkpoint_ = json_field<int64_t>(r, "next_checkpoint", source);
  episodes_logged_ = json_field<size_t>(r, "episodes_logged", source);
  next_eval_ = json_field<int64_t>(r, "next_eval", source);
  last_eval_step_ = json_field<int64_t>(r, "last_eval_step", source);
  eval_s_ = json_field<double>(r, "eval_wall_s", source);
  best_mean_ = json_field<double>(r, "best_mean", source);
  evaluations_ = json_field<nlohmann::json>(r, "evaluations", source);
  note_ = json_field<std::string>(r, "note", source);
  const nlohmann::json e = json_field<nlohmann::json>(r, "last_eval", source);
  last_eval_.episodes = json_field<int>(e, "episodes", source);
  last_eval_.mean = json_field<double>(e, "mean", source);
  last_eval_.std = json_field<double>(e, "std", source);
  last_eval_.returns = json_field<std::vector<double>>(e, "returns", source);
  last_eval_.lengths = json_field<std::vector<int>>(e, "lengths", source);
  line_.reset_rate(last_eval_step_ < 0 ? 0 : last_eval_step_);
}

bool OnPolicyRecorder::checkpoint_due(int64_t steps) {
  const int64_t every = checkpoints_.checkpoint_freq;
  if (every <= 0 || steps < next_checkpoint_ || steps >= total_steps_) return false;
  while (next_checkpoint_ <= steps) next_checkpoint_ += every;
  return true;
}

void OnPolicyRecorder::write_checkpoint(const TensorMap& tensors, nlohmann::json state,
                                        int64_t steps) const {
  state["format"] = kOnPolicyCheckpointFormat;
  state["version"] = kOnPolicyCheckpointVersion;
  state["run"] = {{"wall_s", wall_s()},
                  {"next_checkpoint", next_checkpoint_},
                  {"episodes_logged", episodes_logged_},
                  {"next_eval", next_eval_},
                  {"last_eval_step", last_eval_step_},
                  {"eval_wall_s", eval_s_},
                  {"best_mean", best_mean_},
                  {"evaluations", evaluations_},
                  {"note", note_},
                  {"last_eval", last_eval_.to_json()},
                  {"monitor_bytes", monitor_.bytes()},
                  {"monitor_t_start", monitor_.t_start()},
                  {"progress_bytes", progress_.bytes()}};
  save_state_file(checkpoint_path(dir_), tensors, state);
  if (checkpoints_.keep_checkpoints) {
    ensure_dir(dir_ / "checkpoints");
    save_state_file(dir_ / "checkpoints" / fmt::format("step_{:09d}.safetensors", steps), tensors,
                    state);
  }
  notify_checkpoint_saved(dir_);
}

double OnPolicyRecorder::recent_return(const Trpo& trpo) const {
  const auto& eps = trpo.episodes();
  if (eps.empty()) return std::numeric_limits<double>::quiet_NaN();
  const size_t n = std::min<size_t>(eps.size(), config_.recent_episodes);
  double sum = 0;
  for (size_t i = eps.size() - n; i < eps.size(); ++i) sum += eps[i].env_return;
  return sum / static_cast<double>(n);
}

void OnPolicyRecorder::evaluate(const Trpo& trpo) {
  Stopwatch sw;
  last_eval_ = evaluate_stochastic(trpo.policy(), *eval_env_, config_.eval_episodes,
                                   static_cast<uint64_t>(config_.eval_seed));
  eval_s_ += sw.seconds();
  last_eval_step_ = trpo.total_steps();
  evaluations_.push_back(
      {{"env_steps", trpo.total_steps()}, {"mean", last_eval_.mean}, {"std", last_eval_.std}});
  if (evaluations_.size() == 1 || last_eval_.mean > best_mean_) {
    best_mean_ = last_eval_.mean;
    Policy p = trpo.policy().to_policy(algo_, eval_env_->id());
    p.extra = {{"env_steps", trpo.total_steps()}, {"eval_mean", last_eval_.mean}};
    p.save(dir_ / "best_policy");
  }
  note_ = fmt::format("eval {:.1f} ± {:.1f}", last_eval_.mean, last_eval_.std);
}

void OnPolicyRecorder::record(const Trpo& trpo, const TrpoUpdateStats& st,
                              const std::vector<double>& values) {
  const auto& eps = trpo.episodes();
  for (; episodes_logged_ < eps.size(); ++episodes_logged_)
    monitor_.add(eps[episodes_logged_].env_return, eps[episodes_logged_].length);
  const int64_t steps = trpo.total_steps();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double eval_mean = nan, eval_std = nan;
  if (config_.eval_freq > 0 && steps >= next_eval_) {
    while (next_eval_ <= steps) next_eval_ += config_.eval_freq;
    evaluate(trpo);
    eval_mean = last_eval_.mean;
    eval_std = last_eval_.std;
  }
  std::vector<double> row = {static_cast<double>(steps),
                             static_cast<double>(trpo.updates()),
                             static_cast<double>(eps.size()),
                             wall_s(),
                             line_.steps_per_second(steps),
                             recent_return(trpo),
                             eval_mean,
                             eval_std,
                             st.reward_mean,
                             st.entropy,
                             st.kl,
                             st.surrogate_gain,
                             st.step_fraction,
                             st.value_loss,
                             st.explained_variance};
  row.insert(row.end(), values.begin(), values.end());
  progress_.add(row);
  line_.update(steps, total_steps_, recent_return(trpo), note_, !std::isnan(eval_mean));
}

RunSummary OnPolicyRecorder::summary(const Trpo& trpo, const std::string& env, int64_t seed,
                                     nlohmann::json config) const {
  RunSummary s;
  s.algo = algo_;
  s.env = env;
  s.seed = static_cast<uint64_t>(seed);
  s.env_steps = trpo.total_steps();
  s.updates = trpo.updates();
  s.episodes = static_cast<int64_t>(trpo.episodes().size());
  s.wall_s = wall_s();
  s.eval = last_eval_;
  s.config = std::move(config);
  s.extra["evaluations"] = evaluations_;
  s.extra["eval_wall_s"] = eval_s_;
  s.extra["policy"] = "policy";
  return s;
}

const EvalResult& OnPolicyRecorder::finish(const Trpo& trpo) {
  if (last_eval_step_ != trpo.total_steps()) evaluate(trpo);
  line_.update(trpo.total_steps(), total_steps_, recent_return(trpo), note_, true);
  line_.finish();
  Policy p = trpo.policy().to_policy(algo_, eval_env_->id());
  p.extra = {{"env_steps", trpo.total_steps()}, {"eval_mean", last_eval_.mean}};
  p.save(dir_ / "policy");
  return last_eval_;
}

TrainResult train_trpo(const TrainRequest& req) {
  const bool resuming = !req.resume.empty();
  ResumedRun resumed;
  if (resuming)
    resumed = read_resumed_run(req, kOnPolicyCheckpointFormat, kOnPolicyCheckpointVersion);
  const TrpoRunConfig cfg = request_settings<TrpoRunConfig>(
      resuming ? TrainRequest{} : req, resuming ? resumed.doc : request_config_file(req),
      [&](TrpoRunConfig& c) {
        if (resuming) return;
        if (req.steps >= 0) c.total_steps = req.steps;
        if (req.checkpoint_every >= 0) c.run.checkpoint_freq = req.checkpoint_every;
      });
  std::unique_ptr<Env> env = make_env(cfg.env);
  const fs::path dir =
      run_folder(req, cfg.env, cfg.algo, static_cast<uint64_t>(cfg.seed), settings_to_toml(cfg));

  Trpo trpo(std::move(env), cfg.trpo, static_cast<uint64_t>(cfg.seed));
  const nlohmann::json* from = nullptr;
  if (resumed.from_checkpoint) {
    trpo.load_state(resumed.tensors, resumed.state, resumed.source);
    from = &resumed.state.at("run");
  }
  OnPolicyRecorder rec(dir, cfg.algo, cfg.env, cfg.eval, req.progress, cfg.total_steps, {}, cfg.run,
                       from, resumed.source);
  const auto checkpoint = [&] {
    TensorMap tensors;
    nlohmann::json state = nlohmann::json::object();
    trpo.save_state(tensors, state);
    rec.write_checkpoint(tensors, std::move(state), trpo.total_steps());
  };
  EnvReward reward;
  while (trpo.total_steps() < cfg.total_steps) {
    rec.record(trpo, trpo.iterate(reward), {});
    if (rec.checkpoint_due(trpo.total_steps())) checkpoint();
  }
  rec.finish(trpo);
  checkpoint();

  RunSummary s = rec.summary(trpo, cfg.env, cfg.seed, settings_to_json(cfg));
  s.extra["reward"] = reward.name();
  write_summary(dir, s);
  return TrainResult{dir, s.to_json()};
}

}  // namespace gairl
