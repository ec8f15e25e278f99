// Every shipped policy folder and demonstration dataset records the SHA-256 of each of its files
// (scripts/write-digests.sh), and loads with them checked.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "gairl/core/paths.h"
#include "gairl/core/sha256.h"
#include "gairl/imitation/dataset.h"
#include "gairl/rl/policy.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

// The folders two levels below `root` (data/<kind>/<env>/<quality>).
std::vector<fs::path> shipped_folders(const fs::path& root) {
  std::vector<fs::path> out;
  for (const auto& env : fs::directory_iterator(root))
    for (const auto& q : fs::directory_iterator(env.path()))
      if (q.is_directory()) out.push_back(q.path());
  return out;
}

TEST(ShippedData, EveryPolicyFileHasItsDigestAndLoads) {
  const std::vector<fs::path> dirs = shipped_folders(find_data("data/demonstrators"));
  EXPECT_EQ(dirs.size(), 12u);  // six tasks, optimal and suboptimal
  for (const fs::path& d : dirs) {
    EXPECT_TRUE(is_shipped_data(d)) << d;
    const nlohmann::json j = nlohmann::json::parse(std::ifstream(d / "policy.json"));
    ASSERT_TRUE(j.contains("sha256")) << d;
    std::set<std::string> files, digested;
    for (const auto& f : fs::directory_iterator(d))
      if (f.path().filename() != "policy.json") files.insert(f.path().filename().string());
    for (const auto& [name, hex] : j["sha256"].items()) {
      digested.insert(name);
      EXPECT_EQ(hex.get<std::string>(), sha256_file(d / name)) << d / name;
    }
    EXPECT_EQ(files, digested) << d;
    EXPECT_NO_THROW(Policy::load(d)) << d;
  }
}

TEST(ShippedData, EveryDatasetHasItsDigestAndReads) {
  const std::vector<fs::path> dirs = shipped_folders(find_data("data/demos"));
  EXPECT_EQ(dirs.size(), 12u);
  for (const fs::path& d : dirs) {
    const DatasetInfo info = read_dataset_info(d);
    ASSERT_TRUE(info.gairl.contains("sha256")) << d;
    EXPECT_EQ(info.gairl["sha256"]["main_data.hdf5"].get<std::string>(),
              sha256_file(d / "data" / "main_data.hdf5"))
        << d;
    EXPECT_EQ(read_dataset(d).info.total_episodes, info.total_episodes) << d;
  }
}

}  // namespace
}  // namespace gairl
