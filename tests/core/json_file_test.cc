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
