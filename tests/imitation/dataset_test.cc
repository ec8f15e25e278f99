// Minari-layout demonstration datasets: exact round trips, the layout and metadata Minari
// reads, validation against an env, and write-side errors. Malformed files: dataset_damage_test.cc.
#include "gairl/imitation/dataset.h"

#include "dataset_fixture.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;
using namespace dataset_test;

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
