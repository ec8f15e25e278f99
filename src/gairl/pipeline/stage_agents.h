// The agents one `gairl run` compares, as the stage runner drives them (StageAgent): GAIRL (Part 2
// of Algorithm 1), GAIL (TRPO goes on from Part 1 on the live c_gail), DQND/TD3D (c_gail only),
// DQNH/TD3H (H as Part 1 left it, only) and BC. Each trains, evaluates and returns its record.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "gairl/core/streams.h"
#include "gairl/envs/env.h"
#include "gairl/feedback/feedback_replay.h"
#include "gairl/imitation/expert_data.h"
#include "gairl/imitation/gail.h"
#include "gairl/pipeline/algorithm1.h"
#include "gairl/pipeline/stage_runner.h"

namespace gairl {

// What every agent's stage shares, read only: the run's settings and what Part 1 took. (Each agent
// evaluates on an env of its own: the agents may train at once, on threads of their own.)
struct AgentStageInputs {
  const GairlRunConfig& c;
  int64_t part1_steps = 0;
  double part1_wall = 0;
};

// The learning-curve points of the TRPO generator, one every eval.curve_freq env steps over
// Part 1 (to the GAIRL and GAIL curves) and the GAIL agent (its curve), on `eval_env`, which is
// the GAIL agent's after Part 1 (its final evaluation too).
class GeneratorCurve {
 public:
  GeneratorCurve(Gail& gail, Env& eval_env, const PipelineEvalConfig& eval, const StageRunner& run)
      : gail_(gail), eval_env_(eval_env), eval_(eval), run_(run), next_(eval.curve_freq) {}
  // The points due at the generator's step count, to `a` and (when given) `b`; the last one
  // added (none: nothing was due).
  std::optional<EvalResult> add(Curve& a, Curve* b, const char* name);
  int64_t next() const { return next_; }  // the step of the next point
  void set_next(int64_t step) { next_ = step; }
  Env& eval_env() const { return eval_env_; }

 private:
  Gail& gail_;
  Env& eval_env_;
  const PipelineEvalConfig& eval_;
  const StageRunner& run_;
  int64_t next_;
};

class BcAgent : public StageAgent {
 public:
  BcAgent(const AgentStageInputs& in, const ExpertData& demos, const Env& probe)
      : in_(in), demos_(demos), probe_(probe) {}
  std::string name() const override { return "bc"; }
  bool quick() const override { return true; }
  nlohmann::json train(StageRunner& run, const AgentCheckpoints& ck,
                       const LoadedAgentCheckpoint* from) override;

 private:
  const AgentStageInputs& in_;
  const ExpertData& demos_;
  const Env& probe_;
};

// The GAIRL agent: Algorithm 1's Part 2, its final policy saved to policies/gairl.
class GairlAgent : public StageAgent {
 public:
  GairlAgent(const AgentStageInputs& in, Algorithm1& alg, const RewardModel& d_frozen,
             const Part1Result& part1, const FeedbackReplay* replay)
      : in_(in), alg_(alg), d_frozen_(d_frozen), part1_(part1), replay_(replay) {}
  std::string name() const override { return "gairl"; }
  // Checkpoints when its feedback source can be saved (the simulated trainer; not a person).
  int64_t checkpoint_every() const override;
  nlohmann::json train(StageRunner& run, const AgentCheckpoints& ck,
                       const LoadedAgentCheckpoint* from) override;

 private:
  const AgentStageInputs& in_;
  Algorithm1& alg_;
  const RewardModel& d_frozen_;
  const Part1Result& part1_;
  const FeedbackReplay* replay_;  // source = "replay": the log played back (its coverage)
};

// DQND/TD3D (`reward` c_gail) or DQNH/TD3H (H as Part 1 left it): a Part 2 agent on a fixed reward.
class FixedRewardAgent : public StageAgent {
 public:
  FixedRewardAgent(const AgentStageInputs& in, const RewardModel& reward, Stream stream,
                   std::string name, int64_t checkpoint_every)
      : in_(in),
        reward_(reward),
        stream_(stream),
        name_(std::move(name)),
        every_(checkpoint_every) {}
  std::string name() const override { return name_; }
  int64_t checkpoint_every() const override { return every_; }
  nlohmann::json train(StageRunner& run, const AgentCheckpoints& ck,
                       const LoadedAgentCheckpoint* from) override;

 private:
  const AgentStageInputs& in_;
  const RewardModel& reward_;
  Stream stream_;
  std::string name_;
  int64_t every_;
};

// The GAIL agent: Part 1's TRPO generator goes on, on the live c_gail, for Part 2's budget; it
// checkpoints between its rounds.
class GailAgent : public StageAgent {
 public:
  GailAgent(const AgentStageInputs& in, Gail& gail, GeneratorCurve& points, int64_t every)
      : in_(in), gail_(gail), points_(points), every_(every) {}
  std::string name() const override { return "gail"; }
  int64_t checkpoint_every() const override { return every_; }
  nlohmann::json train(StageRunner& run, const AgentCheckpoints& ck,
                       const LoadedAgentCheckpoint* from) override;

 private:
  const AgentStageInputs& in_;
  Gail& gail_;
  GeneratorCurve& points_;
  int64_t every_;
};

}  // namespace gairl
