// The part texts of the live page, one row per part.
#include "gairl/server/part_texts.h"

#include <fmt/format.h>

#include <array>

#include "gairl/core/error.h"

namespace gairl {

namespace {

struct PartTextRow {
  int part;
  bool prefilled;  // the text for a run with part2.prefill (Part 2 only)
  const char* title;
  // {agent}: DQN or TD3; {alpha1}, {alpha}: H's weights; {prefill}: the setting's value, {what}:
  // what the buffer starts with.
  const char* text;
};

constexpr std::array<PartTextRow, 3> kPartTextRows = {{
    {1, false, "Part 1: imitating the demonstrations",
     "The agent on screen is the GAIL generator: a policy learning to act like the "
     "demonstrations, rewarded by a discriminator that tells its steps from theirs. Your presses "
     "train H, a network that learns to predict your judgement of a step; in this part H is only "
     "a small nudge in the agent's reward (weight α₁ = {alpha1}), so mostly you are teaching H "
     "what good and bad steps look like. Judge what you see: press good or bad soon after a "
     "step, goal or fail when an episode ends that way."},
    {2, false, "Part 2: a new agent learns from GAIL and from you",
     "A new {agent} agent starts here from scratch, as in the paper: it learns on c_gairl = "
     "c_gail + α·H, the discriminator's reward from Part 1 plus H's prediction of your "
     "judgement with weight α = {alpha}. Because it starts over, its returns begin low and the "
     "curve drops at the switch: that is the new agent, not your feedback going wrong. Your "
     "presses still train H, and H is now α of the reward the agent maximises: they steer it "
     "directly."},
    {2, true, "Part 2: a new agent learns from GAIL and from you",
     "A new {agent} agent starts here. Unlike the paper's, it does not start with an empty "
     "memory: its replay buffer already holds {what} (part2.prefill = \"{prefill}\"), and it "
     "learns from them on c_gairl = c_gail + α·H, the discriminator's reward from Part 1 plus "
     "H's prediction of your judgement with weight α = {alpha}. It still has to learn its own "
     "values, so its returns may begin low and the curve may drop at the switch: that is the new "
     "agent, not your feedback going wrong. Your presses still train H, and H is now α of the "
     "reward the agent maximises: they steer it directly."},
}};

std::string part_text_number(double x) { return fmt::format("{:g}", x); }

}  // namespace

nlohmann::json part_text_json(const PartTextFacts& facts, int part) {
  const bool prefilled = part == 2 && facts.prefill != "none";
  for (const PartTextRow& row : kPartTextRows) {
    if (row.part != part || row.prefilled != prefilled) continue;
    const char* what = facts.prefill == "demos"
                           ? "the demonstrations' steps"
                           : "the demonstrations' steps and Part 1's generator steps";
    return {{"part", row.part},
            {"title", row.title},
            {"text",
             fmt::format(fmt::runtime(row.text), fmt::arg("agent", facts.discrete ? "DQN" : "TD3"),
                         fmt::arg("alpha1", part_text_number(facts.alpha1)),
                         fmt::arg("alpha", part_text_number(facts.alpha)),
                         fmt::arg("prefill", facts.prefill), fmt::arg("what", what))}};
  }
  throw InvalidState(fmt::format("part texts: no part {} (expected 1 or 2)", part));
}

nlohmann::json part_texts_json(const PartTextFacts& facts) {
  nlohmann::json out = nlohmann::json::array();
  for (int part : {1, 2}) out.push_back(part_text_json(facts, part));
  return out;
}

int part_of_phase(const std::string& phase) {
  if (phase == "part1") return 1;
  if (phase == "part2") return 2;
  return 0;
}

}  // namespace gairl
