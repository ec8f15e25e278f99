// Shared by the dataset tests (dataset_test.cc, dataset_damage_test.cc): a fake env with the
// ids and spaces the dataset code reads, a temporary folder, datasets with awkward values, and
// helpers that edit a written file as another writer would.
#pragma once

#include <gtest/gtest.h>
#include <hdf5.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/envs/env.h"
#include "gairl/imitation/dataset.h"
#include "gairl/imitation/dataset_metadata.h"

namespace gairl::dataset_test {

namespace fs = std::filesystem;

// An env with the given id and spaces; the dataset code only looks at those.
class FakeEnv : public Env {
 public:
  FakeEnv(std::string id, Space obs, Space act) : Env(EnvSpec{id, 1000, 0}, obs, act) {}
  Scene scene() const override { return {}; }

 protected:
  Vec reset_impl() override { return Vec::Zero(observation_space().dim()); }
  StepResult step_impl(const Action&) override { return {}; }
};

inline FakeEnv hopper() {
  return FakeEnv("Hopper-v4", Space::box(11, -INFINITY, INFINITY), Space::box(3, -1, 1));
}
inline FakeEnv cartpole() {
  return FakeEnv("CartPole-v1", Space::box(4, -5, 5), Space::discrete(2));
}

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("gairl_dataset_test_" +
             std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// Episodes with distinct, awkward values (negative zero, tiny and huge floats) so that an exact
// round trip means something.
inline Dataset make_dataset(const Env& env, const std::vector<int>& lengths) {
  Dataset d;
  d.info = dataset_info_for(env);
  d.info.dataset_id = "gairl/test/optimal-v0";
  d.info.algorithm_name = "TD3";
  d.info.author = "gairl tests";
  d.info.description = "made by dataset_test.cc";
  d.info.gairl = {{"quality", "optimal"}, {"policy", "runs/x/policy"}};
  const Space& os = env.observation_space();
  const Space& as = env.action_space();
  float k = 0;
  for (size_t e = 0; e < lengths.size(); ++e) {
    const int T = lengths[e];
    Episode ep;
    ep.observations.resize(os.dim(), T + 1);
    for (int t = 0; t <= T; ++t)
      for (int i = 0; i < os.dim(); ++i)
        ep.observations(i, t) = std::sin(k += 0.37f) * 1e3f / (i + 1);
    ep.observations(0, 0) = -0.0f;
    ep.observations(os.dim() - 1, 0) = 1e-40f;  // subnormal
    ep.observations(0, T) = 3.0e38f;
    ep.actions.resize(as.dim(), T);
    for (int t = 0; t < T; ++t)
      for (int i = 0; i < as.dim(); ++i)
        ep.actions(i, t) =
            as.is_discrete() ? static_cast<float>((t + e) % as.n()) : std::cos(k += 0.11f);
    for (int t = 0; t < T; ++t) ep.rewards.push_back(1.0 / 3.0 + t * 1e-9 - static_cast<double>(e));
    ep.terminations.assign(T, 0);
    ep.truncations.assign(T, 0);
    (e % 2 ? ep.truncations : ep.terminations).back() = 1;
    d.episodes.push_back(std::move(ep));
  }
  return d;
}

inline std::string read_error(const fs::path& dir, const Env* env = nullptr) {
  try {
    if (env)
      read_dataset(dir, *env);
    else
      read_dataset(dir);
  } catch (const IoError& e) {
    return e.what();
  }
  return "(no error)";
}

inline nlohmann::json read_json(const fs::path& f) {
  return nlohmann::json::parse(std::ifstream(f));
}
inline void write_json(const fs::path& f, const nlohmann::json& j) { std::ofstream(f) << j.dump(); }

// Opens main_data.hdf5 for writing and hands it to `f`. The result is a file as another writer
// would make it: without our digest in metadata.json (which would otherwise refuse the change).
inline void edit_hdf5(const fs::path& dir, const std::function<void(hid_t)>& f) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t file = H5Fopen((dir / "data/main_data.hdf5").string().c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  f(file);
  ASSERT_GE(H5Fclose(file), 0);
  nlohmann::json meta = read_json(dir / "data/metadata.json");
  meta["gairl"].erase("sha256");
  write_json(dir / "data/metadata.json", meta);
}

inline void replace_dataset(hid_t file, const std::string& path, hid_t type,
                            std::vector<hsize_t> dims, const void* data) {
  ASSERT_GE(H5Ldelete(file, path.c_str(), H5P_DEFAULT), 0);
  hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  hid_t d = H5Dcreate2(file, path.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(d, 0);
  ASSERT_GE(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), 0);
  H5Dclose(d);
  H5Sclose(space);
}

inline void set_attr(hid_t file, const std::string& group, const std::string& name, int64_t v) {
  hid_t g = H5Gopen2(file, group.c_str(), H5P_DEFAULT);
  hid_t a = H5Aopen(g, name.c_str(), H5P_DEFAULT);
  ASSERT_GE(H5Awrite(a, H5T_NATIVE_INT64, &v), 0);
  H5Aclose(a);
  H5Gclose(g);
}

class DatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = tmp_.path() / "demos" / "hopper";
    write_dataset(dir_, make_dataset(env_, {5, 7, 3}));
  }
  fs::path meta() const { return dir_ / "data/metadata.json"; }
  fs::path h5() const { return dir_ / "data/main_data.hdf5"; }
  std::string name() const { return dir_.string(); }

  TempDir tmp_;
  FakeEnv env_ = hopper();
  fs::path dir_;
};

}  // namespace gairl::dataset_test
