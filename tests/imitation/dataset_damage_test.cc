// Minari-layout demonstration datasets that are damaged or malformed in every way we know of:
// each is an IoError naming the file and what is wrong, never a crash.
#include "dataset_fixture.h"
#include "gairl/imitation/dataset.h"

// HDF5 1.10.8 leaks the buffer of an object header whose checksum fails (H5O_protect), which the
// damaged-file tests provoke on purpose. LeakSanitizer reads these suppressions from the test
// executable; leaked HDF5 handles would not show up anyway, as HDF5 frees them at exit.
extern "C" const char* __lsan_default_suppressions() { return "leak:libhdf5\n"; }

namespace gairl {
namespace {

namespace fs = std::filesystem;
using namespace dataset_test;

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

}  // namespace
}  // namespace gairl
