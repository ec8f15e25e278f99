// Settings binding: TOML loading, every error message, overrides, JSON and TOML output.
#include "gairl/core/settings.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "gairl/core/error.h"

namespace gairl {
namespace {

struct NetSettings {
  std::vector<int> hidden = {100, 100};  // units per hidden layer
  std::string activation = "tanh";       // tanh or relu
  template <class V>
  void visit(V& v) {
    v("hidden", hidden);
    v("activation", activation);
  }
  void validate(const SettingsContext& c) const {
    c.require(!hidden.empty(), "hidden", "a non-empty array", hidden);
    c.require(activation == "tanh" || activation == "relu", "activation", "\"tanh\" or \"relu\"",
              activation);
  }
  bool operator==(const NetSettings&) const = default;
};

struct TestSettings {
  int batch_size = 64;                         // transitions per gradient step
  int64_t total_steps = 50'000;                // environment steps
  double learning_rate = 1e-4;                 // Adam step size
  float tau = 0.005f;                          // Polyak factor
  bool double_q = false;                       // Double DQN targets
  std::string loss = "huber";                  // huber or mse
  std::vector<double> schedule = {1.0, 0.05};  // ε start, end
  std::vector<std::string> tags;               // free labels
  NetSettings net;                             // Q network
  template <class V>
  void visit(V& v) {
    v("batch_size", batch_size);
    v("total_steps", total_steps);
    v("learning_rate", learning_rate, limits::kAnyNumber);  // (non-finite round trips below)
    v("tau", tau);
    v("double_q", double_q);
    v("loss", loss);
    v("schedule", schedule, limits::kAnyNumber);
    v("tags", tags);
    v("net", net);
  }
  void validate(const SettingsContext& c) const {
    c.require(batch_size > 0, "batch_size", "> 0", batch_size);
  }
  bool operator==(const TestSettings&) const = default;
};

struct Twice {
  int a = 0;
  template <class V>
  void visit(V& v) {
    v("a", a);
    v("a", a);
  }
};

// Numbers with limits (setting_limits.h) and without.
struct LimitedSettings {
  std::vector<int> hidden = {100};
  int updates = 20;
  double lr = 1e-3;
  double gain = 1;                                            // no limit: must be finite
  double optimal = std::numeric_limits<double>::quiet_NaN();  // nan = not given
  int64_t anything = 0;                                       // no limit
  template <class V>
  void visit(V& v) {
    v("hidden", hidden, limits::kWidth);
    v("updates", updates, limits::kUpdatesOrZero);
    v("lr", lr, limits::kRate);
    v("gain", gain);
    v("optimal", optimal, limits::kOptional);
    v("anything", anything);
  }
};

TestSettings load(const std::string& toml_text, const std::string& section = "dqn") {
  return ConfigFile::parse(toml_text, "cfg.toml").section<TestSettings>(section);
}

std::string error_of(const std::string& toml_text, const std::string& section = "dqn") {
  try {
    load(toml_text, section);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string override_error(const std::string& assignment) {
  try {
    ConfigFile f;
    f.set(assignment);
    f.section<TestSettings>("dqn");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SettingsTest, AbsentSectionKeepsDefaults) {
  EXPECT_EQ(load("[td3]\nbatch_size = 3\n"), TestSettings{});
  EXPECT_EQ(load(""), TestSettings{});
}

TEST(SettingsTest, LoadsEveryFieldType) {
  TestSettings s = load(R"(
[dqn]
batch_size = 32
total_steps = 6_000_000_000
learning_rate = 2.3e-3
tau = 0.5
double_q = true
loss = "mse"
schedule = [0.9, 0.01]
tags = ["a", "b c"]
[dqn.net]
hidden = [256, 256, 64]
activation = "relu"
)");
  EXPECT_EQ(s.batch_size, 32);
  EXPECT_EQ(s.total_steps, 6'000'000'000);
  EXPECT_DOUBLE_EQ(s.learning_rate, 2.3e-3);
  EXPECT_FLOAT_EQ(s.tau, 0.5f);
  EXPECT_TRUE(s.double_q);
  EXPECT_EQ(s.loss, "mse");
  EXPECT_EQ(s.schedule, (std::vector<double>{0.9, 0.01}));
  EXPECT_EQ(s.tags, (std::vector<std::string>{"a", "b c"}));
  EXPECT_EQ(s.net.hidden, (std::vector<int>{256, 256, 64}));
  EXPECT_EQ(s.net.activation, "relu");
  // Keys left out keep their defaults; inline tables work for nested structs.
  TestSettings t = load("[dqn]\nnet = { activation = \"relu\" }\n");
  EXPECT_EQ(t.net.hidden, (std::vector<int>{100, 100}));
  EXPECT_EQ(t.net.activation, "relu");
  EXPECT_EQ(t.batch_size, 64);
}

TEST(SettingsTest, DottedSectionPath) {
  TestSettings s = load("[agents.dqn]\nbatch_size = 7\n", "agents.dqn");
  EXPECT_EQ(s.batch_size, 7);
  EXPECT_EQ(error_of("agents = 3\n", "agents.dqn"),
            "cfg.toml: agents must be a table (got 3, an integer)");
  EXPECT_EQ(error_of("[agents]\ndqn = [1]\n", "agents.dqn"),
            "cfg.toml: [agents] dqn must be a table (got [1], an array)");
}

TEST(SettingsTest, UnknownKeyNamesFileTableKeyAndKnownKeys) {
  EXPECT_EQ(error_of("[dqn]\nbath_size = 3\n"),
            "cfg.toml: [dqn] unknown key 'bath_size' (known: batch_size, total_steps, "
            "learning_rate, tau, double_q, loss, schedule, tags, net; did you mean "
            "'batch_size'?)");
  EXPECT_EQ(error_of("[dqn.net]\nwidth = 3\n"),
            "cfg.toml: [dqn.net] unknown key 'width' (known: hidden, activation)");
  EXPECT_EQ(settings_keys<NetSettings>(), (std::vector<std::string>{"hidden", "activation"}));
}

TEST(SettingsTest, WrongTypesNameExpectedTypeAndValue) {
  EXPECT_EQ(error_of("[dqn]\nbatch_size = 3.5\n"),
            "cfg.toml: [dqn] batch_size must be an integer (got 3.5)");
  EXPECT_EQ(error_of("[dqn]\nbatch_size = \"64\"\n"),
            "cfg.toml: [dqn] batch_size must be an integer (got \"64\")");
  EXPECT_EQ(error_of("[dqn]\nbatch_size = 3_000_000_000\n"),
            "cfg.toml: [dqn] batch_size must be an integer in [-2147483648, 2147483647] (got "
            "3000000000)");
  EXPECT_EQ(error_of("[dqn]\nlearning_rate = \"fast\"\n"),
            "cfg.toml: [dqn] learning_rate must be a number (got \"fast\")");
  EXPECT_EQ(error_of("[dqn]\ntau = 1e300\n"),
            "cfg.toml: [dqn] tau must be a number within float32 range (got 1e+300)");
  EXPECT_EQ(error_of("[dqn]\ndouble_q = 1\n"),
            "cfg.toml: [dqn] double_q must be true or false (got 1)");
  EXPECT_EQ(error_of("[dqn]\nloss = 3\n"), "cfg.toml: [dqn] loss must be a string (got 3)");
  EXPECT_EQ(error_of("[dqn]\nschedule = 0.5\n"),
            "cfg.toml: [dqn] schedule must be an array of numbers (got 0.5)");
  EXPECT_EQ(error_of("[dqn]\ntags = [\"a\", 2]\n"),
            "cfg.toml: [dqn] tags[1] must be a string (got 2)");
  EXPECT_EQ(error_of("[dqn.net]\nhidden = [100, 2.5]\n"),
            "cfg.toml: [dqn.net] hidden[1] must be an integer (got 2.5)");
  EXPECT_EQ(error_of("[dqn]\nnet = \"big\"\n"),
            "cfg.toml: [dqn] net must be a table (got \"big\")");
  EXPECT_EQ(error_of("[dqn]\nloss = 1979-05-27\n"),
            "cfg.toml: [dqn] loss is a TOML date or time, which no setting takes (got 1979-05-27)");
}

TEST(SettingsTest, IntForDoubleAndIntegralFloatForIntAreAccepted) {
  TestSettings s = load("[dqn]\nlearning_rate = 1\nbatch_size = 64.0\ntotal_steps = 1e6\n");
  EXPECT_EQ(s.learning_rate, 1.0);
  EXPECT_EQ(s.batch_size, 64);
  EXPECT_EQ(s.total_steps, 1'000'000);
  TestSettings t = load("[dqn]\nschedule = [1, 0]\ntau = 1\n");
  EXPECT_EQ(t.schedule, (std::vector<double>{1.0, 0.0}));
  EXPECT_EQ(t.tau, 1.0f);
}

TEST(SettingsTest, ValidateRunsNestedStructsAndPresets) {
  EXPECT_EQ(error_of("[td3]\nbatch_size = -3\n", "td3"),
            "cfg.toml: [td3] batch_size must be > 0 (got -3)");
  EXPECT_EQ(error_of("[dqn.net]\nhidden = []\n"),
            "cfg.toml: [dqn.net] hidden must be a non-empty array (got [])");
  EXPECT_EQ(error_of("[dqn.net]\nactivation = \"elu\"\n"),
            "cfg.toml: [dqn.net] activation must be \"tanh\" or \"relu\" (got \"elu\")");
  // Binding onto a preset keeps the preset's values and still validates them.
  TestSettings preset;
  preset.batch_size = 256;
  ConfigFile::parse("[dqn]\nloss = \"mse\"\n", "cfg.toml").section("dqn", preset);
  EXPECT_EQ(preset.batch_size, 256);
  EXPECT_EQ(preset.loss, "mse");
  preset.batch_size = 0;
  EXPECT_THROW(ConfigFile().section("dqn", preset), ConfigError);
  try {
    validate_settings(preset, SettingsContext{"code", "dqn"});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "code: [dqn] batch_size must be > 0 (got 0)");
  }
}

TEST(SettingsTest, OverridesApplyBeforeBinding) {
  ConfigFile f = ConfigFile::parse("[dqn]\nbatch_size = 16\nloss = \"mse\"\n", "cfg.toml");
  f.set_all({"dqn.batch_size=32", "dqn.net.hidden=[256, 256]", "dqn.net.activation=relu",
             "dqn.loss=\"huber\"", " dqn.double_q = true ", "dqn.tags=[\"x\"]", "seed=3"});
  TestSettings s = f.section<TestSettings>("dqn");
  EXPECT_EQ(s.batch_size, 32);
  EXPECT_EQ(s.net.hidden, (std::vector<int>{256, 256}));
  EXPECT_EQ(s.net.activation, "relu");
  EXPECT_EQ(s.loss, "huber");
  EXPECT_TRUE(s.double_q);
  EXPECT_EQ(s.tags, (std::vector<std::string>{"x"}));
  EXPECT_TRUE(f.has("seed"));
  EXPECT_TRUE(f.has("dqn.net.hidden"));
  EXPECT_FALSE(f.has("dqn.net.width"));
  // Raw tables take overrides too, and report the key that was set.
  toml::table raw;
  EXPECT_EQ(apply_override(raw, "a.b.c=1.5"), "a.b.c");
  EXPECT_EQ(raw["a"]["b"]["c"].value<double>(), 1.5);
}

TEST(SettingsTest, OverriddenKeysAreBlamedOnSet) {
  ConfigFile f = ConfigFile::parse("[dqn]\nbatch_size = 16\n", "cfg.toml");
  f.set("dqn.batch_size=-3");
  try {
    f.section<TestSettings>("dqn");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "--set: [dqn] batch_size must be > 0 (got -3)");
  }
  EXPECT_EQ(override_error("dqn.net={hidden=[1], depth=2}"),
            "--set: [dqn.net] unknown key 'depth' (known: hidden, activation)");
  EXPECT_EQ(override_error("dqn.bath_size=1"),
            "--set: [dqn] unknown key 'bath_size' (known: batch_size, total_steps, "
            "learning_rate, tau, double_q, loss, schedule, tags, net; did you mean "
            "'batch_size'?)");
}

TEST(SettingsTest, MalformedOverridesAreClearErrors) {
  EXPECT_EQ(override_error("dqn.batch_size"),
            "--set 'dqn.batch_size': expected KEY=VALUE, e.g. dqn.batch_size=32");
  EXPECT_EQ(override_error("=3"),
            "--set '=3': malformed key '' (expected names of letters, digits, '_' or '-' "
            "joined by '.', e.g. dqn.batch_size)");
  EXPECT_NE(override_error("dqn..x=1").find("malformed key 'dqn..x'"), std::string::npos);
  EXPECT_NE(override_error("dqn.bat ch=1").find("malformed key"), std::string::npos);
  EXPECT_EQ(override_error("dqn.batch_size="), "--set 'dqn.batch_size=': missing value after '='");
  std::string e = override_error("dqn.net.hidden=[256,");
  EXPECT_EQ(e.rfind("--set 'dqn.net.hidden=[256,': value '[256,' is not a TOML value (", 0), 0u)
      << e;
  ConfigFile f = ConfigFile::parse("[dqn]\nbatch_size = 16\n", "cfg.toml");
  try {
    f.set("dqn.batch_size.x=1");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "--set 'dqn.batch_size.x=1': 'dqn.batch_size' is an integer, not a table");
  }
  // A table the override had to create is blamed on --set, not on the file.
  EXPECT_EQ(override_error("dqn.batch_size.x=1"),
            "--set: [dqn] batch_size must be an integer (got {x = 1})");
  // A bare word is a string, which the binder then rejects for an int field.
  EXPECT_EQ(override_error("dqn.batch_size=big"),
            "--set: [dqn] batch_size must be an integer (got \"big\")");
}

TEST(SettingsTest, JsonRoundTripIsExact) {
  TestSettings s;
  s.batch_size = 17;
  s.total_steps = 1LL << 40;
  s.learning_rate = 1.0 / 3.0;
  s.tau = 0.1f;
  s.tags = {"x", "ü"};
  s.net.hidden = {3};
  nlohmann::json j = settings_to_json(s);
  EXPECT_EQ(j["batch_size"], 17);
  EXPECT_EQ(j["total_steps"], 1LL << 40);
  EXPECT_EQ(j["net"]["hidden"], nlohmann::json::array({3}));
  EXPECT_EQ(j["tau"].dump(), "0.1");  // the float's decimal, not 0.10000000149011612
  EXPECT_EQ(j.size(), 9u);
  TestSettings back = settings_from_json<TestSettings>(nlohmann::json::parse(j.dump()),
                                                       SettingsContext{"ckpt.json", "config"});
  EXPECT_EQ(back, s);
  // Non-finite numbers survive as strings.
  s.learning_rate = std::numeric_limits<double>::infinity();
  s.schedule = {-std::numeric_limits<double>::infinity(), 2.0};
  j = settings_to_json(s);
  EXPECT_EQ(j["learning_rate"], "inf");
  EXPECT_EQ(j["schedule"][0], "-inf");
  back = settings_from_json<TestSettings>(nlohmann::json::parse(j.dump()), {});
  EXPECT_EQ(back, s);
}

TEST(SettingsTest, JsonReadIsStrict) {
  SettingsContext ctx{"ckpt.json", "config.dqn"};
  try {
    settings_from_json<TestSettings>(nlohmann::json{{"batch", 3}}, ctx);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("ckpt.json: [config.dqn] unknown key 'batch' (", 0), 0u);
  }
  try {
    settings_from_json<TestSettings>(nlohmann::json{{"net", {{"hidden", {1, -2.5}}}}}, ctx);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "ckpt.json: [config.dqn.net] hidden[1] must be an integer (got -2.5)");
  }
  EXPECT_THROW(settings_from_json<TestSettings>(nlohmann::json::array(), ctx), ConfigError);
  EXPECT_THROW(settings_from_json<TestSettings>(nlohmann::json{{"double_q", nullptr}}, ctx),
               ConfigError);
}

TEST(SettingsTest, TomlTextInFieldOrderParsesBack) {
  NetSettings n;
  n.activation = "a \"b\"\n";
  EXPECT_EQ(settings_to_toml(n, "dqn.net"),
            "[dqn.net]\nhidden = [100, 100]\nactivation = \"a \\\"b\\\"\\n\"\n");
  TestSettings s;
  s.learning_rate = 100.0;  // must stay a float in TOML: "100.0"
  s.tau = 0.1f;
  s.total_steps = -5;
  s.net.hidden = {7, 8};
  s.tags = {"t"};
  std::string text = settings_to_toml(s, "dqn");
  EXPECT_NE(text.find("learning_rate = 100.0\n"), std::string::npos) << text;
  EXPECT_NE(text.find("tau = 0.1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n[dqn.net]\nhidden = [7, 8]\n"), std::string::npos) << text;
  EXPECT_EQ(load(text), s);
  // Top level: no header, nested tables by their own name.
  EXPECT_EQ(ConfigFile::parse(settings_to_toml(s), "t.toml").section<TestSettings>(""), s);
  s.learning_rate = std::numeric_limits<double>::infinity();
  EXPECT_EQ(load(settings_to_toml(s, "dqn")).learning_rate, s.learning_rate);
}

TEST(SettingsTest, FilesAndSyntaxErrors) {
  namespace fs = std::filesystem;
  fs::path dir = fs::temp_directory_path() /
                 ("gairl_settings_test_" +
                  std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  fs::create_directories(dir);
  fs::path file = dir / "config.toml";
  std::ofstream(file) << "[dqn]\nbatch_size = 8\n";
  TestSettings s = load_settings<TestSettings>(file, "dqn", {"dqn.loss=mse"});
  EXPECT_EQ(s.batch_size, 8);
  EXPECT_EQ(s.loss, "mse");
  try {
    std::ofstream(file) << "[dqn]\nbath_size = 8\n";
    load_settings<TestSettings>(file, "dqn");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(file.string() + ": [dqn] unknown key 'bath_size'", 0),
              0u);
  }
  std::ofstream(file) << "[dqn]\nbatch_size = \n";
  try {
    ConfigFile::load(file);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(file.string() + ":2:", 0), 0u) << e.what();
  }
  try {
    ConfigFile::load(dir / "missing.toml");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "missing.toml").string() + ": no such file");
  }
  EXPECT_THROW(ConfigFile::load(dir), IoError);
  fs::remove_all(dir);
}

TEST(SettingsTest, TopLevelKeysAreChecked) {
  ConfigFile f = ConfigFile::parse("seed = 1\n[dqnn]\nbatch_size = 2\n", "run.toml");
  EXPECT_NO_THROW(
      ConfigFile::parse("seed = 1\n[dqn]\n", "run.toml").check_top_level({"seed", "dqn", "td3"}));
  try {
    f.check_top_level({"seed", "dqn", "td3"});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "run.toml: unknown key 'dqnn' (known: seed, dqn, td3; did you mean 'dqn'?)");
  }
}

TEST(SettingsTest, DuplicateKeyInVisitIsAProgrammingError) {
  EXPECT_THROW(ConfigFile::parse("[x]\na = 1\n", "t.toml").section<Twice>("x"), std::logic_error);
}

std::string limit_error(const std::vector<std::string>& sets) {
  ConfigFile f = ConfigFile::parse("[net]\nhidden = [64]\n", "run.toml");
  f.set_all(sets);
  try {
    f.section<LimitedSettings>("net");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SettingsTest, LimitsNameTheKeyTheValueAndTheRange) {
  EXPECT_EQ(limit_error({"net.hidden=[100000, 100000]"}),
            "--set: [net] hidden[0] must be in [1, 4096] (got 100000)");
  EXPECT_EQ(limit_error({"net.hidden=[64, 0]"}),
            "--set: [net] hidden[1] must be in [1, 4096] (got 0)");
  EXPECT_EQ(limit_error({"net.updates=1000000"}),
            "--set: [net] updates must be in [0, 10000] (got 1000000)");
  EXPECT_EQ(limit_error({"net.updates=1e9"}),
            "--set: [net] updates must be in [0, 10000] (got 1000000000)");
  EXPECT_EQ(limit_error({"net.lr=inf"}), "--set: [net] lr must be in (0, 1] (got inf)");
  EXPECT_EQ(limit_error({"net.lr=1e30"}), "--set: [net] lr must be in (0, 1] (got 1e+30)");
  EXPECT_EQ(limit_error({"net.lr=0"}), "--set: [net] lr must be in (0, 1] (got 0.0)");
  EXPECT_EQ(limit_error({"net.lr=-1e-3"}), "--set: [net] lr must be in (0, 1] (got -0.001)");
  EXPECT_EQ(limit_error({"net.lr=nan"}), "--set: [net] lr must be in (0, 1] (got nan)");
  // Without a limit a float must still be finite; an integer may be anything.
  EXPECT_EQ(limit_error({"net.gain=-inf"}), "--set: [net] gain must be a finite number (got -inf)");
  EXPECT_EQ(limit_error({"net.gain=nan"}), "--set: [net] gain must be a finite number (got nan)");
  EXPECT_EQ(limit_error({"net.anything=-5000000000", "net.gain=-1e300", "net.optimal=nan"}),
            "(no error)");
  EXPECT_EQ(limit_error({"net.lr=1", "net.updates=0", "net.hidden=[1, 4096]"}), "(no error)");
  // The file is named for keys the file gave.
  try {
    ConfigFile::parse("[net]\nhidden = [5000]\n", "run.toml").section<LimitedSettings>("net");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "run.toml: [net] hidden[0] must be in [1, 4096] (got 5000)");
  }
  // Settings built in code are held to the same limits.
  LimitedSettings s;
  s.updates = -1;
  try {
    validate_settings(s, SettingsContext{"command line", "net"});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "command line: [net] updates must be in [0, 10000] (got -1)");
  }
  EXPECT_EQ(limits::kSteps.text(), "in [1, 100000000]");
  EXPECT_EQ((Limit{0}).text(), ">= 0");
}

}  // namespace
}  // namespace gairl
