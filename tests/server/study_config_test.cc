// The study file (server/study_config.h): what it reads, and a clear ConfigError naming the file,
// the key and the expected value for every bad key or value.
#include "gairl/server/study_config.h"

#include <gtest/gtest.h>

#include "gairl/core/error.h"
#include "study_fixture.h"

namespace gairl::test {
namespace {

class StudyConfigTest : public StudyDirTest {};

TEST_F(StudyConfigTest, ReadsStepsConditionsAndDefaults) {
  const StudyConfig s = load_study_config(study_file());
  EXPECT_EQ(s.name, "unit");
  EXPECT_EQ(s.seed, 3u);
  EXPECT_EQ(s.participant_param, "PID");
  EXPECT_EQ(s.max_concurrent, 2);
  EXPECT_EQ(s.max_participants, 1000);
  EXPECT_EQ(s.session_order, "latin_square");
  ASSERT_EQ(s.steps.size(), 6u);
  EXPECT_EQ(s.steps[0].id, "consent");  // the type is the default id
  EXPECT_EQ(s.steps[0].text, "Do you agree?\n");
  EXPECT_EQ(s.steps[1].text, "Press keys.\n");
  EXPECT_EQ(s.steps[2].env, "CartPole-v1");  // from the session's resolved GAIRL config
  EXPECT_DOUBLE_EQ(s.steps[3].session.minutes, 1.0);
  EXPECT_EQ(s.steps[3].session.set, std::vector<std::string>{"alpha=0.5"});
  EXPECT_EQ(s.steps[3].session.credit, "deep_tamer");
  ASSERT_EQ(s.steps[4].items.size(), 3u);
  EXPECT_EQ(s.steps[4].items[0].points, 21);
  EXPECT_TRUE(s.steps[4].items[0].required);
  EXPECT_FALSE(s.steps[4].items[2].required);
  EXPECT_EQ(s.steps[4].items[2].max_chars, 10);
  EXPECT_EQ(s.steps[5].code, "DONE-42");
  ASSERT_EQ(s.conditions.size(), 2u);
  EXPECT_EQ(s.conditions[1].set, std::vector<std::string>{"alpha=0.1"});
  EXPECT_EQ(s.session_steps(), (std::vector<int>{2, 3}));
  EXPECT_EQ(s.step_index("tlx"), 4);
  EXPECT_EQ(s.step_index("nope"), -1);
}

TEST_F(StudyConfigTest, NoConditionsMeansOneDefaultAndZeroConcurrentMeansTheCores) {
  const std::string text = kStudyToml;
  write("study.toml", text.substr(0, text.find("[[conditions]]")));
  std::string t = text.substr(0, text.find("[[conditions]]"));
  t.replace(t.find("max_concurrent = 2"), 18, "max_concurrent = 0");
  write("study.toml", t);
  const StudyConfig s = load_study_config(dir_ / "study.toml");
  ASSERT_EQ(s.conditions.size(), 1u);
  EXPECT_EQ(s.conditions[0].name, "default");
  EXPECT_GE(s.max_concurrent, 1);
}

TEST_F(StudyConfigTest, TheShippedExampleLoads) {
  const StudyConfig s = load_study_config(std::filesystem::path(GAIRL_SOURCE_DIR) / "configs" /
                                          "study" / "example.toml");
  EXPECT_EQ(s.conditions.size(), 2u);
  ASSERT_EQ(s.session_steps().size(), 2u);
  EXPECT_EQ(s.steps[static_cast<size_t>(s.session_steps()[0])].env, "CartPole-v1");
  EXPECT_EQ(s.steps[static_cast<size_t>(s.session_steps()[1])].env, "MountainCar-v0");
  const StudyStep& tlx = s.steps[static_cast<size_t>(s.step_index("tlx-cartpole"))];
  EXPECT_EQ(tlx.items.size(), 6u);  // NASA-TLX's six scales
  EXPECT_NE(s.steps[0].text.find("Consent"), std::string::npos) << s.steps[0].text;
}

struct BadStudyCase {
  const char* from;
  const char* to;
  std::vector<const char*> expect;  // substrings of the message
};

TEST_F(StudyConfigTest, EveryBadKeyOrValueIsAConfigErrorNamingFileKeyAndExpectation) {
  const std::vector<BadStudyCase> cases = {
      {"name = \"unit\"", "nam = \"unit\"", {"study.toml", "unknown key 'nam'"}},
      {"name = \"unit\"", "name = \"a b\"", {"study.toml", "name", "letters, digits"}},
      {"seed = 3", "seed = -1", {"seed", ">= 0"}},
      {"seed = 3", "seed = \"x\"", {"seed", "integer"}},
      {"participant_param = \"PID\"", "participant_param = \"t\"", {"participant_param", "\"t\""}},
      {"max_concurrent = 2", "max_concurrent = 5000", {"max_concurrent", "[0, 1024]"}},
      {"max_concurrent = 2",
       "max_concurrent = 2\nmax_participants = 0",
       {"max_participants", "[1, 100000]"}},
      {"max_concurrent = 2",
       "max_concurrent = 2\nsession_order = \"random\"",
       {"session_order", "latin_square or as_listed"}},
      {"type = \"consent\"",
       "type = \"consnt\"",
       {"[steps[0]]", "type", "must be consent, instructions"}},
      {"text_file = \"consent.md\"",
       "text_file = \"missing.md\"",
       {"[steps[0]]", "text_file", "no such file"}},
      {"text_file = \"consent.md\"",
       "text_file = \"consent.md\"\nseconds = 3",
       {"[steps[0]]", "unknown key 'seconds'"}},
      {"id = \"first\"\nminutes = 1", "id = \"first\"\nminutes = 0", {"[steps[2]]", "minutes"}},
      {"id = \"first\"\nminutes = 1",
       "id = \"first\"\nminutes = 1\ncredit = \"late\"",
       {"[steps[2]]", "credit", "shown or deep_tamer"}},
      {"id = \"first\"\nminutes = 1",
       "id = \"first\"\nminutes = 1\nfps = 0",
       {"[steps[2]]", "fps", "(0, 1000]"}},
      {"id = \"second\"", "id = \"first\"", {"[steps[3]]", "id", "used by an earlier step"}},
      {"set = [\"alpha=0.5\"]",
       "set = [\"dqn.batch_sise=3\"]",
       {"study.toml", "[steps[3]]", "session \"second\"", "condition \"a\"", "batch_sise"}},
      {"points = 21", "points = 1", {"[steps[4].items[0]]", "points", "[2, 101]"}},
      {"kind = \"likert\"",
       "kind = \"slider\"",
       {"[steps[4].items[0]]", "kind", "likert, choice or text"}},
      {"options = [\"good/bad\", \"goal/fail\"]",
       "options = [\"good/bad\"]",
       {"[steps[4].items[1]]", "options", "at least 2"}},
      {"label = \"Keys used\"",
       "label = \"Keys used\"\npoints = 5",
       {"[steps[4].items[1]]", "points", "likert items only"}},
      {"id = \"keys\"",
       "id = \"mental\"",
       {"[steps[4].items[1]]", "id", "used by an earlier item"}},
      {"max_chars = 10", "max_chars = 0", {"max_chars", "[1, 10000]"}},
      {"code = \"DONE-42\"",
       "redirect_url = \"ftp://x\"",
       {"[steps[5]]", "redirect_url", "http:// or https://"}},
      {"code = \"DONE-42\"", "", {"[steps[5]]", "code and/or redirect_url"}},
      {"type = \"completion\"\ncode = \"DONE-42\"",
       "type = \"instructions\"\ntext_file = \"consent.md\"",
       {"the last step must be a completion step"}},
      {"type = \"instructions\"",
       "type = \"consent\"",
       {"[steps[1]]", "consent must be the first step"}},
      {"name = \"b\"", "name = \"a\"", {"[conditions[1]]", "name", "used by an earlier condition"}},
      {"set = [\"alpha=0.1\"]", "set = [\"alpha=-1\"]", {"condition \"b\"", "alpha"}},
      {"name = \"b\"", "name = \"b\"\ncredit = \"x\"", {"[conditions[1]]", "credit"}},
      {"name = \"b\"", "nme = \"b\"", {"[conditions[1]]", "unknown key 'nme'"}},
  };
  for (const BadStudyCase& c : cases) {
    const std::string msg = load_error(c.from, c.to);
    EXPECT_FALSE(msg.empty()) << c.from << " -> " << c.to;
    for (const char* want : c.expect)
      EXPECT_NE(msg.find(want), std::string::npos) << msg << c.from << " -> " << c.to;
  }
}

TEST_F(StudyConfigTest, APracticeStepNeedsAKnownTask) {
  const std::string msg = load_error("type = \"instructions\"\ntext_file = \"instructions.md\"",
                                     "type = \"practice\"\nenv = \"NoSuchTask-v9\"");
  EXPECT_NE(msg.find("[steps[1]]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("env"), std::string::npos) << msg;
  EXPECT_NE(msg.find("NoSuchTask-v9"), std::string::npos) << msg;
  const StudyConfig s = load_study_config(study_file(
      "type = \"instructions\"\ntext_file = \"instructions.md\"", "type = \"practice\""));
  EXPECT_EQ(s.steps[1].env, "CartPole-v1");  // the first session's task by default
  EXPECT_DOUBLE_EQ(s.steps[1].seconds, 60);
}

}  // namespace
}  // namespace gairl::test
