// Reading JSON files: the strict reader's errors name the file; the lenient one gives null.
// Atomic writes: a failure leaves the old file and no temporary file.
#include "gairl/core/json_file.h"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

#include "gairl/core/error.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

std::string json_error_of(const fs::path& p, const std::string& hint = "") {
  try {
    read_json_file(p, hint);
  } catch (const IoError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(JsonFile, StrictReadingNamesTheFileAndWhatIsWrong) {
  const fs::path dir = fs::temp_directory_path() / "gairl_json_file_test";
  fs::create_directories(dir);
  const fs::path good = dir / "good.json", bad = dir / "bad.json", none = dir / "none.json";
  std::ofstream(good) << R"({"a": [1, 2]})";
  std::ofstream(bad) << R"({"a": [1, 2)";
  fs::remove(none);
  EXPECT_EQ(read_json_file(good)["a"][1], 2);
  EXPECT_EQ(json_error_of(none), none.string() + ": not found");
  EXPECT_EQ(json_error_of(none, "is it a run folder?"),
            none.string() + ": not found (is it a run folder?)");
  EXPECT_EQ(json_error_of(bad).rfind(bad.string() + ": not valid JSON (", 0), 0u)
      << json_error_of(bad);
  // The lenient reader: a record still being written, or not there yet, is null.
  EXPECT_EQ(read_json_file_or_null(good)["a"][0], 1);
  EXPECT_TRUE(read_json_file_or_null(bad).is_null());
  EXPECT_TRUE(read_json_file_or_null(none).is_null());
  fs::remove_all(dir);
}

// Text from files and clients: nesting deeper than kMaxJsonDepth and numbers beyond double's range
// are parse errors, so no reader copies or writes a value deep enough to overflow the stack.
TEST(JsonText, NestingIsBoundedAndOutOfRangeNumbersAreErrors) {
  auto nested = [](int n) { return std::string(n, '[') + std::string(n, ']'); };
  EXPECT_NO_THROW(parse_json_text(nested(kMaxJsonDepth)));
  EXPECT_THROW(parse_json_text(nested(kMaxJsonDepth + 1)), nlohmann::json::parse_error);
  EXPECT_THROW(parse_json_text(nested(100000)), nlohmann::json::parse_error);
  EXPECT_THROW(parse_json_text("[1e400]"), nlohmann::json::exception);
  EXPECT_EQ(parse_json_text(R"({"a": [1, 2.5, "x"]})")["a"][1], 2.5);
}

// nlohmann keeps the last of two equal keys ({"value":5,"value":1} reads as 1); with unique_keys
// that is an error naming the key, in nested objects too, while equal keys in sibling objects
// are fine. A smaller max_depth is honoured.
TEST(JsonText, DuplicateKeysAndAShallowerDepthCanBeRefused) {
  EXPECT_EQ(parse_json_text(R"({"value":5,"value":1})")["value"], 1);
  try {
    parse_json_text(R"({"value":5,"value":1})", kMaxJsonDepth, true);
    ADD_FAILURE() << "duplicate key accepted";
  } catch (const nlohmann::json::parse_error& e) {
    EXPECT_NE(std::string(e.what()).find("duplicate key \"value\""), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_json_text(R"({"a":{"b":1,"b":2}})", kMaxJsonDepth, true),
               nlohmann::json::parse_error);
  EXPECT_NO_THROW(parse_json_text(R"([{"b":1},{"b":2}])", kMaxJsonDepth, true));
  EXPECT_NO_THROW(parse_json_text("[[[]]]", 3));
  EXPECT_THROW(parse_json_text("[[[[]]]]", 3), nlohmann::json::parse_error);
}

TEST(JsonText, ExcerptIsShortAndSafeOnAnyValue) {
  const nlohmann::json small = nlohmann::json::parse(R"({"a": [1, "x"], "b": null})");
  EXPECT_EQ(json_excerpt(small), R"({"a":[1,"x"],"b":null})");
  EXPECT_EQ(json_excerpt(nlohmann::json(2.5)), "2.5");
  // Parsed without the bound (nlohmann's parser and destructor do not recurse; dump() does).
  const nlohmann::json deep =
      nlohmann::json::parse(std::string(100000, '[') + std::string(100000, ']'));
  EXPECT_EQ(json_excerpt(deep), std::string(60, '[') + "…");
  nlohmann::json many = nlohmann::json::array();
  for (int i = 0; i < 1000; ++i) many.push_back(i);
  EXPECT_EQ(json_excerpt(many, 10), "[0,1,2,3,4…");
  // Cut between characters, never inside one: the message stays valid UTF-8.
  std::string accents;
  for (int i = 0; i < 50; ++i) accents += "é";
  const std::string cut = json_excerpt(nlohmann::json(accents), 10);
  EXPECT_EQ(cut, "\"éééé…");
  EXPECT_NO_THROW(nlohmann::json(cut).dump());
}

std::set<std::string> names_in(const fs::path& dir) {
  std::set<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(dir))
    names.insert(e.path().filename().string());
  return names;
}

std::string text_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(JsonFile, AFailedAtomicWriteKeepsTheOldFileAndLeavesNoTemporaryFile) {
  const fs::path dir = fs::temp_directory_path() / "gairl_json_file_atomic";
  fs::remove_all(dir);
  fs::create_directories(dir / "folder");
  const fs::path file = dir / "model.safetensors";
  write_file_atomic(file, "old");
  EXPECT_EQ(text_of(file), "old");
  // The write itself fails part-way, as on a full disk: a file size limit (SIGXFSZ ignored, so
  // write() fails with EFBIG instead of ending the process).
  rlimit was{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &was), 0);
  rlimit small = was;
  small.rlim_cur = 4096;
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    write_file_atomic(file, std::string(1 << 20, 'x'));
  } catch (const IoError& e) {
    message = e.what();
  }
  setrlimit(RLIMIT_FSIZE, &was);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_EQ(message.rfind(file.string() + ": write failed (", 0), 0u) << message;
  EXPECT_EQ(text_of(file), "old");
  EXPECT_EQ(names_in(dir), (std::set<std::string>{"folder", "model.safetensors"}));
  // The rename fails (a folder is in the way).
  EXPECT_THROW(write_file_atomic(dir / "folder", "x"), IoError);
  EXPECT_EQ(names_in(dir), (std::set<std::string>{"folder", "model.safetensors"}));
  // The folder does not exist: the message names the file.
  try {
    write_file_atomic(dir / "none" / "a.json", "x");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(
                  (dir / "none" / "a.json").string() + ": cannot be written (", 0),
              0u)
        << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gairl
