// `gairl train --algo trpo` and `--algo gail` checkpoints: a run killed after a mid-run
// checkpoint and continued with --resume leaves the same run folder as an uninterrupted run
// (policy bytes, summary numbers, monitor and progress rows), and one killed before its first
// checkpoint starts afresh from its config.toml.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "gairl/core/error.h"
#include "gairl/imitation/gail_train.h"
#include "gairl/rl/train_request.h"
#include "gairl/rl/trpo_train.h"

namespace gairl {
namespace {
namespace fs = std::filesystem;

std::string file_bytes(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The rows of a CSV file without its wall-time columns (monitor.csv's t; progress.csv's
// time/wall_s and time/steps_per_s, columns 4 and 5).
std::vector<std::string> csv_rows(const fs::path& f, bool progress) {
  std::ifstream in(f);
  std::vector<std::string> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    std::string row;
    for (size_t i = 0; i < cells.size(); ++i) {
      const bool wall = progress ? (i == 3 || i == 4) : i + 1 == cells.size();
      if (!wall) row += cells[i] + ",";
    }
    rows.push_back(row);
  }
  return rows;
}

using TrainFn = TrainResult (*)(const TrainRequest&);

// `req` straight, then its folder as after a kill right after its first checkpoint at or past
// `killed_at` steps (later rows left in the files, as a kill leaves them), resumed; both folders
// compared.
void expect_resume_matches(TrainFn train, TrainRequest req, int64_t killed_at,
                           const std::string& name) {
  const fs::path root = fs::temp_directory_path() / ("gairl_on_policy_resume_" + name);
  fs::remove_all(root);
  req.out_dir = root / "straight";
  req.progress = false;
  const TrainResult a = train(req);
  const fs::path killed = root / "killed";
  fs::copy(a.run_dir, killed, fs::copy_options::recursive);
  fs::remove(killed / "summary.json");
  fs::remove_all(killed / "policy");
  std::vector<fs::path> kept;
  for (const auto& e : fs::directory_iterator(killed / "checkpoints")) kept.push_back(e.path());
  std::sort(kept.begin(), kept.end());
  const std::string first = fmt::format("step_{:09d}.safetensors", killed_at);
  auto at = std::find_if(kept.begin(), kept.end(),
                         [&](const fs::path& p) { return p.filename().string() >= first; });
  ASSERT_TRUE(at != kept.end() && at + 1 != kept.end()) << "no mid-run checkpoint past " << first;
  fs::copy_file(*at, checkpoint_path(killed), fs::copy_options::overwrite_existing);
  // A restart from scratch would give the same numbers too: mark the first episode's row (its
  // wall time, same length) to see that the resumed run continued the file instead.
  std::string monitor = file_bytes(killed / "monitor.csv");
  const size_t row = monitor.find("\n", monitor.find("r,l,t")) + 1;
  const size_t t = monitor.rfind(',', monitor.find('\n', row)) + 1;
  for (size_t i = t; monitor[i] != '\n'; ++i) monitor[i] = '9';
  std::ofstream(killed / "monitor.csv", std::ios::binary) << monitor;
  TrainRequest resume;
  resume.resume = killed;
  resume.progress = false;
  const TrainResult b = train(resume);
  EXPECT_EQ(file_bytes(killed / "monitor.csv").substr(0, t + 3), monitor.substr(0, t + 3));
  EXPECT_EQ(file_bytes(a.run_dir / "policy" / "model.safetensors"),
            file_bytes(killed / "policy" / "model.safetensors"));
  for (const char* k : {"env_steps", "updates", "episodes", "eval", "evaluations", "config"})
    EXPECT_EQ(a.summary.at(k), b.summary.at(k)) << k;
  EXPECT_EQ(csv_rows(a.run_dir / "monitor.csv", false), csv_rows(killed / "monitor.csv", false));
  EXPECT_EQ(csv_rows(a.run_dir / "progress.csv", true), csv_rows(killed / "progress.csv", true));
  EXPECT_GT(b.summary.at("wall_s").get<double>(), 0.0);
  // A finished run is not resumed, and a new run into either folder is refused.
  EXPECT_THROW(train(resume), ConfigError);
  EXPECT_THROW(train(req), ConfigError);
  fs::remove_all(root);
}

TrainRequest trpo_request() {
  TrainRequest req;
  req.algo = "trpo";
  req.env_id = "CartPole-v1";
  req.seed = 3;
  req.steps = 2048;
  req.checkpoint_every = 512;
  req.overrides = {"trpo.timesteps_per_batch=256", "trpo.policy.hidden=[16]",
                   "trpo.value.hidden=[16]",       "eval.eval_freq=768",
                   "eval.eval_episodes=2",         "run.keep_checkpoints=true"};
  return req;
}

TEST(OnPolicyResume, TrpoFromAMidRunCheckpointGivesTheSameRunFolder) {
  // Killed after the checkpoint at 1024 steps: an evaluation (768) lies before it, one after.
  expect_resume_matches(train_trpo, trpo_request(), 1024, "trpo");
}

TEST(OnPolicyResume, GailFromAMidRunCheckpointGivesTheSameRunFolder) {
  TrainRequest req;
  req.algo = "gail";
  req.env_id = "CartPole-v1";
  req.seed = 4;
  req.steps = 2048;
  req.checkpoint_every = 512;
  req.demos = "data/demos/CartPole-v1/optimal";
  req.overrides = {"gail.trpo.timesteps_per_batch=256",
                   "gail.trpo.policy.hidden=[16]",
                   "gail.trpo.value.hidden=[16]",
                   "gail.discriminator.hidden=[16]",
                   "eval.eval_freq=768",
                   "eval.eval_episodes=2",
                   "run.keep_checkpoints=true"};
  expect_resume_matches(train_gail, req, 1024, "gail");
}

TEST(OnPolicyResume, TrpoKilledBeforeItsFirstCheckpointStartsAfresh) {
  const fs::path root = fs::temp_directory_path() / "gairl_on_policy_resume_afresh";
  fs::remove_all(root);
  TrainRequest req = trpo_request();
  req.steps = 768;
  req.out_dir = root / "straight";
  req.progress = false;
  const TrainResult a = train_trpo(req);
  EXPECT_EQ(a.summary.at("config").at("run").at("checkpoint_freq").get<int64_t>(), 512);
  const fs::path killed = root / "killed";
  fs::create_directories(killed);
  fs::copy_file(a.run_dir / "config.toml", killed / "config.toml");
  TrainRequest resume;
  resume.resume = killed;
  resume.progress = false;
  const TrainResult b = train_trpo(resume);
  for (const char* k : {"env_steps", "updates", "episodes", "eval", "evaluations", "config"})
    EXPECT_EQ(a.summary.at(k), b.summary.at(k)) << k;
  EXPECT_EQ(file_bytes(a.run_dir / "policy" / "model.safetensors"),
            file_bytes(killed / "policy" / "model.safetensors"));
  fs::remove_all(root);
}

// A dqn checkpoint is not continued as a trpo run (nor the other way round).
TEST(OnPolicyResume, AnotherTrainersCheckpointIsRefused) {
  const fs::path root = fs::temp_directory_path() / "gairl_on_policy_resume_kind";
  fs::remove_all(root);
  TrainRequest req = trpo_request();
  req.steps = 768;
  req.out_dir = root / "run";
  req.progress = false;
  train_trpo(req);
  fs::remove(root / "run" / "summary.json");
  TrainRequest resume;
  resume.resume = root / "run";
  EXPECT_THROW(read_resumed_run(resume, "gairl-checkpoint", 1), IoError);
  fs::remove_all(root);
}

}  // namespace
}  // namespace gairl
