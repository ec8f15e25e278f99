// The Env interface with Gymnasium semantics. The base class owns what every task shares —
// action validation, the registry's time limit (truncation), "step after the end" detection and
// the per-environment RNG — and each task implements reset_impl/step_impl.
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "gairl/core/rng.h"
#include "gairl/core/space.h"
#include "gairl/core/types.h"
#include "gairl/envs/scene.h"

namespace gairl {

struct StepResult {
  Vec obs;                  // float32 observation after the step
  double reward = 0;        // the task's true reward
  bool terminated = false;  // the MDP ended (failure or goal): do not bootstrap
  bool truncated = false;   // the time limit ended the episode: bootstrap
};

// Registry facts of an id (gymnasium.envs.registration).
struct EnvSpec {
  std::string id;              // "Hopper-v4"
  int max_episode_steps = 0;   // TimeLimit; 0 = none
  double reward_threshold = 0; // "solved" score, 0 if none
};

class Env {
 public:
  Env(EnvSpec spec, Space observation_space, Space action_space);
  virtual ~Env() = default;
  Env(const Env&) = delete;
  Env& operator=(const Env&) = delete;

  const EnvSpec& spec() const { return spec_; }
  const std::string& id() const { return spec_.id; }
  const Space& observation_space() const { return obs_space_; }
  const Space& action_space() const { return act_space_; }

  // Seeds the environment's RNG, then starts an episode (Gymnasium's reset(seed=…)).
  Vec reset(uint64_t seed);
  // Starts an episode, continuing the RNG stream (Gymnasium's reset()).
  Vec reset();
  // Throws InvalidAction for an action outside the space (out-of-range index, wrong length, NaN
  // or infinity) and InvalidState when the episode has ended and reset() was not called.
  // Finite continuous actions outside the bounds are passed on: each task clips as Gymnasium does.
  StepResult step(const Action& action);

  // Starts an episode from a recorded reference episode (the format of
  // tests/data/reference/README.md): its start state and, where the task draws random
  // numbers during an episode, the recorded draws, which later steps then consume. Throws
  // IoError naming the field when the episode lacks what this task needs.
  Vec reset_replay(const nlohmann::json& episode);

  // Drawing primitives of the current state.
  virtual Scene scene() const = 0;

  int elapsed_steps() const { return elapsed_; }
  bool episode_over() const { return done_; }
  Rng& rng() { return rng_; }

 protected:
  virtual Vec reset_impl() = 0;
  virtual StepResult step_impl(const Action& action) = 0;
  // Default: throws "this environment does not support replay".
  virtual Vec reset_replay_impl(const nlohmann::json& episode);

 private:
  Vec begin_episode(Vec obs);

  EnvSpec spec_;
  Space obs_space_, act_space_;
  Rng rng_;
  int elapsed_ = 0;
  bool done_ = true;
  bool started_ = false;
};

}  // namespace gairl
