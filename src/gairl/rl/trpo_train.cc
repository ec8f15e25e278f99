// From a TrainRequest to a finished TRPO run folder, and the on-policy run recorder.
#include "gairl/rl/trpo_train.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "gairl/core/error.h"
#include "gairl/envs/registry.h"
#include "gairl/rl/tensor_file.h"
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
                                   int64_t total_steps, std::vector<std::string> columns)
    : dir_(std::move(dir)),
      algo_(std::move(algo)),
      config_(config),
      total_steps_(total_steps),
      eval_env_(make_env(env_id)),
      monitor_(dir_ / "monitor.csv", env_id),
      progress_(dir_ / "progress.csv",
                [&] {
                  std::vector<std::string> c = {
                      "time/env_steps",      "time/updates",     "time/episodes",
                      "time/wall_s",         "time/steps_per_s", "rollout/ep_rew_mean",
                      "eval/mean_reward",    "eval/std_reward",  "train/reward_mean",
                      "train/entropy",       "train/kl",         "train/surrogate_gain",
                      "train/step_fraction", "train/value_loss", "train/explained_variance"};
                  c.insert(c.end(), columns.begin(), columns.end());
                  return c;
                }()),
      line_(progress, config.progress_interval),
      next_eval_(config.eval_freq) {}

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

const EvalResult& OnPolicyRecorder::finish(const Trpo& trpo) {
  if (last_eval_step_ != trpo.total_steps()) evaluate(trpo);
  line_.update(trpo.total_steps(), total_steps_, recent_return(trpo), note_, true);
  line_.finish();
  Policy p = trpo.policy().to_policy(algo_, eval_env_->id());
  p.extra = {{"env_steps", trpo.total_steps()}, {"eval_mean", last_eval_.mean}};
  p.save(dir_ / "policy");
  return last_eval_;
}

ConfigFile load_request_config(const TrainRequest& req, const std::string& algo) {
  if (!req.resume.empty())
    throw ConfigError(
        fmt::format("--resume is not supported for {} (its runs are short; start "
                    "a new run instead)",
                    algo));
  if (req.checkpoint_every >= 0)
    throw ConfigError(fmt::format(
        "--checkpoint-every is not supported for {} (it writes no checkpoints; dqn and td3 do)",
        algo));
  return request_config_file(req);
}

fs::path make_run_dir(const TrainRequest& req, const std::string& env, const std::string& algo,
                      uint64_t seed) {
  const fs::path dir = req.out_dir.empty() ? default_run_dir(env, algo, seed) : req.out_dir;
  if (fs::exists(dir / "summary.json"))
    throw ConfigError(
        fmt::format("{} already holds a finished run; choose another --out", dir.string()));
  ensure_dir(dir);
  return dir;
}

TrainResult train_trpo(const TrainRequest& req) {
  const TrpoRunConfig cfg =
      request_settings<TrpoRunConfig>(req, load_request_config(req, "trpo"), [&](TrpoRunConfig& c) {
        if (req.steps >= 0) c.total_steps = req.steps;
      });
  std::unique_ptr<Env> env = make_env(cfg.env);
  const fs::path dir = make_run_dir(req, cfg.env, cfg.algo, static_cast<uint64_t>(cfg.seed));
  write_file_atomic(dir / "config.toml", "# Resolved configuration of this run (gairl train).\n" +
                                             settings_to_toml(cfg));

  Trpo trpo(std::move(env), cfg.trpo, static_cast<uint64_t>(cfg.seed));
  OnPolicyRecorder rec(dir, cfg.algo, cfg.env, cfg.eval, req.progress, cfg.total_steps, {});
  EnvReward reward;
  while (trpo.total_steps() < cfg.total_steps) rec.record(trpo, trpo.iterate(reward), {});
  const EvalResult& eval = rec.finish(trpo);

  RunSummary s;
  s.algo = cfg.algo;
  s.env = cfg.env;
  s.seed = static_cast<uint64_t>(cfg.seed);
  s.env_steps = trpo.total_steps();
  s.updates = trpo.updates();
  s.episodes = static_cast<int64_t>(trpo.episodes().size());
  s.wall_s = rec.wall_s();
  s.eval = eval;
  s.config = settings_to_json(cfg);
  s.extra["evaluations"] = rec.evaluations();
  s.extra["eval_wall_s"] = rec.eval_wall_s();
  s.extra["policy"] = "policy";
  s.extra["reward"] = reward.name();
  write_summary(dir, s);
  return TrainResult{dir, s.to_json()};
}

}  // namespace gairl
