// The per-task facts beside the environments' dynamics, one row per task (task_profile.cc):
// R_h's scale N, the goal and failure rules of the simulated trainer's ±N, the default α of
// c_gairl = c_gail + α·H, the simulated judge's default margin, the report's label and
// normalisation reference, and Gymnasium's entry point (for the env_spec of a Minari dataset).
// Every layer that needs one of these facts looks it up here; nothing else branches on an id.
//
// Adding a seventh task takes:
//   1. the environment itself (envs/<family>/<task>.{h,cc}, its make_<task> in factories.h) and
//      its line in the registry (registry.cc: id → factory). The registry stays a table of its
//      own: this one must not link the environments, since the fuzz targets compile the
//      feedback and dataset readers that use it without MuJoCo or Box2D;
//   2. one row in task_profile.cc's kTaskProfiles;
//   3. if the report's reference is the shipped optimal demonstrator, that demonstrator
//      (scripts/make-demonstrators.sh writes its folder, with the measured return that the
//      report reads: policy.json's extra.reference_eval).
// tests/envs/task_profile_test.cc fails while a registered env lacks its row or a row its env.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace gairl {

// What an episode end means for the simulated trainer (feedback/outcome.h applies it).
enum class EndOutcome {
  kNone,               // neither goal nor failure
  kGoal,               // +N
  kFailure,            // -N
  kByTerminalReward,   // the last reward tells: +100 goal, -100 failure, else neither
};

struct OutcomeRules {
  EndOutcome on_terminated = EndOutcome::kNone;  // the MDP ended (also when truncated as well)
  EndOutcome on_truncated = EndOutcome::kNone;   // the time limit ended it, not terminated
};

// What the report's returns are normalised against: (R − low) / (optimal − low).
enum class ReferenceKind {
  kFixed,         // `optimal` below (a maximum return or a stand-in)
  kDemonstrator,  // the measured return of data/demonstrators/<id>/optimal (report_data.cc)
};

struct NormalisationReference {
  ReferenceKind kind = ReferenceKind::kFixed;
  double optimal = 0;             // kFixed only
  double low = 0;                 // the return that maps to 0
  double optimal_variance = -1;   // over 10 test runs; < 0 unknown
  std::string note;               // how `optimal` is measured, shown under the figures
};

struct TaskProfile {
  std::string id;                // Gymnasium id, as the registry makes it
  int feedback_scale = 0;        // N of R_h ∈ {+N, +1, −1, −N} (paper, Section IV)
  OutcomeRules outcome;          // when a shown step earns +N or −N
  double default_alpha = 0;      // α of c_gairl (paper's learning curves)
  double judgement_margin = 0;   // feedback.margin = −1: 0 discrete, 0.25 RMS continuous actions
  std::string label_optimal;     // the paper's short label with optimal demonstrations
  std::string label_suboptimal;  // … with suboptimal ones (they differ for CartPole: CO / CS)
  std::string entry_point;       // Gymnasium 0.29's "module:Class"
  nlohmann::json entry_kwargs;   // and its registry kwargs (an object)
  NormalisationReference reference;
};

// The margin of continuous actions: an action within 0.25 (RMS, action units; MuJoCo's and
// LunarLanderContinuous's actions span [-1, 1]) of the expert's is good. With margin 0 the
// distance oracle calls every continuous action bad (a Hopper smoke run got 31 good of 823
// presses). Discrete actions: 0, only the expert's choice or a tie is good.
inline constexpr double kContinuousJudgementMargin = 0.25;

// Every row, in the registry's order.
const std::vector<TaskProfile>& task_profiles();

// The row of `id`; ConfigError naming the id and listing the known ids, its message starting
// with `what` (e.g. "alpha") when given.
const TaskProfile& task_profile(const std::string& id, const std::string& what = "");

// The row of `id`, or nullptr.
const TaskProfile* find_task_profile(const std::string& id);

}  // namespace gairl
