// run_gairl: one `gairl run`, built from its parts — the stage runner (stage_runner.h: checks,
// records, checkpoints, resume), Algorithm 1 (algorithm1.h: Part 1 here, Part 2 in the GAIRL
// agent's stage) and the comparison agents (stage_agents.h) — and its summary.
#include "gairl/pipeline/gairl_trainer.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <tuple>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/core/paths.h"
#include "gairl/core/streams.h"
#include "gairl/envs/registry.h"
#include "gairl/feedback/feedback_replay.h"
#include "gairl/feedback/simulated_trainer.h"
#include "gairl/imitation/dataset.h"
#include "gairl/imitation/expert_data.h"
#include "gairl/pipeline/algorithm1.h"
#include "gairl/pipeline/demos.h"
#include "gairl/pipeline/expert_judge.h"
#include "gairl/pipeline/feedback_channel.h"
#include "gairl/pipeline/part2.h"
#include "gairl/pipeline/run_stages.h"
#include "gairl/pipeline/stage_agents.h"
#include "gairl/pipeline/stage_runner.h"
#include "gairl/rl/evaluate.h"

namespace gairl {

namespace fs = std::filesystem;

namespace {

std::unique_ptr<FeedbackSource> simulated_trainer(const GairlRunConfig& c, uint64_t seed) {
  std::shared_ptr<Oracle> oracle = make_expert_oracle(c.env, c.feedback.expert);
  SimulatedTrainerConfig t;
  static_cast<SimulatedTrainerSettings&>(t) = c.feedback;  // [feedback]'s knobs, all of them
  if (t.margin < 0) t.margin = default_judgement_margin(c.env);
  return std::make_unique<SimulatedTrainer>(c.env, oracle, t, seed);
}

// The run's own source: a replayed log (also returned in `replay`, for its coverage) or the
// simulated trainer.
std::unique_ptr<FeedbackSource> make_source(const GairlRunConfig& c, uint64_t seed,
                                            FeedbackReplay** replay) {
  if (c.feedback.source == FeedbackSourceKind::kReplay) {
    auto r =
        std::make_unique<FeedbackReplay>(FeedbackReplay::from_log(c.feedback.replay_log, c.env));
    if (!r->warning().empty()) std::fprintf(stderr, "warning: %s\n", r->warning().c_str());
    *replay = r.get();
    return r;
  }
  if (c.feedback.source == FeedbackSourceKind::kExternal)
    throw ConfigError("feedback.source = \"external\": the feedback source is supplied by the "
                      "caller (Python's gairl.run(feedback=...)); none was given");
  return simulated_trainer(c, seed);
}

// The run's demonstrations: the dataset and what the summary says of it.
struct RunDemos {
  Dataset dataset;
  std::string source;           // the folder, or "built-in <quality>"
  double mean = 0, stddev = 0;  // of the episodes' returns
};

RunDemos load_run_demos(const GairlRunConfig& c, const Env& probe) {
  const bool builtin = c.demos == "builtin";
  const std::string folder =
      c.demos.empty() ? fmt::format("data/demos/{}/{}", c.env, c.demo_quality) : c.demos;
  RunDemos d;
  d.dataset = builtin
                  ? builtin_demos(c.env, c.demo_quality, c.demo_episodes,
                                  stream_seed(static_cast<uint64_t>(c.seed), Stream::kBuiltinDemos))
                  : read_demos(folder, probe, c.demo_episodes);
  d.source = builtin ? "built-in " + c.demo_quality : folder;
  std::vector<double> returns;
  for (const Episode& e : d.dataset.episodes) returns.push_back(e.total_return());
  std::tie(d.mean, d.stddev) = mean_std(returns);
  return d;
}

// summary.json: the demonstrations, each agent's entry, the run's feedback and H as the GAIRL
// agent's stage left them (from its record when a resumed run did not train it again).
GairlRunResult run_summary(const StageRunner& run, const RunDemos& demos,
                           const nlohmann::json& gairl_record, const Part1Result& part1,
                           double wall_s) {
  const GairlRunConfig& c = run.config();
  nlohmann::json feedback = gairl_record.at("feedback").get<FeedbackCounts>();
  feedback["part1_events"] = part1.feedback.events;
  feedback["source"] = c.feedback.source;
  feedback["log"] = "feedback.jsonl";
  if (gairl_record.contains("replay")) feedback["replay"] = gairl_record["replay"];
  GairlRunResult out;
  out.run_dir = run.dir();
  const std::vector<float> hp = gairl_record.at("h_params").get<std::vector<float>>();
  out.h_params = Eigen::Map<const Vec>(hp.data(), static_cast<Eigen::Index>(hp.size()));
  out.summary = {{"env", c.env},
                 {"seed", c.seed},
                 {"alpha", c.alpha},
                 {"alpha1", c.alpha1},
                 {"demonstrations",
                  {{"mean", demos.mean},
                   {"std", demos.stddev},
                   {"episodes", static_cast<int>(demos.dataset.episodes.size())},
                   {"source", demos.source}}},
                 {"agents", run.agents()},
                 {"feedback", feedback},
                 {"wall_s", wall_s},
                 {"resumed", run.resumed()},
                 {"config", run.config_json()}};
  // Atomically: a sweep takes a complete summary.json for a finished run.
  write_file_atomic(run.dir() / "summary.json", out.summary.dump(2) + "\n");
  return out;
}

// part2.prefill (not the paper's form): what the GAIRL agent's replay buffer starts with — the
// demonstrations' transitions, and for "demos+part1" a ring Part 1 adds its generator's steps to
// (as many as Part 1's budget and one more TRPO batch, at most the agent's buffer_size).
struct Part2PrefillBuffers {
  std::optional<ReplayBuffer> demos, part1;
  void attach(Algorithm1& a, const RunDemos& d, const ExpertData& x, const Env& probe) {
    const GairlRunConfig& c = a.c;
    if (c.part2.prefill == Part2Prefill::kNone) return;
    a.demo_transitions = &demos.emplace(demo_transitions(d.dataset, x));
    if (c.part2.prefill != Part2Prefill::kDemosPart1) return;
    const int64_t n = std::min<int64_t>(part2_buffer_size(c, probe.action_space()),
                                        c.gail.total_steps + c.gail.trpo.timesteps_per_batch);
    a.part1_transitions = &part1.emplace(static_cast<int>(n), probe.observation_space().flat_dim(),
                                         probe.action_space().flat_dim());
  }
};

}  // namespace

GairlRunResult run_gairl(const GairlRunConfig& c, const GairlRunOptions& o) {
  const auto t_run = std::chrono::steady_clock::now();
  StageRunner run(c, o);  // everything that can be checked, before the folder is written to
  const uint64_t seed = static_cast<uint64_t>(c.seed);
  const std::string run_id = o.out_dir.filename().string();

  // ---- demonstrations ----
  std::unique_ptr<Env> probe = make_env(c.env);
  const RunDemos demos = load_run_demos(c, *probe);
  const ExpertData expert =
      expert_data(demos.dataset, *probe, c.demos == "builtin" ? "built-in demos" : demos.source);
  run.say(fmt::format("gairl run: {} — {} demonstrations ({} pairs), return {:.1f} ± {:.1f}", c.env,
                      expert.episodes, expert.size(), demos.mean, demos.stddev));

  // ---- Algorithm 1's input: H, B1 and B2, π and D (Gail), the feedback source and log ----
  const int scale = feedback_scale(c.env);
  HumanRewardNet h(probe->observation_space(), probe->action_space(), scale, c.hrn,
                   stream_seed(seed, Stream::kHumanRewardNet));
  LabelledPairs b1 = h.make_buffer(), b2 = h.make_buffer();
  label_demonstrations(expert, b1, b2);  // Algorithm 1, lines 1–2
  FeedbackReplay* replay = nullptr;      // source = "replay": the log being played back
  std::unique_ptr<FeedbackSource> own_source =
      o.source ? nullptr : make_source(c, stream_seed(seed, Stream::kFeedbackSource), &replay);
  FeedbackSource& source = o.source ? *o.source : *own_source;
  FeedbackLogHeader header;
  header.run = run_id;
  header.env = c.env;
  header.scale = scale;
  header.meta = {{"seed", c.seed}, {"source", c.feedback.source}};
  Gail gail(make_env(c.env), expert, c.gail, stream_seed(seed, Stream::kGail));
  std::unique_ptr<FeedbackLog> flog = run.open_feedback_log(header);
  // While Part 1 is computed again the log is not written: it holds those events already.
  FeedbackChannel channel(run_id, source, probe->action_space(),
                          run.resuming() ? nullptr : flog.get(), c.feedback.fps,
                          c.feedback.train_every);
  Algorithm1 alg{c, gail, h, b1, b2, source, channel, o};
  Part2PrefillBuffers prefill;
  prefill.attach(alg, demos, expert, *probe);

  // ---- Part 1 (Algorithm 1, lines 3–14), its points on the GAIRL and GAIL agents' curves ----
  std::unique_ptr<Env> eval_env = make_env(c.env);
  Curve& gairl_curve = run.curve("gairl");
  Curve& gail_curve = run.curve("gail");
  GeneratorCurve points(gail, *eval_env, c.eval, run);
  const Part1Result part1 = gairl_part1(alg, [&](const GailRound&) {
    const std::optional<EvalResult> e = points.add(gairl_curve, &gail_curve, "part1");
    if (e && o.on_eval) o.on_eval(LiveEval{"part1", e->mean, e->episodes, gail.total_steps()});
  });
  run.say(fmt::format(
      "part 1: {} env steps, {} by D's accuracies {} in {:.1f} s; {} presses / {} "
      "credited steps",
      part1.env_steps, part1.converged ? "stopped" : "budget spent (not stopped)",
      part1.accuracy.dump(), part1.wall_s, part1.feedback.events, part1.feedback.labels));
  run.part1_done(part1.env_steps, part1.feedback.events);
  channel.set_log(flog.get());  // null when the GAIRL agent is done (no feedback follows)

  // ---- the agents, from what Part 1 left: D frozen, H as trained so far ----
  // What each may change is its own, so they can train at once (--jobs): GAIRL has H, B2, the
  // feedback channel and log; GAIL has `gail` (π and the live D), `points` and Part 1's eval env;
  // GAIRL and DQND/TD3D each a frozen copy of D (a discriminator's scratch is one thread's);
  // DQNH/TD3H a copy of H. Part 2's agents make their envs, BC its eval env.
  const DiscriminatorReward d_gairl = gail.frozen_reward(), d_c_gail_only = gail.frozen_reward();
  const HumanRewardNet h_part1 = h;
  const HumanRewardModel h_frozen(h_part1);
  const AgentStageInputs in{c, part1.env_steps, part1.wall_s};
  const std::string rl = probe->action_space().is_discrete() ? "dqn" : "td3";
  BcAgent bc(in, expert, *probe);
  GairlAgent gairl(in, alg, d_gairl, part1, replay);  // Algorithm 1, Part 2
  FixedRewardAgent c_gail_only(in, d_c_gail_only, Stream::kCGailAgent, rl + "d",
                               o.checkpoint_every);
  FixedRewardAgent h_only(in, h_frozen, Stream::kHAgent, rl + "h", o.checkpoint_every);
  GailAgent gail_agent(in, gail, points, o.checkpoint_every);
  std::vector<StageAgent*> agents = {&bc, &gairl, &c_gail_only, &h_only, &gail_agent};
  if (o.gairl_only) agents = {&gairl};
  const std::vector<nlohmann::json> records = run.run_all(agents, o.jobs);
  const nlohmann::json& gairl_record = records[static_cast<size_t>(
      std::find(agents.begin(), agents.end(), &gairl) - agents.begin())];
  return run_summary(run, demos, gairl_record, part1, seconds_since(t_run));
}

void check_resumed_settings(const fs::path& out_dir, const GairlRunConfig& c,
                            const std::string& what) {
  const Stages stages(out_dir / "stages");
  if (!stages.done("config")) return;
  const nlohmann::json now = settings_to_json(c);
  const nlohmann::json was =
      with_defaults(stages.load("config"), settings_to_json(GairlRunConfig{}));
  if (was != now)
    throw ConfigError(fmt::format(
        "{}: the run was started with other settings ('{}' differs); use the same config and "
        "--set options, or another --out",
        what, first_difference(was, now)));
}

std::unique_ptr<FeedbackSource> make_simulated_trainer(const GairlRunConfig& config,
                                                       uint64_t seed) {
  return simulated_trainer(config, seed);
}

std::string format_gairl_table(const nlohmann::json& s) {
  std::string t = fmt::format("{:<16} {:>18} {:>10} {:>8} {:>9}\n", "agent", "true return",
                              "env steps", "wall s", "feedback");
  const auto& d = s["demonstrations"];
  t += fmt::format("{:<16} {:>18} {:>10} {:>8} {:>9}\n", "demonstrations",
                   fmt::format("{:.1f} ± {:.1f}", d["mean"].get<double>(), d["std"].get<double>()),
                   "-", "-", "-");
  const int64_t events = s["feedback"]["events"].get<int64_t>();
  const int64_t part1 = s["feedback"]["part1_events"].get<int64_t>();
  for (const char* name : {"gairl", "gail", "dqnd", "td3d", "dqnh", "td3h", "bc"}) {
    if (!s["agents"].contains(name)) continue;
    const auto& a = s["agents"][name];
    std::string label = name;
    for (char& ch : label) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    // Feedback each agent's training used: GAIRL all; the others share Part 1's (BC none).
    const std::string fb = std::string(name) == "gairl" ? std::to_string(events)
                           : std::string(name) == "bc"  ? "0"
                                                        : std::to_string(part1);
    t += fmt::format("{:<16} {:>18} {:>10} {:>8.1f} {:>9}\n", label,
                     fmt::format("{:.1f} ± {:.1f}", a["eval"]["mean"].get<double>(),
                                 a["eval"]["std"].get<double>()),
                     a["env_steps"].get<int64_t>(), a["wall_s"].get<double>(), fb);
  }
  return t;
}

}  // namespace gairl
