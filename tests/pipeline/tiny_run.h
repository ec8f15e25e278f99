// The settings of a GAIRL run of a few seconds (every stage runs, nothing learns much), shared by
// the pipeline tests and the golden-numbers test.
#pragma once

#include <string>
#include <vector>

namespace gairl::testing {

inline std::vector<std::string> tiny_run_settings() {
  return {"gail.total_steps=2048",
          "gail.g_steps=1",
          "gail.trpo.timesteps_per_batch=512",
          "part2.total_steps=1500",
          "part2.learning_starts=500",
          "dqn.buffer_size=5000",
          "dqn.net.hidden=[32, 32]",
          "bc.max_epochs=5",
          "eval.final_episodes=3",
          "eval.test_runs=2",
          "eval.curve_freq=1000",
          "eval.curve_episodes=1",
          "feedback.train_every=100",
          "hrn.updates_per_feedback=5"};
}

}  // namespace gairl::testing
