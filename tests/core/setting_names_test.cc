// Enum settings (setting_names.h): parsed from their names once at load, errors naming the key
// and the allowed names, written back as the same strings.
#include "gairl/core/setting_names.h"

#include <gtest/gtest.h>

#include "gairl/core/error.h"
#include "gairl/core/settings.h"

namespace gairl {
namespace {

enum class NamesTestLoss { kHuber, kMse };
SettingNames<NamesTestLoss> setting_names(NamesTestLoss) {
  static constexpr SettingName<NamesTestLoss> names[] = {{NamesTestLoss::kHuber, "huber"},
                                                         {NamesTestLoss::kMse, "mse"}};
  return names;
}

enum class NamesTestReward { kPaper, kLogit, kNegative };
SettingNames<NamesTestReward> setting_names(NamesTestReward) {
  static constexpr SettingName<NamesTestReward> names[] = {
      {NamesTestReward::kPaper, "paper"},
      {NamesTestReward::kLogit, "logit"},
      {NamesTestReward::kNegative, "negative"}};
  return names;
}

struct NamesTestInner {
  NamesTestReward reward = NamesTestReward::kPaper;
  template <class V>
  void visit(V& v) {
    v("reward", reward);
  }
};

struct NamesTestSettings {
  int batch = 4;
  NamesTestLoss loss = NamesTestLoss::kHuber;
  NamesTestInner disc;
  template <class V>
  void visit(V& v) {
    v("batch", batch);
    v("loss", loss);
    v("disc", disc);
  }
  void validate(const SettingsContext& c) const {
    c.require(loss == NamesTestLoss::kHuber || batch > 1, "batch", "> 1 with loss = \"mse\"",
              batch);
  }
};

NamesTestSettings load_names(const std::string& text, const std::vector<std::string>& set = {}) {
  ConfigFile f = ConfigFile::parse(text, "cfg.toml");
  f.set_all(set);
  return f.section<NamesTestSettings>("dqn");
}

std::string names_error(const std::string& text, const std::vector<std::string>& set = {}) {
  try {
    load_names(text, set);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SettingNamesTest, NamesParseToEnumerators) {
  NamesTestSettings s = load_names("[dqn]\nloss = \"mse\"\ndisc = {reward = \"logit\"}\n");
  EXPECT_EQ(s.loss, NamesTestLoss::kMse);
  EXPECT_EQ(s.disc.reward, NamesTestReward::kLogit);
  NamesTestSettings d = load_names("");
  EXPECT_EQ(d.loss, NamesTestLoss::kHuber);
  EXPECT_EQ(d.disc.reward, NamesTestReward::kPaper);
}

TEST(SettingNamesTest, UnknownNameNamesKeyAndAllowedNames) {
  EXPECT_EQ(names_error("[dqn]\nloss = \"hubr\"\n"),
            "cfg.toml: [dqn] loss must be \"huber\" or \"mse\" (got \"hubr\"; did you mean "
            "\"huber\"?)");
  EXPECT_EQ(names_error("[dqn.disc]\nreward = \"sigmoid\"\n"),
            "cfg.toml: [dqn.disc] reward must be \"paper\", \"logit\" or \"negative\" (got "
            "\"sigmoid\")");
  // Not a string at all, and a name in the wrong case.
  EXPECT_EQ(names_error("[dqn]\nloss = 3\n"),
            "cfg.toml: [dqn] loss must be \"huber\" or \"mse\" (got 3)");
  EXPECT_EQ(names_error("[dqn]\nloss = \"MSE\"\n"),
            "cfg.toml: [dqn] loss must be \"huber\" or \"mse\" (got \"MSE\")");
}

TEST(SettingNamesTest, SetOverridesTakeBareAndQuotedNames) {
  EXPECT_EQ(load_names("[dqn]\nloss = \"huber\"\n", {"dqn.loss=mse"}).loss, NamesTestLoss::kMse);
  EXPECT_EQ(load_names("", {"dqn.disc.reward=\"negative\""}).disc.reward,
            NamesTestReward::kNegative);
  EXPECT_EQ(names_error("", {"dqn.loss=l1"}),
            "--set: [dqn] loss must be \"huber\" or \"mse\" (got \"l1\")");
}

TEST(SettingNamesTest, JsonAndTomlWriteTheSameStrings) {
  NamesTestSettings s;
  s.loss = NamesTestLoss::kMse;
  s.disc.reward = NamesTestReward::kNegative;
  const nlohmann::json j = settings_to_json(s);
  EXPECT_EQ(j.dump(), R"({"batch":4,"disc":{"reward":"negative"},"loss":"mse"})");
  const auto back =
      settings_from_json<NamesTestSettings>(j, SettingsContext{"x.json", "", nullptr});
  EXPECT_EQ(back.loss, NamesTestLoss::kMse);
  EXPECT_EQ(back.disc.reward, NamesTestReward::kNegative);
  const std::string toml = settings_to_toml(s, "dqn");
  EXPECT_EQ(toml, "[dqn]\nbatch = 4\nloss = \"mse\"\n\n[dqn.disc]\nreward = \"negative\"\n");
  EXPECT_EQ(load_names(toml).disc.reward, NamesTestReward::kNegative);
  // A JSON file with a name that is not one is refused like TOML.
  nlohmann::json bad = j;
  bad["loss"] = "l2";
  EXPECT_THROW(settings_from_json<NamesTestSettings>(bad, SettingsContext{"x.json", "", nullptr}),
               ConfigError);
  // require() in validate() shows a value by name too.
  EXPECT_EQ(names_error("[dqn]\nloss = \"mse\"\nbatch = 1\n"),
            "cfg.toml: [dqn] batch must be > 1 with loss = \"mse\" (got 1)");
}

TEST(SettingNamesTest, HelpersOutsideTheBinder) {
  EXPECT_EQ(setting_name(NamesTestReward::kLogit), "logit");
  EXPECT_EQ(setting_from_name<NamesTestReward>("negative"), NamesTestReward::kNegative);
  EXPECT_FALSE(setting_from_name<NamesTestReward>("Negative").has_value());
  EXPECT_EQ(setting_names_text({"a"}), "\"a\"");
  EXPECT_EQ(setting_names_text({"a", "b", "c"}), "\"a\", \"b\" or \"c\"");
  try {
    parse_setting_name<NamesTestLoss>("l1", "--loss");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "--loss must be \"huber\" or \"mse\" (got \"l1\")");
  }
  // nlohmann's conversion writes the name, not the number.
  nlohmann::json j = {{"loss", NamesTestLoss::kMse}};
  j["reward"] = NamesTestReward::kLogit;
  EXPECT_EQ(j.dump(), R"({"loss":"mse","reward":"logit"})");
}

}  // namespace
}  // namespace gairl
