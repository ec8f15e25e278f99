// Reading JSON files: the strict reader's errors name the file; the lenient one gives null.
#include "gairl/core/json_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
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

}  // namespace
}  // namespace gairl
