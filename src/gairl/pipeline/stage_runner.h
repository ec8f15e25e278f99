// The stage runner of a `gairl run` folder: everything that lets a killed run resume, in one place,
// for every front end (`gairl run`, `gairl serve`, the sweep's `gairl run` workers). It checks the
// folder before anything is written, makes or reopens the feedback log, keeps the stage records
// (DIR/stages/<name>.json: config, part1, one per agent) and drives every agent (GAIRL, GAIL,
// DQND/TD3D, DQNH/TD3H, BC) through StageAgent: an agent a resumed run finished before is taken
// from its record; one it was killed inside continues from its checkpoint
// (DIR/stages/<agent>.checkpoint.safetensors) with its learning curve cut back to the length it
// had then; a finished agent's record is saved, its checkpoint removed, and
// GairlRunOptions::stop_after ends the run there. With GairlRunOptions::jobs > 1 the agents'
// stages run on threads of their own (run_all, agent_jobs.h): the records, curves, checkpoints
// and the summary's lists are per agent or kept under the runner's lock, the progress sink takes
// one whole line at a time. The training itself is the agents' (stage_agents.h) and Algorithm
// 1's (algorithm1.h).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gairl/feedback/feedback_log.h"
#include "gairl/pipeline/agent_jobs.h"
#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/pipeline/run_stages.h"

namespace gairl {

class StageRunner;

// One agent of a run, as the stage runner drives it.
class StageAgent {
 public:
  virtual ~StageAgent() = default;
  virtual std::string name() const = 0;  // its stage, curve and checkpoint name: "gairl", "dqnd", …
  // Env steps between its in-training checkpoints; 0: none (BC; GAIRL with a person's feedback).
  virtual int64_t checkpoint_every() const { return 0; }
  // Trains in a small part of the others' time (BC): run_all starts it after them.
  virtual bool quick() const { return false; }
  // Trains the agent and returns its stage record, {"agent": its summary entry, …}. It writes its
  // checkpoints per `ck` and continues from `from` when a resumed run was killed inside it (the
  // runner has reopened its curve then). Its learning curve is run.curve(name()). It may run on
  // a thread of its own beside the others (run_all): it polls run.stop() in its training loop.
  virtual nlohmann::json train(StageRunner& run, const AgentCheckpoints& ck,
                               const LoadedAgentCheckpoint* from) = 0;
};

class StageRunner {
 public:
  // Checks what can be checked before the run folder is written to (options: GairlRunOptions):
  // ConfigError for --resume of a live session's run, for settings other than those the run in
  // the folder was started with, for a folder holding a run without --resume or continue_live;
  // InvalidState for continue_live without the page's source.
  StageRunner(const GairlRunConfig& config, const GairlRunOptions& options);

  const GairlRunConfig& config() const { return c_; }
  const GairlRunOptions& options() const { return o_; }
  const std::filesystem::path& dir() const { return o_.out_dir; }
  std::filesystem::path log_path() const { return o_.out_dir / "feedback.jsonl"; }
  const nlohmann::json& config_json() const { return config_json_; }
  // --resume of a run whose Part 1 finished: Part 1 is computed again, finished agents are kept.
  bool resuming() const { return resuming_; }
  // A resumed run's earlier attempt finished this stage.
  bool done(const std::string& name) const { return resuming_ && stages_.done(name); }

  // The progress sink (GairlRunOptions::log, stderr with `progress`, or none; one line a call,
  // one call at a time whatever the thread) and a line to it.
  const std::function<void(const std::string&)>& log() const { return log_; }
  void say(const std::string& line) const;
  // "<agent>: return mean ± std" of a summary entry.
  void say_return(const std::string& agent, const nlohmann::json& entry) const;

  // Makes the folder's feedback log, or reopens it: a fresh run creates it with stages/config.json
  // and curves/ (none of them is left when one cannot be made); a live run continued
  // (continue_live) reopens it to check the events it holds as they come again; a resumed run
  // cuts it back to its length after Part 1 (or at the GAIRL agent's checkpoint) and reopens it
  // when the GAIRL agent trains again, null when that agent is done (no feedback follows).
  std::unique_ptr<FeedbackLog> open_feedback_log(const FeedbackLogHeader& header);
  // Part 1's record: saved (with the log's length), or, resuming, checked against the first
  // attempt's (InvalidState when Part 1 computed again differs).
  void part1_done(int64_t env_steps, int64_t feedback_events);

  // The checkpoint a resumed run continues agent `name` from (loaded once; IoError naming the
  // file when it is damaged), or null: not resuming, the stage is done, or it has none.
  const LoadedAgentCheckpoint* resume_point(const std::string& name);
  // The agent's learning curve curves/<name>.csv, one per run: written afresh, or (its stage done,
  // or continued from a checkpoint whose curve length it takes over) left as it is.
  Curve& curve(const std::string& name);

  // The agent's stage: its record taken from the earlier attempt, or the agent trained (from its
  // checkpoint when it has one) and its record saved. Then its checkpoint file is removed, and
  // stop_after == its name ends the run (InvalidState). Returns the record.
  nlohmann::json run(StageAgent& agent);
  // Every agent's stage, returning their records in list order. jobs <= 1: run() for each in list
  // order. Otherwise the records and checkpoints of a resumed run are taken in list order first
  // (so "resumed" lists them as run() would), then the stages train on up to `jobs` threads, the
  // quick() ones last; the first error (an agent's, or stop_after's) stops the others at their
  // next poll of stop() and is rethrown once all are joined. The records of the stages that
  // finished are saved, and the others' last checkpoints kept, for --resume.
  std::vector<nlohmann::json> run_all(const std::vector<StageAgent*>& agents, int jobs);
  // Requested when run_all's run is ending by another agent's error: the agents poll it
  // (stop().check(name) throws AgentStopped then).
  const JobStop& stop() const { return stop_; }

  // The summary's "agents" (each stage's entry) and "resumed" (what came from the earlier attempt).
  const nlohmann::json& agents() const { return agents_; }
  const nlohmann::json& resumed() const { return resumed_; }

 private:
  std::filesystem::path checkpoint_file(const std::string& name) const {
    return agent_checkpoints(stages_.dir(), name, 0, "").file;
  }
  // run()'s three steps: the record taken or the checkpoint found (and the curve reopened),
  // the training and its record saved, the summary's entry and stop_after.
  struct Stage {
    StageAgent* agent = nullptr;
    std::string name;
    AgentCheckpoints ck;
    bool done = false;  // taken from the earlier attempt
    const LoadedAgentCheckpoint* from = nullptr;
    nlohmann::json record;
  };
  Stage begin(StageAgent& agent);
  void train(Stage& s);
  void finish(const Stage& s);
  const LoadedAgentCheckpoint* resume_point_locked(const std::string& name);

  const GairlRunConfig& c_;
  const GairlRunOptions& o_;
  Stages stages_;
  std::function<void(const std::string&)> log_;
  nlohmann::json config_json_;
  bool resuming_ = false;
  nlohmann::json part1_record_;
  nlohmann::json agents_ = nlohmann::json::object();
  nlohmann::json resumed_ = nlohmann::json::array();
  std::map<std::string, Curve> curves_;
  std::map<std::string, LoadedAgentCheckpoint> checkpoints_;
  std::mutex mu_;  // agents_, resumed_, curves_, checkpoints_ (the agents' threads share them)
  JobStop stop_;
};

}  // namespace gairl
