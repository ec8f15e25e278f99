// Replaying reference documents: whole-document reproduction for the classic tasks, early stop,
// and the errors that name the file, episode and field at fault.
#include "gairl/envs/replay.h"

#include <gtest/gtest.h>

#include <string>

#include "gairl/core/error.h"
#include "gairl/envs/registry.h"
#include "reference.h"

namespace gairl {
namespace {

template <class E>
std::string replay_error_of(const nlohmann::json& doc) {
  try {
    replay_document(doc, "IN.json");
  } catch (const E& e) {
    return e.what();
  }
  return "(no error of the expected type)";
}

nlohmann::json small_cartpole_doc() {
  return {{"env_id", "CartPole-v1"},
          {"episodes",
           {{{"seed", 0},
             {"initial_state", {0.01, 0.0, 0.02, 0.0}},
             {"actions", {1, 0, 1, 1}},
             {"obs", nlohmann::json::array()}}}}};
}

TEST(ReplayTest, ReplayedClassicDocumentsMatchTheirRecordings) {
  for (const char* id : {"CartPole-v1", "MountainCar-v0"}) {
    SCOPED_TRACE(id);
    const nlohmann::json doc = testing::load_gymnasium_reference(id);
    std::vector<ReplayComparison> cmp;
    const nlohmann::json out = replay_document(doc, id, &cmp);
    ASSERT_EQ(cmp.size(), doc["episodes"].size());
    for (const ReplayComparison& c : cmp) {
      EXPECT_TRUE(c.comparable);
      EXPECT_EQ(c.length, c.reference_length);
      EXPECT_LT(c.max_obs_diff, 1e-6);
      EXPECT_EQ(c.max_reward_diff, 0.0);
      EXPECT_TRUE(c.flags_equal);
    }
    // Same document shape: the recorded fields survive, ours replace the outputs.
    EXPECT_EQ(out["env_id"], doc["env_id"]);
    EXPECT_EQ(out["reference"], doc["reference"]);
    for (size_t e = 0; e < doc["episodes"].size(); ++e) {
      const auto &a = out["episodes"][e], &b = doc["episodes"][e];
      EXPECT_EQ(a["actions"], b["actions"]);
      EXPECT_EQ(a["initial_state"], b["initial_state"]);
      EXPECT_EQ(a["rewards"], b["rewards"]);
      EXPECT_EQ(a["terminated"], b["terminated"]);
      EXPECT_EQ(a["truncated"], b["truncated"]);
      EXPECT_EQ(a["length"], b["length"]);
      EXPECT_EQ(a["episode_return"].get<double>(), b["episode_return"].get<double>());
    }
  }
}

TEST(ReplayTest, StopsWhereTheEpisodeEnds) {
  nlohmann::json doc = small_cartpole_doc();
  doc["episodes"][0]["initial_state"] = {2.39, 1.0, 0.0, 0.0};  // leaves the track at once
  const nlohmann::json out = replay_document(doc, "IN.json");
  const auto& ep = out["episodes"][0];
  EXPECT_EQ(ep["length"], 1);
  EXPECT_EQ(ep["obs"].size(), 1u);
  EXPECT_EQ(ep["terminated"][0], true);
  EXPECT_EQ(ep["episode_return"], 1.0);
  EXPECT_EQ(ep["actions"].size(), 4u);  // the input's actions are kept as recorded
}

TEST(ReplayTest, MalformedActionsNameEpisodeIndexAndSpace) {
  nlohmann::json doc = small_cartpole_doc();
  doc["episodes"].push_back(doc["episodes"][0]);
  doc["episodes"][1]["actions"][2] = 2.5;
  EXPECT_EQ(replay_error_of<IoError>(doc),
            "IN.json: episodes[1].actions[2]: expected an integer in Discrete(2), got 2.5");
  doc["episodes"][1]["actions"][2] = 2;
  EXPECT_EQ(replay_error_of<IoError>(doc),
            "IN.json: episodes[1].actions[2]: expected an integer in Discrete(2), got 2");
  doc["episodes"][1]["actions"][2] = {0.5};
  EXPECT_NE(replay_error_of<IoError>(doc).find("episodes[1].actions[2]"), std::string::npos);
  doc["episodes"][1]["actions"] = "0101";
  EXPECT_NE(replay_error_of<IoError>(doc).find("episodes[1].actions: expected an array"),
            std::string::npos);
}

TEST(ReplayTest, MalformedDocumentsNameTheField) {
  nlohmann::json doc = small_cartpole_doc();
  doc.erase("env_id");
  EXPECT_NE(replay_error_of<IoError>(doc).find("IN.json: env_id:"), std::string::npos);
  doc = small_cartpole_doc();
  doc["env_id"] = "CartPole-v7";
  const std::string unknown = replay_error_of<ConfigError>(doc);
  EXPECT_NE(unknown.find("IN.json: env_id: unknown environment id 'CartPole-v7'"),
            std::string::npos)
      << unknown;
  doc = small_cartpole_doc();
  doc["episodes"] = nlohmann::json::array({5});
  EXPECT_NE(replay_error_of<IoError>(doc).find("IN.json: episodes[0]: expected an episode object"),
            std::string::npos);
  doc["episodes"] = {{"not", "a list"}};
  EXPECT_NE(replay_error_of<IoError>(doc).find("IN.json: episodes: expected an array"),
            std::string::npos);
  doc = small_cartpole_doc();
  doc["episodes"][0].erase("initial_state");
  EXPECT_NE(replay_error_of<IoError>(doc).find("IN.json: episodes[0]: initial_state: missing"),
            std::string::npos);
  EXPECT_THROW(replay_document(nlohmann::json::array(), "IN.json"), IoError);
}

TEST(ReplayTest, BoxActionsNeedTheRightNumberOfFiniteValues) {
  const Space box = Space::box(2, -1.f, 1.f);
  Action a = action_from_json(box, {0.5, 3.0}, "x");  // out of bounds: the task clips
  ASSERT_EQ(a.values.size(), 2);
  EXPECT_EQ(a.values(1), 3.f);
  EXPECT_THROW(action_from_json(box, {0.5}, "x"), IoError);
  EXPECT_THROW(action_from_json(box, {0.5, "a"}, "x"), IoError);
  EXPECT_THROW(action_from_json(box, 1, "x"), IoError);
  try {
    action_from_json(box, {0.5, 1.0, 2.0}, "IN.json: episodes[0].actions[3]");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("IN.json: episodes[0].actions[3]: expected a list of 2"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace gairl
