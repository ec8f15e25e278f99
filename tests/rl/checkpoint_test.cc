// Checkpoint → fresh objects → resume ends with bitwise the same numbers as an uninterrupted run
// (DQN on CartPole, TD3 on InvertedDoublePendulum, mid-episode), and the same through
// `gairl train --resume` with its run folder files.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "gairl/core/error.h"
#include "gairl/envs/registry.h"
#include "gairl/rl/dqn.h"
#include "gairl/rl/off_policy_train.h"
#include "gairl/rl/td3.h"
#include "gairl/rl/tensor_file.h"

namespace gairl {
namespace {
namespace fs = std::filesystem;

fs::path ckpt_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("gairl_ckpt_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Everything of one run, built from scratch as a new process would.
template <class Agent, class Config>
struct TrainingRun {
  TrainingRun(const std::string& env_id, const Config& agent_config,
              const OffPolicyConfig& loop_config)
      : env(make_env(env_id)),
        eval_env(make_env(env_id)),
        rng(11),
        agent(agent_config, env->observation_space(), env->action_space(), env_id, rng),
        buffer(5000, env->observation_space().flat_dim(), env->action_space().flat_dim()),
        loop(loop_config, agent, *env, *eval_env, reward, buffer, rng) {}
  std::unique_ptr<Env> env, eval_env;
  Rng rng;
  Agent agent;
  ReplayBuffer buffer;
  EnvReward reward;
  OffPolicyLoop loop;
};

template <class Agent, class Config>
void expect_resume_identical(const std::string& env_id, const Config& ac, OffPolicyConfig lc,
                             int64_t split) {
  TrainingRun<Agent, Config> straight(env_id, ac, lc);
  straight.loop.begin(3);
  straight.loop.run();

  const fs::path file = ckpt_dir(env_id) / "checkpoint.safetensors";
  {
    TrainingRun<Agent, Config> first(env_id, ac, lc);
    first.loop.begin(3);
    first.loop.run(split);
    ASSERT_EQ(first.loop.env_steps(), split);
    TensorMap t;
    nlohmann::json s;
    first.loop.save_state(t, s);
    save_tensor_file(file, t, {{"state", s.dump()}});
  }  // the first half's objects are gone
  TrainingRun<Agent, Config> second(env_id, ac, lc);
  auto [t, meta] = load_tensor_file(file);
  second.loop.load_state(t, nlohmann::json::parse(meta.at("state")), file.string());
  second.loop.run();

  EXPECT_EQ(second.loop.env_steps(), straight.loop.env_steps());
  EXPECT_EQ(second.loop.updates(), straight.loop.updates());
  EXPECT_EQ(second.loop.episodes(), straight.loop.episodes());
  TensorMap a, b;
  nlohmann::json sa, sb;
  straight.loop.save_state(a, sa);
  second.loop.save_state(b, sb);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, tensor] : a) EXPECT_TRUE(tensor == b.at(name)) << name << " differs";
  EXPECT_EQ(sa, sb);
  ASSERT_TRUE(straight.loop.last_eval() && second.loop.last_eval());
  EXPECT_EQ(straight.loop.last_eval()->returns, second.loop.last_eval()->returns);
  fs::remove_all(file.parent_path());
}

TEST(Checkpoint, DqnResumesBitwiseIdentical) {
  DqnConfig c;
  c.net.hidden = {32, 32};
  c.batch_size = 32;
  c.target_update_interval = 50;
  OffPolicyConfig l;
  l.total_steps = 1200;
  l.learning_starts = 200;
  l.train_freq = 4;
  l.gradient_steps = 2;
  l.eval_freq = 500;
  l.eval_episodes = 2;
  // The split is mid-episode (the resumed run replays the episode so far) and on a phase
  // boundary (train_freq 4): run(stop_at) ends at whole phases.
  expect_resume_identical<Dqn>("CartPole-v1", c, l, 604);
}

TEST(Checkpoint, Td3ResumesBitwiseIdenticalMidEpisode) {
  Td3Config c;
  c.actor.hidden = {16, 16};
  c.critic.hidden = {16, 16};
  c.batch_size = 32;
  OffPolicyConfig l;
  l.total_steps = 600;
  l.learning_starts = 100;
  l.eval_freq = 300;
  l.eval_episodes = 1;
  expect_resume_identical<Td3>("InvertedDoublePendulum-v4", c, l, 357);
}

TEST(Checkpoint, LoadRejectsAnotherEnvironment) {
  DqnConfig c;
  c.net.hidden = {8};
  OffPolicyConfig l;
  l.total_steps = 50;
  l.learning_starts = 10;
  TrainingRun<Dqn, DqnConfig> a("CartPole-v1", c, l);
  a.loop.begin(0);
  a.loop.run();
  TensorMap t;
  nlohmann::json s;
  a.loop.save_state(t, s);
  s["loop"]["env_id"] = "MountainCar-v0";
  TrainingRun<Dqn, DqnConfig> b("CartPole-v1", c, l);
  EXPECT_THROW(b.loop.load_state(t, s, "ckpt"), IoError);
  s["loop"]["env_id"] = "CartPole-v1";
  t.erase("dqn/q");
  EXPECT_THROW(b.loop.load_state(t, s, "ckpt"), IoError);
}

std::string read(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The r,l columns of monitor.csv (t is wall time and differs).
std::vector<std::string> monitor_rows(const fs::path& f) {
  std::ifstream in(f);
  std::vector<std::string> rows;
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#' && line != "r,l,t")
      rows.push_back(line.substr(0, line.rfind(',')));
  return rows;
}

TEST(Checkpoint, TrainResumeFromAMidRunCheckpointGivesTheSameRunFolder) {
  const fs::path root = ckpt_dir("train");
  TrainRequest req;
  req.algo = "dqn";
  req.env_id = "CartPole-v1";
  req.seed = 5;
  req.steps = 1600;
  req.progress = false;
  req.out_dir = root / "straight";
  req.overrides = {"dqn.net.hidden=[16, 16]",   "dqn.batch_size=16",
                   "loop.learning_starts=200",  "loop.train_freq=8",
                   "loop.gradient_steps=4",     "loop.eval_freq=400",
                   "loop.eval_episodes=2",      "run.checkpoint_freq=800",
                   "run.keep_checkpoints=true", "dqn.target_update_interval=100"};
  const TrainResult a = train_dqn(req);
  // A run "killed" after its step-800 checkpoint: its folder as it was then, files included
  // (monitor.csv and progress.csv hold more rows than the checkpoint knows of, as after a kill).
  const fs::path killed = root / "killed";
  fs::copy(a.run_dir, killed, fs::copy_options::recursive);
  fs::remove(killed / "summary.json");
  fs::remove_all(killed / "policy");
  fs::copy_file(killed / "checkpoints" / "step_000000800.safetensors",
                killed / "checkpoint.safetensors", fs::copy_options::overwrite_existing);
  TrainRequest resume;
  resume.algo = "dqn";
  resume.resume = killed;
  resume.progress = false;
  const TrainResult b = train_dqn(resume);

  EXPECT_EQ(read(a.run_dir / "policy" / "model.safetensors"),
            read(killed / "policy" / "model.safetensors"));
  for (const char* k : {"env_steps", "updates", "episodes", "eval", "evaluations", "config"})
    EXPECT_EQ(a.summary.at(k), b.summary.at(k)) << k;
  EXPECT_EQ(monitor_rows(a.run_dir / "monitor.csv"), monitor_rows(killed / "monitor.csv"));
  EXPECT_EQ(a.summary.at("env_steps").get<int64_t>(), 1600);

  // A second run into the same folder must not silently overwrite it.
  EXPECT_THROW(train_dqn(req), ConfigError);
  // --resume takes nothing else.
  resume.steps = 10;
  EXPECT_THROW(train_dqn(resume), ConfigError);
  fs::remove_all(root);
}

// A run killed before its first checkpoint (only config.toml and the first rows of its files
// written) is started afresh by --resume and gives the uninterrupted run's numbers;
// --checkpoint-every sets the checkpoint interval (run.checkpoint_freq).
TEST(Checkpoint, TrainResumeBeforeTheFirstCheckpointStartsAfresh) {
  const fs::path root = ckpt_dir("train_afresh");
  TrainRequest req;
  req.algo = "dqn";
  req.env_id = "CartPole-v1";
  req.seed = 6;
  req.steps = 800;
  req.progress = false;
  req.out_dir = root / "straight";
  req.checkpoint_every = 500;
  req.overrides = {"dqn.net.hidden=[16, 16]",  "dqn.batch_size=16",  "loop.learning_starts=200",
                   "loop.train_freq=8",        "loop.eval_freq=400", "loop.eval_episodes=2",
                   "run.keep_checkpoints=true"};
  const TrainResult a = train_dqn(req);
  EXPECT_EQ(a.summary.at("config").at("run").at("checkpoint_freq").get<int64_t>(), 500);
  // One checkpoint past step 500 and the final one (the config's 50,000 would leave only that).
  const auto kept = std::distance(fs::directory_iterator(a.run_dir / "checkpoints"), {});
  EXPECT_EQ(kept, 2);
  const fs::path killed = root / "killed";
  fs::create_directories(killed);
  fs::copy_file(a.run_dir / "config.toml", killed / "config.toml");
  std::ofstream(killed / "monitor.csv") << "#{\"t_start\": 0}\nr,l,t\n9,9,0.1\n";
  TrainRequest resume;
  resume.algo = "dqn";
  resume.resume = killed;
  resume.progress = false;
  const TrainResult b = train_dqn(resume);
  for (const char* k : {"env_steps", "updates", "episodes", "eval", "evaluations", "config"})
    EXPECT_EQ(a.summary.at(k), b.summary.at(k)) << k;
  EXPECT_EQ(monitor_rows(a.run_dir / "monitor.csv"), monitor_rows(killed / "monitor.csv"));
  EXPECT_EQ(read(a.run_dir / "policy" / "model.safetensors"),
            read(killed / "policy" / "model.safetensors"));
  // Nothing to resume from at all, and --checkpoint-every with --resume, are refused.
  resume.resume = root / "empty";
  fs::create_directories(resume.resume);
  EXPECT_THROW(train_dqn(resume), ConfigError);
  resume.resume = killed;
  resume.checkpoint_every = 100;
  EXPECT_THROW(train_dqn(resume), ConfigError);
  fs::remove_all(root);
}

}  // namespace
}  // namespace gairl
