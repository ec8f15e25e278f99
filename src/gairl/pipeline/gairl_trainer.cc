// The two-part GAIRL trainer and the four comparison agents of one run (Algorithm 1).
#include "gairl/pipeline/gairl_trainer.h"

#include <fmt/format.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <tuple>

#include "gairl/core/error.h"
#include "gairl/core/paths.h"
#include "gairl/envs/registry.h"
#include "gairl/feedback/feedback_replay.h"
#include "gairl/feedback/simulated_trainer.h"
#include "gairl/imitation/dataset.h"
#include "gairl/imitation/expert_data.h"
#include "gairl/pipeline/demos.h"
#include "gairl/pipeline/expert_judge.h"
#include "gairl/pipeline/feedback_channel.h"
#include "gairl/pipeline/part2.h"
#include "gairl/pipeline/rewards.h"
#include "gairl/pipeline/run_stages.h"
#include "gairl/rl/agent_state.h"
#include "gairl/rl/evaluate.h"
#include "gairl/rl/policy.h"
#include "gairl/rl/replay_buffer.h"
#include "gairl/rl/tensor_file.h"

namespace gairl {

namespace fs = std::filesystem;

namespace {

nlohmann::json to_json_array(const Vec& v) {
  return nlohmann::json(std::vector<float>(v.data(), v.data() + v.size()));
}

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
  return simulated_trainer(c, seed);
}

}  // namespace

GairlRunResult run_gairl(const GairlRunConfig& c, const GairlRunOptions& o) {
  const auto t_run = std::chrono::steady_clock::now();
  auto log = o.log;
  if (!log && o.progress)
    log = [](const std::string& s) { std::fprintf(stderr, "%s\n", s.c_str()); };
  auto say = [&](const std::string& s) {
    if (log) log(s);
  };
  auto say_return = [&](const std::string& agent, const nlohmann::json& a) {
    say(fmt::format("{}: return {:.1f} ± {:.1f}", agent, a["eval"]["mean"].get<double>(),
                    a["eval"]["std"].get<double>()));
  };
  const uint64_t seed = static_cast<uint64_t>(c.seed);
  const std::string run_id = o.out_dir.filename().string();
  const fs::path log_path = o.out_dir / "feedback.jsonl";
  Stages stages(o.out_dir / "stages");
  const nlohmann::json config_json = settings_to_json(c);
  // Resuming: Part 1 is computed again (every stream is seeded, so it comes out the same, which
  // is checked) and the agents whose stage record exists are taken from it. A run killed before
  // Part 1 finished starts afresh.
  if (o.resume && (o.source != nullptr || fs::exists(o.out_dir / "feedback-web.jsonl")))
    throw ConfigError(
        fmt::format("--resume {}: a live session's run (a person's feedback cannot be given again)",
                    o.out_dir.string()));
  // Everything that can be checked is checked before the run folder is written to.
  if (o.continue_live && o.source == nullptr)
    throw InvalidState("run_gairl: continue_live needs the live page's feedback source");
  const bool resuming = o.resume && stages.done("part1");
  if (o.continue_live || resuming)
    check_resumed_settings(o.out_dir, c, "--resume " + o.out_dir.string());
  else if (!o.resume && fs::exists(log_path))
    throw ConfigError(fmt::format("{}: already holds a run (feedback.jsonl); --resume continues it",
                                  o.out_dir.string()));
  auto stage_done = [&](const std::string& name) { return resuming && stages.done(name); };
  nlohmann::json resumed = nlohmann::json::array();  // stages taken from the earlier attempt

  // ---- demonstrations ----
  std::unique_ptr<Env> probe = make_env(c.env);
  const bool builtin = c.demos == "builtin";
  const std::string demos =
      c.demos.empty() ? fmt::format("data/demos/{}/{}", c.env, c.demo_quality) : c.demos;
  Dataset ds = builtin ? builtin_demos(c.env, c.demo_quality, c.demo_episodes, child_seed(seed, 1))
                       : read_demos(demos, *probe, c.demo_episodes);
  ExpertData expert = expert_data(ds, *probe, builtin ? "built-in demos" : demos);
  std::vector<double> demo_returns;
  for (const Episode& e : ds.episodes) demo_returns.push_back(e.total_return());
  const auto [demo_mean, demo_std] = mean_std(demo_returns);
  say(fmt::format("gairl run: {} — {} demonstrations ({} pairs), return {:.1f} ± {:.1f}", c.env,
                  expert.episodes, expert.size(), demo_mean, demo_std));

  // ---- H, its buffers, the feedback source and log ----
  const int scale = feedback_scale(c.env);
  HumanRewardNet h(probe->observation_space(), probe->action_space(), scale, c.hrn,
                   child_seed(seed, 2));
  LabelledPairs b1 = h.make_buffer(), b2 = h.make_buffer();
  b1.add_demonstrations(expert.obs, expert.actions);  // Algorithm 1, lines 1–2
  b2.add_demonstrations(expert.obs, expert.actions);
  FeedbackReplay* replay = nullptr;  // source = "replay": the log being played back
  std::unique_ptr<FeedbackSource> own_source =
      o.source ? nullptr : make_source(c, child_seed(seed, 3), &replay);
  FeedbackSource& source = o.source ? *o.source : *own_source;
  FeedbackLogHeader header;
  header.run = run_id;
  header.env = c.env;
  header.scale = scale;
  header.meta = {{"seed", c.seed}, {"source", c.feedback.source}};
  Gail gail(make_env(c.env), expert, c.gail, child_seed(seed, 4));
  std::unique_ptr<FeedbackLog> flog;
  nlohmann::json part1_record;
  // The GAIRL agent checkpoints inside Part 2 too when its feedback source can be saved (the
  // simulated trainer; not a person): with the loop's state go H, B2, the channel and the
  // source, and the feedback log's length.
  const AgentCheckpoints gairl_ck = agent_checkpoints(
      stages.dir(), "gairl", source.checkpointable() ? o.checkpoint_every : 0, o.stop_after);
  std::optional<LoadedAgentCheckpoint> gairl_from;
  if (o.continue_live && fs::exists(log_path)) {
    stages.save("config", config_json);
    fs::create_directories(o.out_dir / "curves");
    LoadedFeedbackLog was;
    flog = FeedbackLog::reopen(log_path, &was);
    if (was.header.env != c.env)
      throw IoError(fmt::format("{}: a log of {}, not of this run's {}", log_path.string(),
                                was.header.env, c.env));
    flog->expect_again(std::move(was.events));
  } else if (!resuming) {
    // A fresh run whose files cannot all be made leaves none of them behind.
    try {
      if (o.resume) {  // killed before Part 1 finished: start afresh
        fs::remove(log_path);
        fs::remove_all(stages.dir());
      }
      stages.save("config", config_json);
      fs::create_directories(o.out_dir / "curves");
      flog = FeedbackLog::create(log_path, header);
    } catch (...) {  // (FeedbackLog::create makes its file whole or not at all)
      std::error_code ec;
      fs::remove_all(stages.dir(), ec);
      if (fs::is_directory(o.out_dir / "curves", ec))
        fs::remove(o.out_dir / "curves", ec);  // only when empty
      throw;
    }
  } else {
    say(fmt::format("gairl run: resuming {} (Part 1 is computed again; finished agents are kept)",
                    o.out_dir.string()));
    part1_record = stages.load("part1");
    if (!stage_done("gairl")) {
      // The GAIRL agent's Part 2 runs again, from its checkpoint if it has one: the log goes
      // back to its length then, or after Part 1 (the deterministic source gives the same
      // events again).
      uint64_t log_bytes = part1_record.at("log_bytes").get<uint64_t>();
      if (gairl_ck.every > 0 && fs::exists(gairl_ck.file)) {
        gairl_from = load_agent_checkpoint(gairl_ck.file);
        log_bytes = gairl_checkpoint_log_bytes(*gairl_from, gairl_ck.file);
      }
      truncate_log(log_path, log_bytes, stages.dir());
      flog = FeedbackLog::reopen(log_path);
    }
  }
  // While Part 1 is computed again the log is not written: it holds those events already.
  FeedbackChannel channel(run_id, source, h, probe->action_space(), resuming ? nullptr : flog.get(),
                          c.feedback.fps, c.feedback.train_every);
  channel.set_buffer(&b1);
  const char* phase = "part1";
  if (o.on_metrics)
    channel.set_on_train([&o, &phase, &channel](const HumanRewardTrainStats& st) {
      o.on_metrics(LiveMetrics{phase, st.loss, channel.counts().h_updates, {}, {}});
    });

  nlohmann::json agents = nlohmann::json::object();

  // ---- Part 1: GAIL with feedback, TRPO on c_gail + α₁·H ----
  const auto t1 = std::chrono::steady_clock::now();
  HumanRewardModel h_live(h);
  GairlReward part1_reward(gail.c_gail(), h_live, c.alpha1);
  gail.set_policy_reward(&part1_reward);
  const Space& action_space = probe->action_space();
  gail.set_step_hook([&channel, &o, &c, &part1_reward, &action_space](const GeneratedStep& s) {
    channel.observe(s.episode, s.step, s.obs, s.action, s.result.obs, s.result.reward,
                    s.result.terminated, s.result.truncated);
    if (o.on_step)
      o.on_step(LiveStep{"part1", s.episode, s.step, s.env, s.result.reward, s.result.terminated,
                         s.result.truncated, c.alpha1,
                         step_reward(part1_reward, s.obs, action_space.encode(s.action),
                                     s.result.obs, s.result.reward)});
  });
  std::unique_ptr<Env> eval_env = make_env(c.env);
  // From a GAIRL checkpoint the curve file already holds Part 1's points and Part 2's up to it.
  Curve gairl_curve(o.out_dir / "curves" / "gairl.csv", !stage_done("gairl") && !gairl_from);
  // The GAIL agent's TRPO continuation checkpoints between its rounds; from one, its curve file
  // already holds Part 1's points and its own up to it.
  const AgentCheckpoints gail_ck =
      agent_checkpoints(stages.dir(), "gail", o.checkpoint_every, o.stop_after);
  std::optional<LoadedAgentCheckpoint> gail_from;
  if (resuming && !stage_done("gail") && gail_ck.every > 0 && fs::exists(gail_ck.file))
    gail_from = load_agent_checkpoint(gail_ck.file);
  Curve gail_curve(o.out_dir / "curves" / "gail.csv", !stage_done("gail") && !gail_from);
  int64_t next_curve = c.eval.curve_freq;
  auto curve_point = [&](Curve& a, Curve* b, const char* name) {
    while (gail.total_steps() >= next_curve) {
      const EvalResult r = evaluate(*eval_env, stochastic_act(gail.generator().policy()),
                                    c.eval.curve_episodes, static_cast<uint64_t>(c.eval.seed));
      a.add(gail.total_steps(), r);
      if (b) b->add(gail.total_steps(), r);
      say(fmt::format("  {:<6} step {:>7}  return {:7.1f} ± {:5.1f}", name, gail.total_steps(),
                      r.mean, r.std));
      next_curve += c.eval.curve_freq;
    }
  };
  nlohmann::json last_acc;
  int part1_rounds = 0;
  const bool converged = gail.run_part1([&](const GailRound& r) {
    ++part1_rounds;
    last_acc = {{"expert", r.accuracy.expert}, {"generator", r.accuracy.generator}};
    if (o.on_metrics)
      o.on_metrics(LiveMetrics{
          "part1", {}, channel.counts().h_updates, r.accuracy.expert, r.accuracy.generator});
    curve_point(gairl_curve, &gail_curve, "part1");
    return true;
  });
  channel.flush();
  const int64_t part1_steps = gail.total_steps();
  const double part1_wall = seconds_since(t1);
  const FeedbackCounts part1_counts = channel.counts();
  say(fmt::format("part 1: {} env steps, {} by D's accuracies {} in {:.1f} s; {} feedback events",
                  part1_steps, converged ? "stopped" : "budget spent (not stopped)",
                  last_acc.dump(), part1_wall, part1_counts.events));
  if (resuming) {
    if (part1_record.at("env_steps").get<int64_t>() != part1_steps ||
        part1_record.at("feedback_events").get<int64_t>() != part1_counts.events)
      throw InvalidState(fmt::format(
          "--resume {}: Part 1 computed again differs from the first attempt ({} env steps and {} "
          "feedback events, then {} and {}): the program or its data changed; start the run "
          "afresh in another folder",
          o.out_dir.string(), part1_steps, part1_counts.events,
          part1_record["env_steps"].get<int64_t>(),
          part1_record["feedback_events"].get<int64_t>()));
    channel.set_log(flog.get());  // null when the GAIRL agent is done (no feedback follows)
    resumed.push_back("part1 (computed again)");
  } else {
    stages.save("part1", {{"env_steps", part1_steps},
                          {"feedback_events", part1_counts.events},
                          {"log_bytes", static_cast<uint64_t>(fs::file_size(log_path))}});
  }
  // Runs an agent's stage, or takes its record when a resumed run finished it before; after the
  // record is saved, `stop_after` ends the run there (the tests' stand-in for a kill).
  auto stage = [&](const std::string& name, const std::function<nlohmann::json()>& body) {
    nlohmann::json record;
    if (stage_done(name)) {
      record = stages.load(name);
      resumed.push_back(name);
      say(fmt::format("{}: finished in the earlier attempt: return {:.1f} ± {:.1f}", name,
                      record.at("agent").at("eval").at("mean").get<double>(),
                      record["agent"]["eval"].at("std").get<double>()));
    } else {
      record = body();
      stages.save(name, record);
    }
    agents[name] = record.at("agent");
    if (o.stop_after == name)
      throw InvalidState(fmt::format("run stopped after the {} stage (stop_after)", name));
    return record;
  };

  // What Part 1 leaves: D frozen, H as trained so far (for the H-only agent).
  const DiscriminatorReward d_frozen = gail.frozen_reward();
  const HumanRewardNet h_part1 = h;
  const HumanRewardModel h_frozen(h_part1);

  // ---- BC ----
  if (!o.gairl_only)
    stage("bc", [&] {
      const auto t = std::chrono::steady_clock::now();
      Bc bc(probe->observation_space(), probe->action_space(), c.bc, child_seed(seed, 5));
      bc.fit(expert);
      nlohmann::json a = final_eval(*eval_env, stochastic_act(bc.policy()), c.eval);
      EvalResult point;
      point.episodes = a["eval"]["episodes"].get<int>();
      point.mean = a["eval"]["mean"].get<double>();
      point.std = a["eval"]["std"].get<double>();
      Curve(o.out_dir / "curves" / "bc.csv").add(0, point);
      a["env_steps"] = 0;
      a["wall_s"] = seconds_since(t);
      say_return("bc", a);
      return nlohmann::json{{"agent", a}};
    });

  const bool discrete = probe->action_space().is_discrete();
  const std::string rl = discrete ? "dqn" : "td3";

  // ---- Part 2: GAIRL ----
  const nlohmann::json gairl_record = stage("gairl", [&] {
    channel.set_buffer(&b2);
    channel.start_part(channel.next_episode());
    source.start_part2();
    phase = "part2";
    GairlReward reward(d_frozen, h_live, c.alpha);
    FeedbackChannel* ch = c.feedback.part2 ? &channel : nullptr;
    const int episode_offset = channel.next_episode();
    const GairlCheckpointParts parts{h, b2, channel};
    AgentCheckpoints ck = gairl_ck;
    ck.extra = [&](TensorMap& tensors, nlohmann::json& state) {
      parts.save(tensors, state, static_cast<uint64_t>(fs::file_size(log_path)));
    };
    if (gairl_from) {
      const int64_t at = gairl_from->state.at("loop").at("env_steps").get<int64_t>();
      parts.load(*gairl_from, gairl_ck.file);
      gairl_curve = Curve::reopen(o.out_dir / "curves" / "gairl.csv", gairl_from->curve_bytes);
      say(fmt::format("gairl: continuing from its checkpoint at step {}", at));
      resumed.push_back(fmt::format("gairl (from its checkpoint at step {})", at));
    }
    Part2Result r =
        run_part2(c, reward, child_seed(seed, 10), gairl_curve, part1_steps, ch, log, "gairl",
                  &o.on_step, episode_offset, &ck, gairl_from ? &*gairl_from : nullptr);
    // The last feedback has been taken: a replay says how much of its log the run reached, and
    // a run that reached none of it fails here, before its policy and record are saved.
    nlohmann::json replayed;
    if (replay) {
      bool partial = false;
      const std::string text =
          replay_coverage(c.feedback.replay_log, replay->delivered(), replay->total(), &partial);
      if (partial) std::fprintf(stderr, "warning: %s\n", text.c_str());
      if (!partial) say(text);
      replayed = {{"log", c.feedback.replay_log},
                  {"delivered", replay->delivered()},
                  {"events", replay->total()}};
    }
    nlohmann::json a = r.final;
    a["env_steps"] = part1_steps + r.env_steps;
    a["wall_s"] = part1_wall + r.wall_s;
    a["part1"] = {{"env_steps", part1_steps},
                  {"converged", converged},
                  {"rounds", part1_rounds},
                  {"accuracy", last_acc},
                  {"feedback_events", part1_counts.events}};
    // The GAIRL agent's final policy (gairl eval / gairl serve --replay load it).
    r.policy->extra["agent"] = "gairl";
    r.policy->save(o.out_dir / "policies" / "gairl");
    a["policy"] = "policies/gairl";
    say_return("gairl", a);
    nlohmann::json record = {{"agent", a},
                             {"feedback", channel.counts()},
                             {"h_params", to_json_array(h.net().params())}};
    if (replay) record["replay"] = replayed;
    return record;
  });
  fs::remove(gairl_ck.file);  // the stage's record replaces it
  // ---- DQND/TD3D (c_gail only) and DQNH/TD3H (H as Part 1 left it, only) ----
  // Their reward is fixed, so they checkpoint inside their training too (AgentCheckpoints): a
  // resumed run continues such an agent from its last checkpoint.
  auto part2_baseline = [&](const RewardModel& reward, uint64_t stream, const std::string& name) {
    const AgentCheckpoints ck =
        agent_checkpoints(stages.dir(), name, o.checkpoint_every, o.stop_after);
    stage(name, [&] {
      const fs::path curve_path = o.out_dir / "curves" / (name + ".csv");
      std::optional<LoadedAgentCheckpoint> from;
      if (resuming && fs::exists(ck.file)) {
        from = load_agent_checkpoint(ck.file);
        const int64_t at = from->state.at("loop").at("env_steps").get<int64_t>();
        say(fmt::format("{}: continuing from its checkpoint at step {}", name, at));
        resumed.push_back(fmt::format("{} (from its checkpoint at step {})", name, at));
      }
      Curve curve = from ? Curve::reopen(curve_path, from->curve_bytes) : Curve(curve_path);
      Part2Result r = run_part2(c, reward, child_seed(seed, stream), curve, part1_steps, nullptr,
                                log, name, nullptr, 0, &ck, from ? &*from : nullptr);
      nlohmann::json a = r.final;
      a["env_steps"] = part1_steps + r.env_steps;
      a["wall_s"] = part1_wall + r.wall_s;
      say_return(name, a);
      return nlohmann::json{{"agent", a}};
    });
    fs::remove(ck.file);  // the stage's record replaces it
  };
  if (!o.gairl_only) {
    part2_baseline(d_frozen, 11, rl + "d");
    part2_baseline(h_frozen, 12, rl + "h");
  }
  // ---- GAIL: TRPO continues on the live c_gail for Part 2's budget ----
  if (!o.gairl_only) {
    stage("gail", [&] {
      const auto t = std::chrono::steady_clock::now();
      gail.set_policy_reward(nullptr);
      gail.set_step_hook({});
      double wall_before = 0;
      int64_t next_ck = gail_ck.every;
      if (gail_from) {
        gail.load_state(gail_from->tensors, gail_from->state, gail_ck.file.string());
        next_curve = json_field<int64_t>(gail_from->state, "next_curve", gail_ck.file.string());
        gail_curve = Curve::reopen(o.out_dir / "curves" / "gail.csv", gail_from->curve_bytes);
        wall_before = gail_from->wall_s;
        next_ck = gail_from->next_checkpoint;
        const int64_t at = gail.total_steps() - part1_steps;
        say(fmt::format("gail: continuing from its checkpoint at step {}", at));
        resumed.push_back(fmt::format("gail (from its checkpoint at step {})", at));
      }
      const int64_t budget = part1_steps + c.part2.total_steps;
      gail.run(
          [&](const GailRound&) {
            curve_point(gail_curve, nullptr, "gail");
            const int64_t at = gail.total_steps() - part1_steps;
            if (gail_ck.every > 0 && at >= next_ck && gail.total_steps() < budget) {
              while (next_ck <= at) next_ck += gail_ck.every;
              TensorMap tensors;
              nlohmann::json state = nlohmann::json::object();
              gail.save_state(tensors, state);
              state["next_curve"] = next_curve;
              state["loop"] = {{"env_steps", at}};
              write_agent_checkpoint(gail_ck, tensors, std::move(state), gail_curve.bytes(),
                                     wall_before + seconds_since(t), next_ck, at);
            }
            return true;
          },
          budget);
      nlohmann::json a = final_eval(*eval_env, stochastic_act(gail.generator().policy()), c.eval);
      a["env_steps"] = gail.total_steps();
      a["wall_s"] = part1_wall + wall_before + seconds_since(t);
      say_return("gail", a);
      return nlohmann::json{{"agent", a}};
    });
    fs::remove(gail_ck.file);  // the stage's record replaces it
  }

  // The run's feedback and H as the GAIRL agent's stage left them (from its record when a
  // resumed run did not train it again).
  nlohmann::json feedback = gairl_record.at("feedback").get<FeedbackCounts>();
  feedback["part1_events"] = part1_counts.events;
  feedback["source"] = c.feedback.source;
  feedback["log"] = "feedback.jsonl";
  if (gairl_record.contains("replay")) feedback["replay"] = gairl_record["replay"];
  GairlRunResult out;
  out.run_dir = o.out_dir;
  const std::vector<float> hp = gairl_record.at("h_params").get<std::vector<float>>();
  out.h_params = Eigen::Map<const Vec>(hp.data(), static_cast<Eigen::Index>(hp.size()));
  out.summary = {{"env", c.env},
                 {"seed", c.seed},
                 {"alpha", c.alpha},
                 {"alpha1", c.alpha1},
                 {"demonstrations",
                  {{"mean", demo_mean},
                   {"std", demo_std},
                   {"episodes", static_cast<int>(demo_returns.size())},
                   {"source", builtin ? "built-in " + c.demo_quality : demos}}},
                 {"agents", agents},
                 {"feedback", feedback},
                 {"wall_s", seconds_since(t_run)},
                 {"resumed", resumed},
                 {"config", config_json}};
  // Atomically: a sweep takes a complete summary.json for a finished run.
  write_file_atomic(o.out_dir / "summary.json", out.summary.dump(2) + "\n");
  return out;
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
