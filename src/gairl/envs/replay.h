// Replaying reference episodes (the format of tests/data/reference/README.md) through our
// environments: start from the recorded state and draws, apply the recorded actions, and write
// what our environment produced in the same format. Used by `gairl env replay` and the tests.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gairl/core/space.h"
#include "gairl/envs/env.h"

namespace gairl {

struct ReplayedEpisode {
  Vec reset_obs;                  // what reset_replay returned
  std::vector<StepResult> steps;  // one per applied action; stops early when the episode ends
  double episode_return = 0;      // sum of the rewards, in step order
};

// One recorded action: an integer for Discrete(n), a list of dim numbers for a Box. Throws IoError
// "<where>: expected an integer in Discrete(2), got 2.5" (and the like for a Box).
Action action_from_json(const Space& space, const nlohmann::json& value, const std::string& where);

// Starts `env` from `episode` (Env::reset_replay) and applies its recorded `actions` until they
// run out or the episode terminates or is truncated. `where` names the episode in error messages,
// e.g. "IN.json: episodes[3]"; errors keep their type and gain that prefix.
ReplayedEpisode replay_episode(Env& env, const nlohmann::json& episode, const std::string& where);

// The episode's JSON with reset_obs, obs, rewards, terminated, truncated, episode_return and
// length replaced by `replayed`; every other field is kept as recorded.
nlohmann::json episode_to_json(const nlohmann::json& episode, const ReplayedEpisode& replayed);

// How our replay of one episode compares with the recording.
struct ReplayComparison {
  int reference_length = 0;    // steps recorded
  int length = 0;              // steps we produced
  double max_obs_diff = 0;     // max |ours − recorded| over the common steps and reset_obs
  double max_reward_diff = 0;  // max |ours − recorded| over the common steps
  bool flags_equal = true;     // terminated/truncated identical on the common steps
  bool comparable = true;      // false when the recording's obs/rewards/flags are malformed
};
ReplayComparison compare_episode(const nlohmann::json& recorded, const ReplayedEpisode& replayed);

// The whole document: reads `env_id`, makes that environment and replays every entry of
// `episodes`. `file` names the input in error messages ("IN.json: episodes[3].actions[17]: …").
// `comparisons`, when given, receives one entry per episode.
nlohmann::json replay_document(const nlohmann::json& doc, const std::string& file,
                               std::vector<ReplayComparison>* comparisons = nullptr);

}  // namespace gairl
