// The bookkeeping of a `gairl run` folder that lets a killed run resume: learning-curve files,
// stage records (DIR/stages/<name>.json), the feedback log's cut-back, and the in-agent
// checkpoints of the off-policy agents (DQND/TD3D, DQNH/TD3H, and GAIRL with its feedback state).
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "gairl/feedback/human_reward_net.h"
#include "gairl/nn/tensor.h"
#include "gairl/pipeline/feedback_channel.h"
#include "gairl/rl/evaluate.h"
#include "gairl/rl/off_policy.h"

namespace gairl {

double seconds_since(std::chrono::steady_clock::time_point t0);

// A learning curve: env steps → mean ± std of the true return, as CSV
// (env_steps,mean,std,episodes). With `write` false (a resumed run whose stage for this curve is
// done) points are dropped and the file stays as it was.
class Curve {
 public:
  explicit Curve(std::filesystem::path path, bool write = true);
  // Continues a curve from an agent's checkpoint: the points written after it are cut off.
  static Curve reopen(const std::filesystem::path& path, uint64_t bytes);
  void add(int64_t steps, const EvalResult& r);
  uint64_t bytes() const { return static_cast<uint64_t>(bytes_); }

 private:
  std::ofstream out_;
  std::streamoff bytes_ = 0;
};

// What a resumed run skips: DIR/stages/<name>.json, written atomically when a stage finished —
// config (the resolved settings), part1 (its counts and the feedback log's length after it), and
// one per agent (its summary entry; gairl's also the run's feedback counts and H's weights).
class Stages {
 public:
  explicit Stages(std::filesystem::path dir) : dir_(std::move(dir)) {}
  bool done(const std::string& name) const { return std::filesystem::exists(file(name)); }
  // IoError naming the file when it is not a JSON object.
  nlohmann::json load(const std::string& name) const;
  void save(const std::string& name, const nlohmann::json& j) const;
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path file(const std::string& name) const { return dir_ / (name + ".json"); }
  std::filesystem::path dir_;
};

// The dotted path of the first setting whose value differs ("gail.discriminator.reward"; "?"
// when none does), for the resume error.
std::string first_difference(const nlohmann::json& a, const nlohmann::json& b);

// `record` with every key it lacks taken from `defaults`, recursively. A run's saved settings
// predate the settings added since; a new setting's default keeps the earlier behaviour, so the
// run ran with it, and resuming that run must not fail on the missing key.
nlohmann::json with_defaults(nlohmann::json record, const nlohmann::json& defaults);

// Cuts the feedback log back to `bytes` (its length after Part 1). The whole log is copied to
// STAGES/feedback-attempt-<k>.jsonl first: nothing a run wrote is lost.
void truncate_log(const std::filesystem::path& log, uint64_t bytes,
                  const std::filesystem::path& stages);

// In-agent checkpoints of an agent with a fixed reward (DQND/TD3D, DQNH/TD3H): its off-policy
// loop's whole state (networks, optimiser, replay buffer, RNGs, counters), the length of its
// curve file and its training time so far, every `every` env steps, in one file replaced
// atomically. A resumed run continues from it and ends with the numbers of an unbroken run. The
// GAIL agent's TRPO continuation writes the same kind of file between its rounds (Gail's state
// instead of a loop's; state["loop"]["env_steps"] = its Part 2 steps, for run_progress).
struct AgentCheckpoints {
  std::filesystem::path file;  // stages/<agent>.checkpoint.safetensors
  int64_t every = 0;           // env steps between checkpoints; 0 = none
  int64_t stop_at = -1;        // test hook: InvalidState after the first checkpoint at or past it
  // More state to save with the loop's (the GAIRL agent: H, its buffer, the feedback channel and
  // source, the feedback log's length); empty for the agents with a fixed reward.
  std::function<void(TensorMap&, nlohmann::json&)> extra;
};

// AgentCheckpoints for agent `name` under STAGES: the file, the interval, and the stop hook of
// GairlRunOptions::stop_after ("<name>@<step>").
AgentCheckpoints agent_checkpoints(const std::filesystem::path& stages, const std::string& name,
                                   int64_t every, const std::string& stop_after);

// Writes one agent checkpoint file, replacing the last: the agent's `tensors` and `state` plus the
// format tag and the stage fields load_agent_checkpoint reads (curve length, training time so
// far, the step of the next checkpoint). Then AgentCheckpoints::stop_at's test hook: InvalidState
// when `env_steps` reached it.
void write_agent_checkpoint(const AgentCheckpoints& ck, const TensorMap& tensors,
                            nlohmann::json state, uint64_t curve_bytes, double wall_s,
                            int64_t next_checkpoint, int64_t env_steps);

// Writes the checkpoints of AgentCheckpoints after the loop's phases.
class CheckpointObserver : public LoopObserver {
 public:
  // `wall_before`: training time of earlier attempts; `next`: the step of the first checkpoint.
  CheckpointObserver(const AgentCheckpoints& ck, const Curve& curve, double wall_before,
                     std::chrono::steady_clock::time_point t0, int64_t next)
      : ck_(ck), curve_(curve), wall_before_(wall_before), t0_(t0), next_(next) {}
  void after_phase(OffPolicyLoop& loop, const PhaseEvent& e) override;

 private:
  const AgentCheckpoints& ck_;
  const Curve& curve_;
  double wall_before_;
  std::chrono::steady_clock::time_point t0_;
  int64_t next_;
};

// An agent checkpoint's tensors and state, checked.
struct LoadedAgentCheckpoint {
  TensorMap tensors;
  nlohmann::json state;
  uint64_t curve_bytes = 0;
  double wall_s = 0;
  int64_t next_checkpoint = 0;
};
// IoError naming the file when it is not an agent checkpoint or its fields are missing.
LoadedAgentCheckpoint load_agent_checkpoint(const std::filesystem::path& file);

// How far an unfinished run folder got, for `gairl sweep --dry-run`: "part 1, bc, gairl done;
// td3d at step 420000 of 800000" (Part 2's steps) from its stage records and its agents' checkpoint
// headers (not their tensors); "not started" when it has no stage yet. Unreadable checkpoints show
// as "(unreadable)".
std::string run_progress(const std::filesystem::path& run_dir);

// The GAIRL agent's part of its checkpoint, beside the loop's (state["gairl"], tensors under
// "gairl/"): H (weights, RMSprop, RNG), B2's feedback pairs, the feedback channel with its source,
// and the feedback log's length when the checkpoint was written.
struct GairlCheckpointParts {
  HumanRewardNet& h;
  LabelledPairs& b2;
  FeedbackChannel& channel;
  void save(TensorMap& tensors, nlohmann::json& state, uint64_t log_bytes) const;
  // IoError naming `ck_file` when a field is missing or does not fit.
  void load(const LoadedAgentCheckpoint& ck, const std::filesystem::path& ck_file) const;
};
// The feedback log's length saved in a GAIRL checkpoint (the log is cut back to it on resume).
uint64_t gairl_checkpoint_log_bytes(const LoadedAgentCheckpoint& ck,
                                    const std::filesystem::path& ck_file);

}  // namespace gairl
