// Tiny deterministic environments for the loop-semantics tests: a walk along a line that
// terminates at `goal` and is truncated by the time limit, with Discrete(2) or Box(1) actions.
#pragma once

#include <memory>

#include "gairl/envs/env.h"

namespace gairl::testing {

class WalkEnv final : public Env {
 public:
  // Discrete: action 1 moves +1, action 0 stays. Box: moves by the action, clipped to [-1, 1].
  WalkEnv(bool continuous, int max_steps, float goal)
      : Env(EnvSpec{continuous ? "WalkBox-v0" : "Walk-v0", max_steps, 0},
            Space::box(1, -100.0f, 100.0f),
            continuous ? Space::box(1, -1.0f, 1.0f) : Space::discrete(2)),
        continuous_(continuous),
        goal_(goal) {}

  Scene scene() const override { return Scene(); }
  float position() const { return pos_; }

 protected:
  Vec reset_impl() override {
    pos_ = static_cast<float>(rng().uniform(0.0, 0.01));  // consumes the env's RNG like a task
    return Vec::Constant(1, pos_);
  }
  StepResult step_impl(const Action& a) override {
    pos_ += continuous_ ? std::clamp(a.values[0], -1.0f, 1.0f) : static_cast<float>(a.index);
    StepResult r;
    r.obs = Vec::Constant(1, pos_);
    r.reward = 1.0 + pos_;
    r.terminated = pos_ >= goal_;
    return r;
  }

 private:
  bool continuous_;
  float goal_;
  float pos_ = 0;
};

}  // namespace gairl::testing
