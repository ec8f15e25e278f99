// The numbers one seed gives are pinned: a tiny `gairl run` (every stage, a few seconds) must
// reproduce tests/data/golden/tiny-run.json (each agent's evaluation and test runs, env steps,
// Part 1's record, the feedback counts, H's parameters) to the last bit, on every x86-64 machine
// that runs the portable build (CMakeLists.txt: a fixed -march and Eigen's cache sizes fixed).
// A change that moves training numbers on purpose regenerates the file and says so in its commit:
//   GAIRL_UPDATE_GOLDEN=1 build/Release/tests/gairl_pipeline_tests --gtest_filter='Golden*'
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "gairl/core/json_file.h"
#include "gairl/pipeline/gairl_trainer.h"
#include "tiny_run.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// What the golden file holds: the run's summary less its wall-clock times and resolved config
// (paths, which differ per machine), plus H's parameters as exact float values.
json golden_fields(const GairlRunResult& r) {
  json agents = r.summary.at("agents");
  for (auto& [name, a] : agents.items()) {
    a.erase("wall_s");
    if (a.contains("part1")) a["part1"].erase("wall_s");
  }
  json h = json::array();
  for (Eigen::Index i = 0; i < r.h_params.size(); ++i) h.push_back(r.h_params(i));
  return {{"agents", agents}, {"feedback", r.summary.at("feedback")}, {"h_params", h}};
}

TEST(Golden, ATinyRunGivesThePinnedNumbers) {
#if !GAIRL_FIXED_CODEGEN
  GTEST_SKIP() << "built with GAIRL_NATIVE=ON: numbers depend on this machine's CPU";
#endif
  const fs::path out = fs::temp_directory_path() / "gairl_golden_tiny_run";
  fs::remove_all(out);
  GairlRunOptions o;
  o.out_dir = out;
  const json got = golden_fields(run_gairl(load_gairl_config({}, testing::tiny_run_settings()), o));
  fs::remove_all(out);
  const fs::path file = fs::path(GAIRL_TEST_DATA_DIR) / "golden" / "tiny-run.json";
  if (std::getenv("GAIRL_UPDATE_GOLDEN")) {
    fs::create_directories(file.parent_path());
    std::ofstream f(file);
    f << got.dump(1) << "\n";
    ASSERT_TRUE(f.flush()) << "cannot write " << file;
    GTEST_SKIP() << "wrote " << file;
  }
  const json want = read_json_file(file);
  const json diff = json::diff(want, got);
  EXPECT_TRUE(diff.empty()) << "the tiny run's numbers differ from " << file
                            << " (JSON patch from pinned to measured):\n"
                            << diff.dump(1).substr(0, 4000);
}

}  // namespace
}  // namespace gairl
