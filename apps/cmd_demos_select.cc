// gairl demos select: picks the demonstrators of a training run that saved its evaluation
// policies (run.save_eval_policies = true):
//   optimal    = the policy of the best evaluation (the run's best_policy/),
//   suboptimal = the policy of the evaluation with the highest normalised return
//                (mean − random) / (best − random) that does not exceed --fraction (default
//                0.6; the earliest on ties). Learning curves jump (InvertedDoublePendulum goes
//                from 0.13 to 0.90 between two evaluations), so "the first that reaches 0.6"
//                or "the closest to 0.6" can pick a policy that is as good as the optimal one,
// where "random" is the mean return of uniformly random actions over the same evaluation
// episodes, so the rule also works for tasks with negative returns. Each is re-evaluated over
// --episodes seeded episodes and written with extra.quality and the figures to OUT/optimal and
// OUT/suboptimal; the optimal one also with extra.reference_eval, its return over
// --reference-episodes (100) episodes from --reference-seed (4000000), which `gairl report`
// normalises by. One JSON line per policy.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>

#include "apps/command.h"
#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/envs/env.h"
#include "gairl/envs/registry.h"
#include "gairl/rl/evaluate.h"
#include "gairl/rl/policy.h"
#include "gairl/rl/tensor_file.h"

namespace gairl::app {
namespace {
namespace fs = std::filesystem;

struct SelectArgs {
  std::string run_dir;
  std::string out;
  double fraction = 0.6;
  int episodes = 20;
  uint64_t seed = 2'000'000;
  // The optimal policy's measured return, which `gairl report` normalises by
  // (extra.reference_eval; docs/reproduction.md "Optimal").
  int reference_episodes = 100;
  uint64_t reference_seed = 4'000'000;
};

void copy_policy(const fs::path& from, const fs::path& to, const std::string& quality,
                 const nlohmann::json& facts, const nlohmann::json& reference) {
  Policy p = Policy::load(from);
  p.extra["quality"] = quality;
  p.extra["selection"] = facts;
  if (!reference.is_null()) p.extra["reference_eval"] = reference;
  TensorMap critic;
  if (fs::exists(from / "critic.safetensors"))
    critic = load_tensor_file(from / "critic.safetensors").first;
  fs::remove_all(to);
  if (critic.empty())
    p.save(to);
  else
    p.save(to, "critic.safetensors", critic);
}

// The mean return of uniformly random actions over the run's own evaluation episodes.
double random_actions_mean(const std::string& env_id, int n, uint64_t eval_seed) {
  std::unique_ptr<Env> env = make_env(env_id);
  Rng rng(0);
  const Space& as = env->action_space();
  const EvalResult random = evaluate(
      *env,
      [&](const Vec&) {
        if (as.is_discrete()) return Action::discrete(rng.integer(as.n()));
        Vec v(as.dim());
        for (int i = 0; i < v.size(); ++i) v[i] = float(rng.uniform(as.low()[i], as.high()[i]));
        return Action::box(std::move(v));
      },
      n, eval_seed);
  return random.mean;
}

// A demonstrator picked from the run: its folder and the evaluation it was picked by.
struct SelectPick {
  std::string quality;
  fs::path from;
  int64_t step;
  double train_eval_mean;
};

// The best evaluation (the first of equals): the run's best_policy/.
SelectPick optimal_pick(const nlohmann::json& evals, const fs::path& run) {
  double best = -INFINITY;
  int64_t best_step = 0;
  for (const auto& e : evals)
    if (e.at("mean").get<double>() > best) {
      best = e.at("mean").get<double>();
      best_step = e.at("env_steps").get<int64_t>();
    }
  return SelectPick{"optimal", run / "best_policy", best_step, best};
}

// The evaluation with the highest normalised return not above the fraction (the earliest on
// ties), from its saved evaluation policy.
SelectPick suboptimal_pick(const nlohmann::json& evals, const SelectArgs& a, double random_mean,
                           double best) {
  const double span = best - random_mean;
  int64_t sub_step = -1;
  double sub_mean = 0, sub_norm = -INFINITY;
  for (const auto& e : evals) {
    const double m = e.at("mean").get<double>();
    const double norm = span > 0 ? (m - random_mean) / span : INFINITY;
    if (norm <= a.fraction && norm > sub_norm) {
      sub_norm = norm;
      sub_step = e.at("env_steps").get<int64_t>();
      sub_mean = m;
    }
  }
  if (sub_step < 0)
    throw IoError(
        fmt::format("{}: no evaluation at or below the fraction {} (random {:.1f}, "
                    "best {:.1f})",
                    a.run_dir, a.fraction, random_mean, best));
  const fs::path sub_dir = fs::path(a.run_dir) / "evals" / fmt::format("step_{:09d}", sub_step);
  if (!fs::exists(sub_dir))
    throw IoError(
        fmt::format("{}: missing; train with --set run.save_eval_policies=true", sub_dir.string()));
  return SelectPick{"suboptimal", sub_dir, sub_step, sub_mean};
}

// Re-evaluates the pick, writes it to OUT/QUALITY with the selection's facts and prints them.
void write_pick(const SelectArgs& a, const SelectPick& p, double random_mean, double best) {
  const fs::path out(a.out);
  const Policy pol = Policy::load(p.from);
  const EvalResult r = evaluate(pol, a.episodes, a.seed);
  const nlohmann::json facts = {
      {"run", a.run_dir},
      {"env_steps", p.step},
      {"training_eval_mean", p.train_eval_mean},
      {"random_mean", random_mean},
      {"best_mean", best},
      {"rule", p.quality == "optimal"
                   ? std::string("the best evaluation of the run")
                   : fmt::format("the best evaluation with (mean - random) / (best - random) "
                                 "<= {}",
                                 a.fraction)},
      {"eval", {{"episodes", r.episodes}, {"mean", r.mean}, {"std", r.std}, {"seed", a.seed}}}};
  nlohmann::json reference;  // the optimal pick's 100-episode return the report normalises by
  if (p.quality == "optimal") {
    const EvalResult ref = evaluate(pol, a.reference_episodes, a.reference_seed);
    reference = {
        {"episodes", ref.episodes}, {"mean", ref.mean}, {"std", ref.std}, {"seed", a.reference_seed}};
  }
  copy_policy(p.from, out / p.quality, p.quality, facts, reference);
  nlohmann::json line = facts;
  if (!reference.is_null()) line["reference_eval"] = reference;
  line["quality"] = p.quality;
  line["policy"] = (out / p.quality).string();
  std::printf("%s\n", line.dump().c_str());
}

void run_select(const SelectArgs& a) {
  const fs::path run(a.run_dir);
  const nlohmann::json summary = read_json_file(run / "summary.json");
  const auto& evals = summary.at("evaluations");
  if (evals.empty()) throw IoError(fmt::format("{}: the run has no evaluations", a.run_dir));
  const std::string env_id = summary.at("env").get<std::string>();
  const auto& loop = summary.at("config").at("loop");
  const int n = loop.at("eval_episodes").get<int>();
  const uint64_t eval_seed = loop.at("eval_seed").get<uint64_t>();
  const double random_mean = random_actions_mean(env_id, n, eval_seed);
  const SelectPick optimal = optimal_pick(evals, run);
  const double best = optimal.train_eval_mean;
  const SelectPick suboptimal = suboptimal_pick(evals, a, random_mean, best);
  for (const SelectPick& p : {optimal, suboptimal}) write_pick(a, p, random_mean, best);
}

const CommandRegistrar kSelect(41, [](CLI::App& root) {
  CLI::App& demos = command_group(root, "demos", "demonstration datasets (Minari layout)");
  auto a = std::make_shared<SelectArgs>();
  CLI::App* cmd = demos.add_subcommand(
      "select", "pick the optimal and suboptimal demonstrator policies of a training run");
  cmd->add_option("RUN_DIR", a->run_dir, "run folder (trained with run.save_eval_policies)")
      ->required();
  cmd->add_option("--out", a->out, "writes OUT/optimal and OUT/suboptimal")->required();
  cmd->add_option("--fraction", a->fraction, "normalised return of the suboptimal policy (0.6)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--episodes", a->episodes, "re-evaluation episodes (default 20)");
  cmd->add_option("--seed", a->seed, "seed of the re-evaluation episodes");
  cmd->add_option("--reference-episodes", a->reference_episodes,
                  "episodes of the optimal policy's measured return, the report's reference "
                  "(default 100)")
      ->check(CLI::Range(1, 1'000'000));
  cmd->add_option("--reference-seed", a->reference_seed,
                  "seed of those episodes (default 4000000)");
  cmd->callback([a] { run_select(*a); });
});

}  // namespace
}  // namespace gairl::app
