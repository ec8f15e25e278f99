// The study tests' files (tests/server/study_*_test.cc): a temporary folder holding a small
// study file (consent, instructions, two CartPole sessions on the built-in config, a
// questionnaire, completion; two conditions) and its texts, with a hook to change the TOML.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "gairl/core/error.h"
#include "gairl/server/study_config.h"

namespace gairl::test {

inline const char* kStudyToml = R"(name = "unit"
seed = 3
participant_param = "PID"
max_concurrent = 2

[[steps]]
type = "consent"
text_file = "consent.md"

[[steps]]
type = "instructions"
text_file = "instructions.md"

[[steps]]
type = "session"
id = "first"
minutes = 1

[[steps]]
type = "session"
id = "second"
minutes = 1
set = ["alpha=0.5"]

[[steps]]
type = "questionnaire"
id = "tlx"
[[steps.items]]
id = "mental"
kind = "likert"
label = "Mental demand"
points = 21
[[steps.items]]
id = "keys"
kind = "choice"
label = "Keys used"
options = ["good/bad", "goal/fail"]
[[steps.items]]
id = "notes"
kind = "text"
label = "Notes"
required = false
max_chars = 10

[[steps]]
type = "completion"
code = "DONE-42"

[[conditions]]
name = "a"

[[conditions]]
name = "b"
set = ["alpha=0.1"]
)";

class StudyDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::path(::testing::TempDir()) /
           ("gairl-study-" + std::to_string(::getpid()) + "-" + info->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    write("consent.md", "Do you agree?\n");
    write("instructions.md", "Press keys.\n");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  void write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name, std::ios::binary) << text;
  }
  // The study file with `from` replaced by `to` (once; the test fails when `from` is absent).
  std::filesystem::path study_file(const std::string& from = "", const std::string& to = "") const {
    std::string text = kStudyToml;
    if (!from.empty()) {
      const size_t at = text.find(from);
      EXPECT_NE(at, std::string::npos) << from;
      if (at != std::string::npos) text.replace(at, from.size(), to);
    }
    write("study.toml", text);
    return dir_ / "study.toml";
  }
  // The ConfigError message of loading the changed study ("" when it loads).
  std::string load_error(const std::string& from, const std::string& to) const {
    try {
      (void)load_study_config(study_file(from, to));
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }

  std::filesystem::path dir_;
};

}  // namespace gairl::test
