// From a TrainRequest to a finished GAIL or BC run folder.
#include "gairl/imitation/gail_train.h"

#include <fmt/format.h>

#include <cmath>

#include "gairl/core/error.h"
#include "gairl/core/paths.h"
#include "gairl/envs/registry.h"
#include "gairl/imitation/dataset.h"
#include "gairl/rl/tensor_file.h"
#include "gairl/rl/train_request.h"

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

// File, then the command line (request_settings, with --demos and `apply`'s flags); env and
// demos are required somewhere.
template <class Cfg, class Apply>
Cfg resolve(const TrainRequest& req, const char* algo, Apply&& apply) {
  const ConfigFile doc = load_request_config(req, algo);
  Cfg cfg = request_settings<Cfg>(req, doc, [&](Cfg& c) {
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
  const GailRunConfig cfg = resolve<GailRunConfig>(req, "gail", [&](GailRunConfig& c) {
    if (req.steps >= 0) c.gail.total_steps = req.steps;
  });
  std::unique_ptr<Env> env = make_env(cfg.env);
  ExpertData expert = load_demonstrations(cfg.demos, *env, cfg.demo_episodes);
  const nlohmann::json demos = demos_json(cfg.demos, expert);
  const fs::path dir = make_run_dir(req, cfg.env, cfg.algo, static_cast<uint64_t>(cfg.seed));
  write_file_atomic(dir / "config.toml", "# Resolved configuration of this run (gairl train).\n" +
                                             settings_to_toml(cfg));

  Gail gail(std::move(env), std::move(expert), cfg.gail, static_cast<uint64_t>(cfg.seed));
  OnPolicyRecorder rec(dir, cfg.algo, cfg.env, cfg.eval, req.progress, cfg.gail.total_steps,
                       {"disc/round", "disc/expert_accuracy", "disc/generator_accuracy",
                        "disc/loss", "disc/entropy"});
  nlohmann::json rounds = nlohmann::json::array();
  nlohmann::json converged_at = nullptr;  // Part 1's stopping rule, had this been Part 1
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
    return true;
  });
  const EvalResult& eval = rec.finish(gail.generator());
  gail.discriminator().save(dir / "discriminator");

  RunSummary s;
  s.algo = cfg.algo;
  s.env = cfg.env;
  s.seed = static_cast<uint64_t>(cfg.seed);
  s.env_steps = gail.total_steps();
  s.updates = gail.generator().updates();
  s.episodes = static_cast<int64_t>(gail.generator().episodes().size());
  s.wall_s = rec.wall_s();
  s.eval = eval;
  s.config = settings_to_json(cfg);
  s.extra["evaluations"] = rec.evaluations();
  s.extra["eval_wall_s"] = rec.eval_wall_s();
  s.extra["policy"] = "policy";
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
  const BcRunConfig cfg = resolve<BcRunConfig>(req, "bc", [&](BcRunConfig&) {
    if (req.steps >= 0)
      throw ConfigError(
          "--steps does not apply to bc (it trains on the demonstrations without "
          "environment steps; see [bc] max_epochs)");
  });
  std::unique_ptr<Env> env = make_env(cfg.env);
  const ExpertData expert = load_demonstrations(cfg.demos, *env, cfg.demo_episodes);
  const fs::path dir = make_run_dir(req, cfg.env, cfg.algo, static_cast<uint64_t>(cfg.seed));
  write_file_atomic(dir / "config.toml", "# Resolved configuration of this run (gairl train).\n" +
                                             settings_to_toml(cfg));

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

}  // namespace gairl
