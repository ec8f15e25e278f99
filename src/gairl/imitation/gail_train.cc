// From a TrainRequest to a finished GAIL or BC run folder.
#include "gairl/imitation/gail_train.h"

#include <fmt/format.h>

#include <cmath>

#include "gairl/core/error.h"
#include "gairl/core/paths.h"
#include "gairl/envs/registry.h"
#include "gairl/imitation/dataset.h"
#include "gairl/rl/agent_state.h"
#include "gairl/rl/tensor_file.h"
#include "gairl/rl/train_request.h"
#include "gairl/rl/trainers.h"
#include "gairl/rl/trpo_train.h"

namespace gairl {
namespace fs = std::filesystem;

namespace {

template <class Cfg>
void validate_common(const Cfg& c, const SettingsContext& ctx, const char* algo) {
  ctx.require(c.seed >= 0, "seed", ">= 0", c.seed);
  ctx.require(c.demo_episodes >= 0, "demo_episodes", ">= 0", c.demo_episodes);
  if (c.algo != algo)
    ctx.fail("algo",
             fmt::format("is \"{}\", but this file is read by the {} trainer", c.algo, algo));
}

// File (the run's own config.toml when resuming), then the command line (request_settings, with
// --demos and `apply`'s flags); env and demos are required somewhere.
template <class Cfg, class Apply>
Cfg resolve(const TrainRequest& req, const ConfigFile& doc, const char* algo, Apply&& apply) {
  const bool resuming = !req.resume.empty();
  Cfg cfg = request_settings<Cfg>(resuming ? TrainRequest{} : req, doc, [&](Cfg& c) {
    if (resuming) return;
    if (!req.demos.empty()) c.demos = req.demos.string();
    apply(c);
  });
  if (cfg.demos.empty())
    throw ConfigError(
        fmt::format("{}: {} needs demonstrations: give --demos DATASET or demos = "
                    "\"DATASET\" in the file",
                    doc.name(), algo));
  return cfg;
}

nlohmann::json demos_json(const std::string& path, const ExpertData& x) {
  return {{"path", path},
          {"episodes", x.episodes},
          {"pairs", x.size()},
          {"return_mean", x.return_mean}};
}

}  // namespace

void GailRunConfig::validate(const SettingsContext& c) const { validate_common(*this, c, "gail"); }
void BcRunConfig::validate(const SettingsContext& c) const { validate_common(*this, c, "bc"); }

ExpertData load_demonstrations(const std::string& path, const Env& env, int episodes) {
  fs::path dir = path;
  if (!fs::exists(dir) && dir.is_relative()) {
    try {
      dir = find_data(path);
    } catch (const IoError&) {
      // Report the path as given: read_dataset names it.
    }
  }
  Dataset d = read_dataset(dir, env);
  if (episodes > 0 && static_cast<int>(d.episodes.size()) > episodes) d.episodes.resize(episodes);
  return expert_data(d, env, path);
}

TrainResult train_gail(const TrainRequest& req) {
  const bool resuming = !req.resume.empty();
  ResumedRun resumed;
  if (resuming)
    resumed = read_resumed_run(req, kOnPolicyCheckpointFormat, kOnPolicyCheckpointVersion);
  const GailRunConfig cfg = resolve<GailRunConfig>(
      req, resuming ? resumed.doc : request_config_file(req), "gail", [&](GailRunConfig& c) {
        if (req.steps >= 0) c.gail.total_steps = req.steps;
        if (req.checkpoint_every >= 0) c.run.checkpoint_freq = req.checkpoint_every;
      });
  std::unique_ptr<Env> env = make_env(cfg.env);
  ExpertData expert = load_demonstrations(cfg.demos, *env, cfg.demo_episodes);
  const nlohmann::json demos = demos_json(cfg.demos, expert);
  const fs::path dir =
      run_folder(req, cfg.env, cfg.algo, static_cast<uint64_t>(cfg.seed), settings_to_toml(cfg));

  Gail gail(std::move(env), std::move(expert), cfg.gail, static_cast<uint64_t>(cfg.seed));
  nlohmann::json rounds = nlohmann::json::array();
  nlohmann::json converged_at = nullptr;  // Part 1's stopping rule, had this been Part 1
  const nlohmann::json* from = nullptr;
  if (resumed.from_checkpoint) {
    gail.load_state(resumed.tensors, resumed.state, resumed.source);
    from = &resumed.state.at("run");
    rounds = json_field<nlohmann::json>(resumed.state, "gail_rounds", resumed.source);
    converged_at = json_field<nlohmann::json>(resumed.state, "gail_converged_at", resumed.source);
  }
  OnPolicyRecorder rec(dir, cfg.algo, cfg.env, cfg.eval, req.progress, cfg.gail.total_steps,
                       {"disc/round", "disc/expert_accuracy", "disc/generator_accuracy",
                        "disc/loss", "disc/entropy"},
                       cfg.run, from, resumed.source);
  const auto checkpoint = [&] {
    TensorMap tensors;
    nlohmann::json state = nlohmann::json::object();
    gail.save_state(tensors, state);
    state["gail_rounds"] = rounds;
    state["gail_converged_at"] = converged_at;
    rec.write_checkpoint(tensors, std::move(state), gail.total_steps());
  };
  gail.run([&](const GailRound& r) {
    rec.record(gail.generator(), r.last_policy_update,
               {static_cast<double>(r.round), r.accuracy.expert, r.accuracy.generator,
                r.discriminator.loss, r.discriminator.entropy});
    rounds.push_back({{"round", r.round},
                      {"env_steps", r.total_steps},
                      {"expert_accuracy", r.accuracy.expert},
                      {"generator_accuracy", r.accuracy.generator},
                      {"loss", r.discriminator.loss},
                      {"c_gail_mean", r.policy_reward_mean}});
    if (r.converged && converged_at.is_null()) converged_at = r.total_steps;
    if (rec.checkpoint_due(gail.total_steps())) checkpoint();
    return true;
  });
  rec.finish(gail.generator());
  gail.discriminator().save(dir / "discriminator");
  checkpoint();

  RunSummary s = rec.summary(gail.generator(), cfg.env, cfg.seed, settings_to_json(cfg));
  s.extra["reward"] = "c_gail";
  s.extra["demos"] = demos;
  s.extra["discriminator"] = {
      {"folder", "discriminator"},
      {"rounds", rounds},
      {"final", rounds.empty() ? nlohmann::json(nullptr) : nlohmann::json(rounds.back())},
      {"accuracies_reached_at", converged_at},
      {"stop_expert_accuracy", cfg.gail.stop_expert_accuracy},
      {"stop_generator_accuracy", cfg.gail.stop_generator_accuracy}};
  write_summary(dir, s);
  return TrainResult{dir, s.to_json()};
}

TrainResult train_bc(const TrainRequest& req) {
  // BC fits the demonstrations in seconds (no environment steps): nothing to checkpoint.
  if (!req.resume.empty())
    throw ConfigError(
        "--resume is not supported for bc (a BC run takes seconds and writes no "
        "checkpoint; start it again)");
  if (req.checkpoint_every >= 0)
    throw ConfigError(
        "--checkpoint-every is not supported for bc (it writes no checkpoints; dqn, td3, trpo and "
        "gail do)");
  const BcRunConfig cfg =
      resolve<BcRunConfig>(req, request_config_file(req), "bc", [&](BcRunConfig&) {
        if (req.steps >= 0)
          throw ConfigError(
              "--steps does not apply to bc (it trains on the demonstrations without "
              "environment steps; see [bc] max_epochs)");
      });
  std::unique_ptr<Env> env = make_env(cfg.env);
  const ExpertData expert = load_demonstrations(cfg.demos, *env, cfg.demo_episodes);
  const fs::path dir =
      run_folder(req, cfg.env, cfg.algo, static_cast<uint64_t>(cfg.seed), settings_to_toml(cfg));

  Stopwatch clock;
  MonitorCsv monitor(dir / "monitor.csv", cfg.env);  // no training episodes: header only
  ProgressCsv progress(dir / "progress.csv",
                       {"bc/epoch", "time/wall_s", "bc/train_loss", "bc/validation_loss"});
  ProgressLine line(req.progress, cfg.eval.progress_interval);
  Bc bc(env->observation_space(), env->action_space(), cfg.bc, static_cast<uint64_t>(cfg.seed));
  bc.set_epoch_hook([&](int epoch, double train_loss, double val_loss) {
    progress.add({static_cast<double>(epoch), clock.seconds(), train_loss, val_loss});
    line.update(epoch, cfg.bc.max_epochs, NAN,
                fmt::format("epoch {}  held-out loss {:.4f}", epoch, val_loss));
  });
  const BcResult r = bc.fit(expert);
  line.finish();
  const double train_s = clock.seconds();
  const EvalResult eval = evaluate_stochastic(bc.policy(), *env, cfg.eval.eval_episodes,
                                              static_cast<uint64_t>(cfg.eval.eval_seed));
  Policy p = bc.policy().to_policy(cfg.algo, cfg.env);
  p.extra = {{"eval_mean", eval.mean}, {"best_epoch", r.best_epoch}};
  p.save(dir / "policy");

  RunSummary s;
  s.algo = cfg.algo;
  s.env = cfg.env;
  s.seed = static_cast<uint64_t>(cfg.seed);
  s.env_steps = 0;
  s.updates = r.updates;
  s.episodes = 0;
  s.wall_s = train_s;
  s.eval = eval;
  s.config = settings_to_json(cfg);
  s.extra["policy"] = "policy";
  s.extra["demos"] = demos_json(cfg.demos, expert);
  s.extra["bc"] = {
      {"epochs", r.epochs},
      {"best_epoch", r.best_epoch},
      {"train_loss", r.train_loss},
      {"validation_loss", r.validation_loss},
      {"validation_accuracy",
       r.validation_accuracy < 0 ? nlohmann::json(nullptr) : nlohmann::json(r.validation_accuracy)},
      {"train_pairs", r.train_pairs},
      {"validation_pairs", r.validation_pairs}};
  write_summary(dir, s);
  return TrainResult{dir, s.to_json()};
}

void register_imitation_trainers() {
  register_trainer("trpo", "TRPO on the true reward (GAIL's generator alone)", train_trpo);
  register_trainer("gail", "GAIL: TRPO generator against a discriminator, from --demos",
                   train_gail);
  register_trainer("bc", "behavioural cloning on --demos", train_bc);
}

}  // namespace gairl
