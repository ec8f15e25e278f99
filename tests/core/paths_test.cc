// find_data's search order with a root added at run time (add_data_root: the pip-installed
// Python package's share/ folder): after $GAIRL_DATA_DIR, before the source tree, named in the
// error when a file is nowhere.
#include "gairl/core/paths.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "gairl/core/error.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

size_t occurrences_in_text(const std::string& text, const std::string& part) {
  size_t n = 0;
  for (size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

TEST(DataPaths, AnAddedRootComesAfterTheEnvironmentAndBeforeTheSourceTree) {
  ASSERT_EQ(unsetenv("GAIRL_DATA_DIR"), 0);
  const fs::path source = fs::path(GAIRL_SOURCE_DIR) / "web";
  const fs::path tmp = fs::temp_directory_path() / ("gairl_paths_test_" + std::to_string(getpid()));
  const fs::path added = tmp / "share", env_root = tmp / "env";
  fs::create_directories(added / "web");
  fs::create_directories(env_root / "web");
  std::ofstream(added / "web" / "index.html") << "added";
  std::ofstream(env_root / "web" / "style.css") << "env";

  EXPECT_TRUE(fs::equivalent(find_data("web/index.html"), source / "index.html"));
  add_data_root(added);
  add_data_root(added);  // once only
  EXPECT_EQ(find_data("web/index.html"), added / "web" / "index.html");
  EXPECT_TRUE(fs::equivalent(find_data("web/app.js"), source / "app.js"));  // not in the root

  ASSERT_EQ(setenv("GAIRL_DATA_DIR", env_root.c_str(), 1), 0);
  EXPECT_EQ(find_data("web/style.css"), env_root / "web" / "style.css");
  EXPECT_EQ(find_data("web/index.html"), added / "web" / "index.html");
  try {
    find_data("web/nothing.html");
    ADD_FAILURE() << "no IoError";
  } catch (const IoError& e) {
    const std::string what = e.what();
    EXPECT_EQ(occurrences_in_text(what, (added / "web" / "nothing.html").string()), 1u) << what;
    const size_t env_at = what.find((env_root / "web" / "nothing.html").string());
    const size_t added_at = what.find((added / "web" / "nothing.html").string());
    const size_t source_at = what.find((source / "nothing.html").string());
    EXPECT_TRUE(env_at < added_at && added_at < source_at) << what;
  }
  ASSERT_EQ(unsetenv("GAIRL_DATA_DIR"), 0);
  fs::remove_all(tmp);
}

}  // namespace
}  // namespace gairl
