// The independent random streams of one `gairl run` seed, named by what each one drives. A
// component seeds its Rng (core/rng.h) from stream_seed(run seed, Stream::k…) and derives its
// own sub-streams with Rng::split(). The numbers are part of the results (changing one changes the
// run), so they are fixed here and never reused.
#pragma once

#include <cstdint>

namespace gairl {

enum class Stream : uint64_t {
  kBuiltinDemos = 1,    // the built-in CartPole demonstrations (pipeline/demos.h)
  kHumanRewardNet = 2,  // H: initial weights and minibatches
  kFeedbackSource = 3,  // the simulated trainer
  kGail = 4,            // Part 1's GAIL (generator, D, expert minibatches), then the GAIL agent
  kBc = 5,              // the BC agent
  kEnvResets = 7,       // inside one off-policy agent's stream: its training episodes' resets
  kGairlAgent = 10,     // Part 2's GAIRL agent (DQN/TD3)
  kCGailAgent = 11,     // the DQND/TD3D agent (c_gail only)
  kHAgent = 12,         // the DQNH/TD3H agent (H only)
  kWatchActions = 13,   // `gairl serve --watch`: the random actions it shows (its --seed)
  kLiveDisplay = 14,    // `gairl serve --pace session`: the display's own episodes' resets
};

// The seed of `stream` under `seed`: SplitMix64 of seed + (stream + 1) golden-ratio increments,
// so the streams of one seed, and one stream under nearby seeds, are unrelated. (Rng(seed) seeds
// its engine with the same mix at one increment.)
uint64_t stream_seed(uint64_t seed, Stream stream);

}  // namespace gairl
