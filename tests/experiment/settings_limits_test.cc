// Every size and count of the program's settings has a limit (core/setting_limits.h), and every
// default lies within its limits: a new integer setting without one fails here.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <type_traits>
#include <vector>

#include "gairl/core/settings.h"
#include "gairl/experiment/sweep_config.h"
#include "gairl/imitation/gail_train.h"
#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/rl/off_policy_train.h"
#include "gairl/rl/trpo_train.h"

namespace gairl {
namespace {

// Collects the dotted names of integer fields visited without a Limit.
struct UnlimitedIntegers {
  std::string table;
  std::vector<std::string>* found;
  std::string path(std::string_view key) const {
    return table.empty() ? std::string(key) : table + "." + std::string(key);
  }
  template <class F>
  void operator()(std::string_view key, F& field) {
    if constexpr (detail::Visitable<F>) {
      UnlimitedIntegers sub{path(key), found};
      field.visit(sub);
    } else if constexpr (std::is_same_v<F, int> || std::is_same_v<F, int64_t> ||
                         std::is_same_v<F, std::vector<int>>) {
      found->push_back(path(key));
    }
  }
  template <class F>
  void operator()(std::string_view, F&, const Limit&) {}
};

template <class T>
std::vector<std::string> unlimited_integers(T s = T{}) {
  std::vector<std::string> found;
  UnlimitedIntegers v{"", &found};
  s.visit(v);
  return found;
}

TEST(SettingsLimits, EveryIntegerSettingHasALimit) {
  EXPECT_EQ(unlimited_integers<GairlRunConfig>(), std::vector<std::string>{});
  EXPECT_EQ(unlimited_integers<OffPolicyRunConfig<DqnConfig>>(), std::vector<std::string>{});
  EXPECT_EQ(unlimited_integers<OffPolicyRunConfig<Td3Config>>(), std::vector<std::string>{});
  EXPECT_EQ(unlimited_integers<TrpoRunConfig>(), std::vector<std::string>{});
  EXPECT_EQ(unlimited_integers<GailRunConfig>(), std::vector<std::string>{});
  EXPECT_EQ(unlimited_integers<BcRunConfig>(), std::vector<std::string>{});
  EXPECT_EQ(unlimited_integers<SweepSettings>(), std::vector<std::string>{});
  EXPECT_EQ(unlimited_integers<SweepTask>(), std::vector<std::string>{});
}

TEST(SettingsLimits, DefaultsAndShippedConfigsAreWithinTheLimits) {
  const SettingsContext c{"defaults", ""};
  EXPECT_NO_THROW(validate_settings(default_gairl_config(), c));
  EXPECT_NO_THROW(validate_settings(OffPolicyRunConfig<DqnConfig>{}, c));
  EXPECT_NO_THROW(validate_settings(OffPolicyRunConfig<Td3Config>{}, c));
  EXPECT_NO_THROW(validate_settings(TrpoRunConfig{}, c));
  EXPECT_NO_THROW(validate_settings(GailRunConfig{}, c));
  EXPECT_NO_THROW(validate_settings(BcRunConfig{}, c));
  // The shipped configs (tests run in the source tree).
  namespace fs = std::filesystem;
  int files = 0;
  for (const char* d : {"configs/gairl", "configs/paper/base"})
    for (const fs::directory_entry& e : fs::directory_iterator(d)) {
      EXPECT_NO_THROW(load_gairl_config(e.path(), {})) << e.path();
      ++files;
    }
  for (const char* d : {"configs/dqn", "configs/bench"})
    for (const fs::directory_entry& e : fs::directory_iterator(d)) {
      EXPECT_NO_THROW(ConfigFile::load(e.path()).section<OffPolicyRunConfig<DqnConfig>>(""))
          << e.path();
      ++files;
    }
  for (const fs::directory_entry& e : fs::directory_iterator("configs/td3")) {
    EXPECT_NO_THROW(ConfigFile::load(e.path()).section<OffPolicyRunConfig<Td3Config>>(""))
        << e.path();
    ++files;
  }
  EXPECT_GE(files, 14);
}

}  // namespace
}  // namespace gairl
