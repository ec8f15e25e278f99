// Minari-layout demonstration datasets: exact round trips, validation against an env, and an
// IoError (never a crash) for every kind of malformed dataset.
#include "gairl/imitation/dataset.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include "gairl/core/error.h"
#include "gairl/envs/env.h"
#include "gairl/imitation/dataset_metadata.h"

// HDF5 1.10.8 leaks the buffer of an object header whose checksum fails (H5O_protect), which the
// damaged-file tests provoke on purpose. LeakSanitizer reads these suppressions from the test
// executable; leaked HDF5 handles would not show up anyway, as HDF5 frees them at exit.
extern "C" const char* __lsan_default_suppressions() { return "leak:libhdf5\n"; }

namespace gairl {
namespace {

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

FakeEnv hopper() {
  return FakeEnv("Hopper-v4", Space::box(11, -INFINITY, INFINITY), Space::box(3, -1, 1));
}
FakeEnv cartpole() { return FakeEnv("CartPole-v1", Space::box(4, -5, 5), Space::discrete(2)); }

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
Dataset make_dataset(const Env& env, const std::vector<int>& lengths) {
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

std::string read_error(const fs::path& dir, const Env* env = nullptr) {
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

nlohmann::json read_json(const fs::path& f) { return nlohmann::json::parse(std::ifstream(f)); }
void write_json(const fs::path& f, const nlohmann::json& j) { std::ofstream(f) << j.dump(); }

// Opens main_data.hdf5 for writing and hands it to `f`. The result is a file as another writer
// would make it: without our digest in metadata.json (which would otherwise refuse the change).
void edit_hdf5(const fs::path& dir, const std::function<void(hid_t)>& f) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t file = H5Fopen((dir / "data/main_data.hdf5").string().c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  f(file);
  ASSERT_GE(H5Fclose(file), 0);
  nlohmann::json meta = read_json(dir / "data/metadata.json");
  meta["gairl"].erase("sha256");
  write_json(dir / "data/metadata.json", meta);
}

void replace_dataset(hid_t file, const std::string& path, hid_t type, std::vector<hsize_t> dims,
                     const void* data) {
  ASSERT_GE(H5Ldelete(file, path.c_str(), H5P_DEFAULT), 0);
  hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  hid_t d = H5Dcreate2(file, path.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(d, 0);
  ASSERT_GE(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), 0);
  H5Dclose(d);
  H5Sclose(space);
}

void set_attr(hid_t file, const std::string& group, const std::string& name, int64_t v) {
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

TEST_F(DatasetTest, BoxRoundTripIsExact) {
  Dataset in = make_dataset(env_, {5, 7, 3});
  Dataset out = read_dataset(dir_, env_);
  ASSERT_EQ(out.episodes.size(), 3u);
  for (size_t i = 0; i < 3; ++i) EXPECT_TRUE(out.episodes[i] == in.episodes[i]) << "episode " << i;
  EXPECT_TRUE(std::signbit(out.episodes[0].observations(0, 0)));
  EXPECT_EQ(out.episodes[0].observations(10, 0), 1e-40f);
  EXPECT_EQ(out.info.dataset_id, "gairl/test/optimal-v0");
  EXPECT_EQ(out.info.env_id, "Hopper-v4");
  EXPECT_EQ(out.info.max_episode_steps, 1000);
  EXPECT_EQ(out.info.observation_space, env_.observation_space());  // infinite bounds survive
  EXPECT_EQ(out.info.action_space, env_.action_space());
  EXPECT_EQ(out.info.algorithm_name, "TD3");
  EXPECT_EQ(out.info.author, "gairl tests");
  EXPECT_EQ(out.info.description, "made by dataset_test.cc");
  EXPECT_EQ(out.info.total_episodes, 3);
  EXPECT_EQ(out.info.total_steps, 15);
  EXPECT_EQ(out.info.minari_version, kMinariVersion);
  EXPECT_EQ(out.info.gairl["quality"], "optimal");
  EXPECT_EQ(out.info.gairl["policy"], "runs/x/policy");
  ReturnStats r = episode_returns(in);
  EXPECT_DOUBLE_EQ(out.info.gairl["return_mean"].get<double>(), r.mean);
  EXPECT_DOUBLE_EQ(out.info.gairl["return_std"].get<double>(), r.std);
  EXPECT_EQ(out.info.gairl["episode_returns"].size(), 3u);
  // Without an env, against its own metadata.
  EXPECT_TRUE(read_dataset(dir_).episodes[2] == in.episodes[2]);
}

TEST(DatasetRoundTrip, DiscreteActionsAreInt64Indices) {
  TempDir tmp;
  FakeEnv env = cartpole();
  Dataset in = make_dataset(env, {4, 9});
  write_dataset(tmp.path() / "cp", in);
  Dataset out = read_dataset(tmp.path() / "cp", env);
  EXPECT_TRUE(out.episodes[0] == in.episodes[0]);
  EXPECT_TRUE(out.episodes[1] == in.episodes[1]);
  EXPECT_EQ(out.episodes[1].actions.rows(), 1);
  EXPECT_EQ(out.episodes[1].actions(0, 1), 0.f);  // (1 + 1) % 2
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen((tmp.path() / "cp/data/main_data.hdf5").string().c_str(), H5F_ACC_RDONLY,
                    H5P_DEFAULT);
  hid_t d = H5Dopen2(f, "episode_1/actions", H5P_DEFAULT);
  hid_t t = H5Dget_type(d);
  EXPECT_EQ(H5Tget_class(t), H5T_INTEGER);
  EXPECT_EQ(H5Tget_size(t), 8u);
  H5Tclose(t);
  H5Dclose(d);
  H5Fclose(f);
}

TEST_F(DatasetTest, FlagsUseH5pyBoolEnumAndShapesFollowMinari) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen(h5().string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  hid_t d = H5Dopen2(f, "episode_1/terminations", H5P_DEFAULT);
  hid_t t = H5Dget_type(d);
  EXPECT_EQ(H5Tget_class(t), H5T_ENUM);
  hid_t base = H5Tget_super(t);
  EXPECT_GT(H5Tequal(base, H5T_STD_I8LE), 0);
  signed char v = -1;
  EXPECT_GE(H5Tenum_valueof(t, "FALSE", &v), 0);
  EXPECT_EQ(v, 0);
  EXPECT_GE(H5Tenum_valueof(t, "TRUE", &v), 0);
  EXPECT_EQ(v, 1);
  H5Tclose(base);
  H5Tclose(t);
  H5Dclose(d);
  d = H5Dopen2(f, "episode_1/observations", H5P_DEFAULT);
  hid_t s = H5Dget_space(d);
  hsize_t dims[2] = {0, 0};
  EXPECT_EQ(H5Sget_simple_extent_dims(s, dims, nullptr), 2);
  EXPECT_EQ(dims[0], 8u);  // T + 1
  EXPECT_EQ(dims[1], 11u);
  H5Sclose(s);
  H5Dclose(d);
  hid_t g = H5Gopen2(f, "episode_1", H5P_DEFAULT);
  int64_t steps = 0;
  hid_t a = H5Aopen(g, "total_steps", H5P_DEFAULT);
  H5Aread(a, H5T_NATIVE_INT64, &steps);
  EXPECT_EQ(steps, 7);
  H5Aclose(a);
  H5Gclose(g);
  H5Fclose(f);
}

TEST_F(DatasetTest, MetadataFollowsMinari) {
  nlohmann::json j = read_json(meta());
  EXPECT_EQ(j["total_episodes"], 3);
  EXPECT_EQ(j["total_steps"], 15);
  EXPECT_EQ(j["data_format"], "hdf5");
  ASSERT_TRUE(j["observation_space"].is_string());  // Minari stores spaces as JSON text
  std::string os = j["observation_space"];
  EXPECT_NE(os.find("-Infinity"), std::string::npos) << os;  // as Python's json writes inf
  EXPECT_EQ(os.find("\"inf\""), std::string::npos) << os;
  ASSERT_TRUE(j["env_spec"].is_string());
  nlohmann::json spec = nlohmann::json::parse(j["env_spec"].get<std::string>());
  EXPECT_EQ(spec["id"], "Hopper-v4");
  EXPECT_EQ(spec["max_episode_steps"], 1000);
  EXPECT_EQ(spec["entry_point"], "gymnasium.envs.mujoco.hopper_v4:HopperEnv");
  EXPECT_TRUE(spec["additional_wrappers"].is_array());
  // Objects instead of JSON strings are read too.
  j["action_space"] = env_.action_space().to_json();
  j["env_spec"] = {{"id", "Hopper-v4"}, {"max_episode_steps", nullptr}};
  write_json(meta(), j);
  Dataset d = read_dataset(dir_, env_);
  EXPECT_EQ(d.info.action_space, env_.action_space());
  EXPECT_EQ(d.info.max_episode_steps, 0);
}

TEST_F(DatasetTest, OtherEnvironmentIsRejectedNamingBothIds) {
  FakeEnv other("HalfCheetah-v4", Space::box(17, -INFINITY, INFINITY), Space::box(6, -1, 1));
  EXPECT_EQ(read_error(dir_, &other),
            name() + ": recorded on Hopper-v4, not HalfCheetah-v4 (metadata.json env_spec.id)");
  FakeEnv wider("Hopper-v4", Space::box(17, -INFINITY, INFINITY), Space::box(2, -1, 1));
  EXPECT_EQ(read_error(dir_, &wider), name() +
                                          ": observation has 11 values, Hopper-v4 expects 17; "
                                          "action has 3 values, Hopper-v4 expects 2");
  FakeEnv discrete("Hopper-v4", Space::box(11, -INFINITY, INFINITY), Space::discrete(3));
  EXPECT_EQ(read_error(dir_, &discrete),
            name() + ": action space is Box(-1, 1, (3,), float32), Hopper-v4 has Discrete(3)");
}

TEST_F(DatasetTest, MissingOrMisnamedGroups) {
  edit_hdf5(dir_, [](hid_t f) { H5Ldelete(f, "episode_2", H5P_DEFAULT); });
  EXPECT_EQ(read_error(dir_),
            name() + ": data/main_data.hdf5 holds 2 groups, metadata.json says total_episodes = 3");
  write_dataset(dir_, make_dataset(env_, {5, 7, 3}));
  edit_hdf5(dir_,
            [](hid_t f) { H5Lmove(f, "episode_1", f, "episode_9", H5P_DEFAULT, H5P_DEFAULT); });
  EXPECT_EQ(read_error(dir_), name() + ": episode_1 is missing from data/main_data.hdf5");
}

TEST_F(DatasetTest, MissingDatasetsAndAttributes) {
  edit_hdf5(dir_, [](hid_t f) { H5Ldelete(f, "episode_0/rewards", H5P_DEFAULT); });
  EXPECT_EQ(read_error(dir_), name() + ": episode_0 has no dataset 'rewards'");
  write_dataset(dir_, make_dataset(env_, {5, 7, 3}));
  edit_hdf5(dir_, [](hid_t f) { H5Adelete_by_name(f, "episode_2", "total_steps", H5P_DEFAULT); });
  EXPECT_EQ(read_error(dir_), name() + ": episode_2 has no attribute 'total_steps'");
  write_dataset(dir_, make_dataset(env_, {5, 7, 3}));
  edit_hdf5(dir_, [](hid_t f) { set_attr(f, "episode_1", "id", 4); });
  EXPECT_EQ(read_error(dir_), name() + ": episode_1 has attribute id = 4 (expected 1)");
  write_dataset(dir_, make_dataset(env_, {5, 7, 3}));
  edit_hdf5(dir_, [](hid_t f) { set_attr(f, "episode_1", "total_steps", 6); });
  EXPECT_EQ(read_error(dir_),
            name() + ": episode_1/observations has 8 rows, expected 7 (total_steps + 1)");
}

TEST_F(DatasetTest, WrongShapes) {
  std::vector<float> a(7 * 2, 0.5f);
  edit_hdf5(dir_, [&](hid_t f) {
    replace_dataset(f, "episode_1/actions", H5T_NATIVE_FLOAT, {7, 2}, a.data());
  });
  EXPECT_EQ(read_error(dir_, &env_),
            name() + ": episode_1/actions has 2 columns, Hopper-v4 expects 3");
  EXPECT_EQ(read_error(dir_),
            name() + ": episode_1/actions has 2 columns, metadata.json expects 3");
  edit_hdf5(dir_, [&](hid_t f) {
    replace_dataset(f, "episode_1/actions", H5T_NATIVE_FLOAT, {14}, a.data());
  });
  EXPECT_EQ(read_error(dir_, &env_),
            name() + ": episode_1/actions has shape (14,), Hopper-v4 expects (7, 3)");
  std::vector<double> r(4, 1.0);
  write_dataset(dir_, make_dataset(env_, {5, 7, 3}));
  edit_hdf5(dir_, [&](hid_t f) {
    replace_dataset(f, "episode_2/rewards", H5T_NATIVE_DOUBLE, {4}, r.data());
  });
  EXPECT_EQ(read_error(dir_), name() + ": episode_2/rewards has 4 rows, expected 3 (total_steps)");
}

TEST_F(DatasetTest, WrongDtypes) {
  std::vector<int64_t> ia(7 * 3, 1);
  edit_hdf5(dir_, [&](hid_t f) {
    replace_dataset(f, "episode_1/actions", H5T_NATIVE_INT64, {7, 3}, ia.data());
  });
  EXPECT_EQ(read_error(dir_, &env_),
            name() +
                ": episode_1/actions has dtype int64, expected float32 for Hopper-v4's action "
                "space Box(-1, 1, (3,), float32)");
  write_dataset(dir_, make_dataset(env_, {5, 7, 3}));
  std::vector<double> fl(5, 0.0);
  edit_hdf5(dir_, [&](hid_t f) {
    replace_dataset(f, "episode_0/truncations", H5T_NATIVE_DOUBLE, {5}, fl.data());
  });
  EXPECT_EQ(read_error(dir_), name() + ": episode_0/truncations has dtype float64, expected bool");
  // Plain uint8 flags (what other writers use) are accepted; values must be 0 or 1.
  write_dataset(dir_, make_dataset(env_, {5, 7, 3}));
  std::vector<uint8_t> u8 = {0, 0, 0, 0, 1};
  edit_hdf5(dir_, [&](hid_t f) {
    replace_dataset(f, "episode_0/terminations", H5T_NATIVE_UINT8, {5}, u8.data());
  });
  EXPECT_EQ(read_dataset(dir_).episodes[0].terminations, u8);
  u8[2] = 2;
  edit_hdf5(dir_, [&](hid_t f) {
    replace_dataset(f, "episode_0/terminations", H5T_NATIVE_UINT8, {5}, u8.data());
  });
  EXPECT_EQ(read_error(dir_), name() + ": episode_0/terminations[2] = 2 (expected 0 or 1)");
  // Float64 observations (Gymnasium's MuJoCo dtype) are accepted and converted.
  write_dataset(dir_, make_dataset(env_, {5, 7, 3}));
  std::vector<double> obs(4 * 11, 0.25);
  edit_hdf5(dir_, [&](hid_t f) {
    replace_dataset(f, "episode_2/observations", H5T_NATIVE_DOUBLE, {4, 11}, obs.data());
  });
  EXPECT_EQ(read_dataset(dir_).episodes[2].observations(10, 3), 0.25f);
}

TEST(DatasetValues, DiscreteOutOfRangeAndNonFinite) {
  TempDir tmp;
  FakeEnv env = cartpole();
  const fs::path dir = tmp.path() / "cp";
  write_dataset(dir, make_dataset(env, {4}));
  std::vector<int64_t> act = {0, 1, 2, 0};
  edit_hdf5(dir, [&](hid_t f) {
    replace_dataset(f, "episode_0/actions", H5T_NATIVE_INT64, {4}, act.data());
  });
  EXPECT_EQ(read_error(dir, &env),
            dir.string() +
                ": episode_0/actions[2] = 2 is outside CartPole-v1's action space "
                "Discrete(2)");
  std::vector<float> fact = {0, 1, 1, 0};
  edit_hdf5(dir, [&](hid_t f) {
    replace_dataset(f, "episode_0/actions", H5T_NATIVE_FLOAT, {4}, fact.data());
  });
  EXPECT_EQ(read_error(dir, &env),
            dir.string() +
                ": episode_0/actions has dtype float32, expected an integer type for "
                "CartPole-v1's action space Discrete(2)");
  write_dataset(dir, make_dataset(env, {4}));
  std::vector<float> obs(5 * 4, 0.f);
  obs[3 * 4 + 1] = std::numeric_limits<float>::quiet_NaN();
  edit_hdf5(dir, [&](hid_t f) {
    replace_dataset(f, "episode_0/observations", H5T_NATIVE_FLOAT, {5, 4}, obs.data());
  });
  EXPECT_EQ(read_error(dir),
            dir.string() + ": episode_0/observations row 3 holds a non-finite value");
}

TEST_F(DatasetTest, TruncatedCorruptAndForeignFiles) {
  const auto size = fs::file_size(h5());
  fs::resize_file(h5(), size / 2);
  std::string e = read_error(dir_);
  EXPECT_EQ(e.rfind(name() + "/data/main_data.hdf5: not a readable HDF5 file", 0), 0u) << e;
  std::ofstream(h5(), std::ios::trunc) << "not hdf5 at all";
  e = read_error(dir_);
  EXPECT_EQ(e.rfind(name() + "/data/main_data.hdf5: not a readable HDF5 file", 0), 0u) << e;
  // Damage the second half (data and episode headers), keeping the size.
  write_dataset(dir_, make_dataset(env_, {5, 7, 3}));
  {
    std::fstream f(h5(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(size / 2));
    std::string junk(size - size / 2, '\xA5');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  e = read_error(dir_);
  EXPECT_NE(e.find("main_data.hdf5"), std::string::npos) << e;
  fs::remove(h5());
  EXPECT_EQ(read_error(dir_), name() + ": no data/main_data.hdf5");
}

TEST_F(DatasetTest, FlippedBytesNeverCrash) {
  // Whatever byte is damaged, reading either succeeds or throws IoError.
  const auto size = fs::file_size(h5());
  std::string pristine;
  {
    std::ifstream in(h5(), std::ios::binary);
    pristine.assign(std::istreambuf_iterator<char>(in), {});
  }
  int errors = 0, flips = 0;
  for (size_t pos = 0; pos < size; pos += std::max<size_t>(1, size / 100)) {
    std::string bytes = pristine;
    bytes[pos] = static_cast<char>(bytes[pos] ^ 0x5A);
    ++flips;
    std::ofstream(h5(), std::ios::binary | std::ios::trunc) << bytes;
    try {
      read_dataset(dir_, env_);
    } catch (const IoError&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, flips * 3 / 4);  // checksums catch most damage (137 of 152 when written)
}

TEST_F(DatasetTest, MalformedMetadata) {
  fs::remove(meta());
  EXPECT_EQ(read_error(dir_), name() + ": no data/metadata.json (not a Minari dataset folder?)");
  write_dataset(dir_, make_dataset(env_, {5, 7, 3}));
  nlohmann::json good = read_json(meta());
  std::ofstream(meta()) << "{\"dataset_id\": ";
  std::string e = read_error(dir_);
  EXPECT_EQ(e.rfind(name() + "/data/metadata.json: not valid JSON (", 0), 0u) << e;
  std::ofstream(meta()) << "[1, 2]";
  EXPECT_EQ(read_error(dir_), name() + "/data/metadata.json: must hold a JSON object (got array)");
  nlohmann::json j = good;
  j.erase("total_steps");
  write_json(meta(), j);
  EXPECT_EQ(read_error(dir_), name() + "/data/metadata.json: missing 'total_steps'");
  j = good;
  j["total_episodes"] = "3";
  write_json(meta(), j);
  EXPECT_EQ(read_error(dir_), name() +
                                  "/data/metadata.json: 'total_episodes' must be a non-negative "
                                  "integer (got \"3\")");
  j = good;
  j["action_space"] = "{\"type\": \"Tuple\"}";
  write_json(meta(), j);
  e = read_error(dir_);
  EXPECT_EQ(e.rfind(name() + "/data/metadata.json: 'action_space' is not a valid space: ", 0), 0u)
      << e;
  j = good;
  j["observation_space"] = "{\"type\": ";
  write_json(meta(), j);
  e = read_error(dir_);
  EXPECT_EQ(e.rfind(name() + "/data/metadata.json: 'observation_space' is not valid JSON text", 0),
            0u)
      << e;
  j = good;
  j["total_steps"] = 16;
  write_json(meta(), j);
  EXPECT_EQ(read_error(dir_),
            name() + ": metadata.json says total_steps = 16, the episodes hold 15");
  EXPECT_EQ(read_error(tmp_.path() / "nowhere"),
            (tmp_.path() / "nowhere").string() + ": no such dataset folder");
}

// Found by fuzz/dataset_metadata_fuzz.cc: a value nested 100,000 deep (in the file or in one of
// its embedded JSON strings) overflowed the stack when written into the message, and a number
// beyond double's range (1e400) escaped as nlohmann's out_of_range ("internal error").
TEST_F(DatasetTest, DeepOrOutOfRangeMetadataIsAnIoError) {
  write_dataset(dir_, make_dataset(env_, {5, 7, 3}));
  nlohmann::json j = read_json(meta());
  const std::string file = name() + "/data/metadata.json";
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  std::ofstream(meta()) << R"({"dataset_id": )" << deep << "}";
  std::string e = read_error(dir_);
  EXPECT_EQ(e.rfind(file + ": not valid JSON (", 0), 0u) << e;
  j["observation_space"] = deep;
  e.clear();
  try {
    detail::parse_metadata(j.dump(), "metadata.json");
  } catch (const IoError& err) {
    e = err.what();
  }
  EXPECT_EQ(e.rfind("metadata.json: 'observation_space' is not valid JSON text", 0), 0u) << e;
  std::ofstream(meta()) << R"({"dataset_id": "x", "total_episodes": 1e400})";
  e = read_error(dir_);
  EXPECT_EQ(e.rfind(file + ": not valid JSON (", 0), 0u) << e;
}

// metadata.json records the SHA-256 of main_data.hdf5; a change that still reads (one flipped
// bit in a reward) is an error naming the file and both digests. Without a digest (another
// writer's dataset) it reads, except in shipped data.
TEST_F(DatasetTest, DigestCatchesAChangeThatStillReads) {
  const std::string good = read_json(meta())["gairl"]["sha256"]["main_data.hdf5"];
  ASSERT_EQ(good.size(), 64u);
  EXPECT_EQ(read_dataset(dir_, env_).episodes.size(), 3u);
  Dataset changed = make_dataset(env_, {5, 7, 3});
  changed.episodes[1].rewards[2] = std::nextafter(changed.episodes[1].rewards[2], 1e9);
  const fs::path other = tmp_.path() / "other";
  write_dataset(other, changed);
  fs::copy_file(other / "data/main_data.hdf5", h5(), fs::copy_options::overwrite_existing);
  const std::string e = read_error(dir_, &env_);
  EXPECT_EQ(e.rfind(name() + "/data/main_data.hdf5: SHA-256 is " +
                        read_json(other / "data/metadata.json")["gairl"]["sha256"]["main_data.hdf5"]
                            .get<std::string>() +
                        ", expected " + good + " (recorded in " + name() + "/data/metadata.json)",
                    0),
            0u)
      << e;
  write_dataset_digest(dir_);
  EXPECT_EQ(read_dataset(dir_).episodes[1].rewards[2], changed.episodes[1].rewards[2]);
  nlohmann::json j = read_json(meta());
  j["gairl"]["sha256"] = "abc";
  write_json(meta(), j);
  EXPECT_NE(read_error(dir_).find("gairl.sha256 must be"), std::string::npos) << read_error(dir_);
  j["gairl"].erase("sha256");
  write_json(meta(), j);
  EXPECT_EQ(read_dataset(dir_).episodes.size(), 3u);  // a user's dataset: the digest is optional
}

TEST(DatasetWrite, ShapeErrorsNameEpisodeAndField) {
  TempDir tmp;
  FakeEnv env = hopper();
  Dataset d = make_dataset(env, {3, 4});
  d.episodes[1].actions.resize(2, 4);
  try {
    write_dataset(tmp.path() / "x", d);
    FAIL();
  } catch (const ShapeError& e) {
    EXPECT_EQ(std::string(e.what()), (tmp.path() / "x").string() +
                                         ": episode_1/actions is 2 × 4, expected 3 × 4 for "
                                         "Box(-1, 1, (3,), float32)");
  }
  d = make_dataset(env, {3});
  d.episodes[0].truncations.pop_back();
  EXPECT_THROW(write_dataset(tmp.path() / "x", d), ShapeError);
  FakeEnv cp = cartpole();
  d = make_dataset(cp, {3});
  d.episodes[0].actions(0, 1) = 2;
  EXPECT_THROW(write_dataset(tmp.path() / "x", d), ShapeError);
  EXPECT_FALSE(fs::exists(tmp.path() / "x/data/metadata.json"));
}

TEST(DatasetHelpers, PairsReturnsAndDescribe) {
  FakeEnv env = cartpole();
  Dataset d = make_dataset(env, {2, 3});
  StateActionPairs p = state_action_pairs(d);
  ASSERT_EQ(p.observations.rows(), 4);
  ASSERT_EQ(p.observations.cols(), 5);
  ASSERT_EQ(p.actions.rows(), 1);
  EXPECT_EQ(p.observations.col(2), d.episodes[1].observations.col(0));  // final obs of ep 0 skipped
  EXPECT_EQ(p.observations.col(4), d.episodes[1].observations.col(2));
  EXPECT_EQ(p.actions(0, 3), d.episodes[1].actions(0, 1));
  ReturnStats r = episode_returns(d);
  double g0 = 2.0 / 3.0 + 1e-9, g1 = 1.0 + 3e-9 - 3.0;
  EXPECT_NEAR(r.mean, (g0 + g1) / 2, 1e-12);
  EXPECT_NEAR(r.std, std::abs(g0 - g1) / 2, 1e-12);
  EXPECT_NEAR(r.min, g1, 1e-12);
  EXPECT_NEAR(r.max, g0, 1e-12);
  EXPECT_EQ(r.episodes, 2);
  std::string s = describe(d, "demos/cp");
  EXPECT_NE(s.find("gairl/test/optimal-v0  (demos/cp)"), std::string::npos) << s;
  EXPECT_NE(s.find("CartPole-v1  (time limit 1000 steps)"), std::string::npos) << s;
  EXPECT_NE(s.find("2  (5 steps; length 2 … 3, mean 2.5)"), std::string::npos) << s;
  EXPECT_NE(s.find("1 terminated, 1 truncated, 0 cut off"), std::string::npos) << s;
  EXPECT_NE(s.find("quality      optimal"), std::string::npos) << s;
}

}  // namespace
}  // namespace gairl
