// The texts the live page shows as each part of a GAIRL run starts (the "part" event, also in
// /api/state): what the agent on screen is, why Part 2's agent starts over, and what a key press
// changes now. All of them are in one table (part_texts.cc).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace gairl {

// What the texts are filled in with.
struct PartTextFacts {
  bool discrete = true;  // Part 2's agent is DQN (discrete actions) or TD3 (continuous)
  double alpha1 = 0.05;  // α₁: H's weight in Part 1's reward
  double alpha = 1.0;    // α: H's weight in Part 2's reward c_gairl = c_gail + α·H
  // part2.prefill's name: "none" (the paper's form: Part 2's agent starts with an empty replay
  // buffer), "demos" or "demos+part1" (Part 2's text says what its buffer starts with).
  std::string prefill = "none";
};

// [{"part": 1, "title": …, "text": …}, {"part": 2, …}].
nlohmann::json part_texts_json(const PartTextFacts& facts);

// Part `part` (1 or 2) of part_texts_json's list; InvalidState for another number.
nlohmann::json part_text_json(const PartTextFacts& facts, int part);

// 1 or 2 for a run's phase name ("part1", "part2"); 0 for anything else (replay, watch).
int part_of_phase(const std::string& phase);

}  // namespace gairl
