// Policy folders: acting for each kind, save/load round trips, and an error for every malformed
// piece of a folder.
#include "gairl/rl/policy.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "gairl/core/error.h"
#include "gairl/core/sha256.h"
#include "gairl/nn/safetensors.h"
#include "gairl/rl/tensor_file.h"
#include "test_vec.h"

namespace gairl {
namespace {

using testing::vals;
namespace fs = std::filesystem;

fs::path policy_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() /
               ("gairl_policy_test_" + name + "_" +
                std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::remove_all(d);
  return d;
}

Mlp net(std::vector<int> sizes, Activation out, uint64_t seed) {
  MlpConfig c;
  c.sizes = std::move(sizes);
  c.output = out;
  Rng rng(seed);
  return Mlp(c, rng);
}

Policy make(PolicyKind kind) {
  const Space obs = Space::box(3, -5.0f, 5.0f);
  switch (kind) {
    case PolicyKind::kQGreedy:
      return Policy(kind, net({3, 8, 2}, Activation::kIdentity, 1), obs, Space::discrete(2), "dqn",
                    "CartPole-v1");
    case PolicyKind::kCategorical:
      return Policy(kind, net({3, 8, 3}, Activation::kIdentity, 2), obs, Space::discrete(3), "trpo",
                    "X-v0");
    case PolicyKind::kDeterministic:
      return Policy(kind, net({3, 8, 2}, Activation::kTanh, 3), obs,
                    Space::box(Vec::Constant(2, -2.0f), Vec::Constant(2, 4.0f)), "td3", "Y-v0");
    case PolicyKind::kGaussian: {
      Policy p(kind, net({3, 8, 2}, Activation::kIdentity, 4), obs, Space::box(2, -1.0f, 1.0f),
               "trpo", "Z-v0");
      p.log_std = vals({-0.5f, 0.25f});
      return p;
    }
  }
  throw std::logic_error("kind");
}

void write_text(const fs::path& f, const std::string& s) { std::ofstream(f) << s; }

TEST(Policy, ActsAsEachKindPrescribes) {
  const Vec obs = vals({0.3f, -1.0f, 2.0f});
  {
    const Policy p = make(PolicyKind::kQGreedy);
    Eigen::Index best;
    p.net().predict(obs).col(0).maxCoeff(&best);
    EXPECT_EQ(p.act(obs).index, best);
  }
  {
    const Policy p = make(PolicyKind::kDeterministic);
    const Vec y = p.net().predict(obs).col(0);
    const Action a = p.act(obs);
    for (int i = 0; i < 2; ++i) EXPECT_FLOAT_EQ(a.values[i], -2.0f + (y[i] + 1) / 2 * 6.0f);
  }
  {
    const Policy p = make(PolicyKind::kGaussian);
    const Vec mean = p.net().predict(obs).col(0);
    EXPECT_EQ(p.act(obs).values, mean);
    Rng rng(9);
    Eigen::Vector2d sum(0, 0), sq(0, 0);
    const int n = 20000;
    for (int k = 0; k < n; ++k) {
      const Vec d = p.sample(obs, rng).values - mean;
      sum += d.cast<double>();
      sq += d.cast<double>().cwiseAbs2();
    }
    EXPECT_NEAR(sum[0] / n, 0.0, 0.02);
    EXPECT_NEAR(std::sqrt(sq[0] / n), std::exp(-0.5), 0.02);
    EXPECT_NEAR(std::sqrt(sq[1] / n), std::exp(0.25), 0.03);
  }
  {
    const Policy p = make(PolicyKind::kCategorical);
    const Vec logits = p.net().predict(obs).col(0);
    double z = 0;  // a scalar loop: GCC 12 flags Eigen's AVX-512 exp on 3 floats (false positive)
    for (int i = 0; i < 3; ++i) z += std::exp(double(logits[i]) - logits.maxCoeff());
    Rng rng(10);
    std::vector<int> counts(3, 0);
    const int n = 30000;
    for (int k = 0; k < n; ++k) ++counts[p.sample(obs, rng).index];
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(counts[i] / double(n), std::exp(logits[i] - logits.maxCoeff()) / z, 0.01);
  }
}

TEST(Policy, NormaliserIsAppliedBeforeTheNetwork) {
  Policy p = make(PolicyKind::kGaussian);
  p.obs_normalizer = std::make_pair(vals({1, 2, 3}), vals({2, 4, 8}));
  const Vec obs = vals({3, 6, 11});
  const Vec normalised = vals({1, 1, 1});
  EXPECT_EQ(p.act(obs).values, Vec(p.net().predict(normalised).col(0)));
}

TEST(Policy, SaveLoadRoundTripsEveryKind) {
  for (PolicyKind k : {PolicyKind::kQGreedy, PolicyKind::kDeterministic, PolicyKind::kCategorical,
                       PolicyKind::kGaussian}) {
    Policy p = make(k);
    p.extra["quality"] = "optimal";
    if (k == PolicyKind::kGaussian)
      p.obs_normalizer = std::make_pair(vals({1, 2, 3}), vals({1, 2, 3}));
    const fs::path d = policy_dir(policy_kind_name(k));
    p.save(d);
    const Policy q = Policy::load(d);
    EXPECT_EQ(q.kind(), k);
    EXPECT_EQ(q.algo(), p.algo());
    EXPECT_EQ(q.env_id(), p.env_id());
    EXPECT_TRUE(q.observation_space() == p.observation_space());
    EXPECT_TRUE(q.action_space() == p.action_space());
    EXPECT_EQ(q.net().sizes(), p.net().sizes());
    EXPECT_EQ(q.net().config().output, p.net().config().output);
    EXPECT_EQ(Vec(q.net().params()), Vec(p.net().params()));  // bitwise
    EXPECT_EQ(q.extra.at("quality"), "optimal");
    if (k == PolicyKind::kGaussian) {
      EXPECT_EQ(q.log_std, p.log_std);
      ASSERT_TRUE(q.obs_normalizer.has_value());
      EXPECT_EQ(q.obs_normalizer->second, p.obs_normalizer->second);
    }
    const Vec obs = vals({0.1f, 0.2f, -0.3f});
    const Action a = p.act(obs), b = q.act(obs);
    EXPECT_EQ(a.index, b.index);
    EXPECT_EQ(a.values, b.values);
    fs::remove_all(d);
  }
}

TEST(Policy, WeightsUseTorchSequentialNames) {
  const Policy p = make(PolicyKind::kDeterministic);
  const fs::path d = policy_dir("names");
  TensorMap extra;
  TensorMetadata unused;
  mlp_to_tensors(p.net(), extra, unused, "q1.");
  p.save(d, "critic.safetensors", extra);
  const auto [t, meta] = load_tensor_file(d / "model.safetensors");
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t.at("0.weight").shape, (std::vector<int64_t>{8, 3}));
  EXPECT_EQ(t.at("2.bias").shape, (std::vector<int64_t>{2}));
  EXPECT_EQ(t.at("0.weight").to_f32()[1], p.net().weight(0)(0, 1));  // row-major [out, in]
  EXPECT_EQ(load_tensor_file(d / "critic.safetensors").first.count("q1.2.weight"), 1u);
  EXPECT_TRUE(Policy::load(d).extra.at("files").contains("critic.safetensors"));
  fs::remove_all(d);
}

// Each malformed folder: the IoError names the file and the piece at fault.
class MalformedPolicy : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = policy_dir("bad");
    make(PolicyKind::kGaussian).save(dir_);
    std::ifstream in(dir_ / "policy.json");
    json_ = nlohmann::json::parse(in);
    tensors_ = load_tensor_file(dir_ / "model.safetensors").first;
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write_json() { write_text(dir_ / "policy.json", json_.dump()); }
  void write_tensors() { save_tensor_file(dir_ / "model.safetensors", tensors_); }
  void expect_error(const std::string& fragment) {
    try {
      Policy::load(dir_);
      ADD_FAILURE() << "no error; expected one containing '" << fragment << "'";
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }
  fs::path dir_;
  nlohmann::json json_;
  TensorMap tensors_;
};

TEST_F(MalformedPolicy, MissingFolderOrFiles) {
  fs::remove_all(dir_);
  expect_error("not a folder");
  fs::create_directories(dir_);
  expect_error("policy.json: not found");
  make(PolicyKind::kGaussian).save(dir_);
  fs::remove(dir_ / "model.safetensors");
  expect_error("model.safetensors: not found");
}

TEST_F(MalformedPolicy, JsonProblems) {
  write_text(dir_ / "policy.json", "{not json");
  expect_error("not valid JSON");
  write_text(dir_ / "policy.json", "[1, 2]");
  expect_error("JSON object");
  json_["format"] = "other";
  write_json();
  expect_error("format is 'other'");
}

TEST_F(MalformedPolicy, VersionKindAndMissingFields) {
  nlohmann::json keep = json_;
  json_["version"] = 7;
  write_json();
  expect_error("version 7 is not supported");
  json_ = keep;
  json_["kind"] = "sarsa";
  write_json();
  expect_error("kind 'sarsa' is unknown");
  json_ = keep;
  json_.erase("algo");
  write_json();
  expect_error("field 'algo' is missing");
  json_ = keep;
  json_["env_id"] = 3;
  write_json();
  expect_error("field 'env_id' must be a string");
  json_ = keep;
  json_.erase("obs_normalizer");
  write_json();
  expect_error("field 'obs_normalizer' is missing");
}

TEST_F(MalformedPolicy, SpacesAndNetworkShape) {
  nlohmann::json keep = json_;
  json_["observation_space"] = "box";
  write_json();
  expect_error("observation_space");
  json_ = keep;
  json_["action_space"] = Space::discrete(2).to_json();
  write_json();
  expect_error("a gaussian policy needs a Box action space");
  json_ = keep;
  json_["network"]["sizes"] = {4, 8, 2};
  write_json();
  expect_error("network.sizes starts with 4 inputs");
  json_ = keep;
  json_["network"]["sizes"] = {3, 8, 5};
  write_json();
  expect_error("network.sizes ends with 5 outputs");
  json_ = keep;
  json_["network"]["sizes"] = {3};
  write_json();
  expect_error("network.sizes must be a list of at least two");
  json_ = keep;
  json_["network"]["hidden"] = "swish";
  write_json();
  expect_error("network.hidden is 'swish'");
  json_ = keep;
  json_["network"]["sizes"] = {3, 9, 2};  // fits the spaces, not the saved weights
  write_json();
  expect_error("is F32 [8, 3], expected F32 [9, 3]");
}

TEST_F(MalformedPolicy, TensorProblems) {
  TensorMap keep = tensors_;
  tensors_.erase("2.bias");
  write_tensors();
  expect_error("tensor '2.bias' is missing");
  tensors_ = keep;
  tensors_.erase("log_std");
  write_tensors();
  expect_error("tensor 'log_std' is missing");
  tensors_ = keep;
  const double d[2] = {0, 0};
  tensors_["2.bias"] = Tensor::f64({2}, d);
  write_tensors();
  expect_error("is F64 [2], expected F32 [2]");
  tensors_ = keep;
  Vec w = tensors_.at("0.bias").to_vec();
  w[0] = NAN;
  tensors_["0.bias"] = Tensor::from_vec(w);
  write_tensors();
  expect_error("tensor '0.bias' holds a non-finite value");
  tensors_ = keep;
  tensors_["extra"] = Tensor::from_vec(Vec(Vec::Zero(1)));
  write_tensors();
  expect_error("unexpected tensor 'extra'");
}

TEST_F(MalformedPolicy, NormaliserProblems) {
  json_["obs_normalizer"] = true;
  write_json();
  expect_error("tensor 'obs_mean' is missing");
  tensors_["obs_mean"] = Tensor::from_vec(Vec(Vec::Zero(3)));
  tensors_["obs_std"] = Tensor::from_vec(Vec(Vec::Zero(3)));
  write_tensors();
  expect_error("obs_std must be > 0");
  json_["obs_normalizer"] = "yes";
  write_json();
  expect_error("obs_normalizer must be true or false");
}

TEST_F(MalformedPolicy, TruncatedOrGarbledWeightsFile) {
  const fs::path f = dir_ / "model.safetensors";
  const auto size = fs::file_size(f);
  fs::resize_file(f, size - 5);
  expect_error("outside");
  fs::resize_file(f, 4);
  expect_error("truncated");
  write_text(f, std::string("\x10\x00\x00\x00\x00\x00\x00\x00", 8) + "{{{{{{{{{{{{{{{{");
  expect_error("header is not valid JSON");
}

// The digests of a policy folder: written at save, checked at load (a flipped bit in the weights
// that still parses is an error naming the file and both digests), optional for folders written
// before digests existed, required in shipped data.
TEST(PolicyDigest, AFlippedBitInTheWeightsIsAnErrorNamingTheFile) {
  const fs::path dir = policy_dir("digest");
  Policy p = make(PolicyKind::kDeterministic);
  TensorMap critic = {{"q1.0.bias", Tensor::from_vec(vals({1.0f, 2.0f}))}};
  p.save(dir, "critic.safetensors", critic);
  nlohmann::json j = nlohmann::json::parse(std::ifstream(dir / "policy.json"));
  const fs::path mf = dir / "model.safetensors";
  const std::string good = sha256_file(mf);
  EXPECT_EQ(j["sha256"]["model.safetensors"], good);
  EXPECT_EQ(j["sha256"]["critic.safetensors"], sha256_file(dir / "critic.safetensors"));
  EXPECT_NO_THROW(Policy::load(dir));
  // The lowest mantissa bit of the last weight: the file still parses, the policy barely changes.
  {
    std::fstream f(mf, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(fs::file_size(mf) - 4));
    char c = 0;
    f.get(c);
    f.seekp(static_cast<std::streamoff>(fs::file_size(mf) - 4));
    f.put(static_cast<char>(c ^ 1));
  }
  try {
    Policy::load(dir);
    ADD_FAILURE() << "a flipped bit passed";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(mf.string() + ": SHA-256 is " + sha256_file(mf) +
                                              ", expected " + good + " (recorded in " +
                                              (dir / "policy.json").string() + ")",
                                          0),
              0u)
        << e.what();
  }
  // write_policy_digests accepts the folder as it is now.
  write_policy_digests(dir);
  EXPECT_NO_THROW(Policy::load(dir));
  // The critic is checked as well.
  std::ofstream(dir / "critic.safetensors", std::ios::app) << " ";
  EXPECT_THROW(Policy::load(dir), IoError);
  fs::remove_all(dir);
}

TEST(PolicyDigest, OptionalInAUsersFolderRequiredInShippedData) {
  const fs::path root = policy_dir("shipped");
  const fs::path user = root / "user", shipped = root / "data" / "demonstrators" / "X-v0" / "q";
  for (const fs::path& d : {user, shipped}) {
    make(PolicyKind::kQGreedy).save(d);
    nlohmann::json j = nlohmann::json::parse(std::ifstream(d / "policy.json"));
    j.erase("sha256");  // as a folder written before digests were recorded
    write_text(d / "policy.json", j.dump(2));
  }
  const char* had = std::getenv("GAIRL_DATA_DIR");
  const std::string before = had ? had : "";
  ::setenv("GAIRL_DATA_DIR", root.c_str(), 1);  // `root` is now a data root: root/data is shipped
  EXPECT_NO_THROW(Policy::load(user));
  try {
    Policy::load(shipped);
    ADD_FAILURE() << "a shipped folder without digests passed";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("no 'sha256' field: a shipped policy folder"),
              std::string::npos)
        << e.what();
  }
  write_policy_digests(shipped);
  EXPECT_NO_THROW(Policy::load(shipped));
  if (had)
    ::setenv("GAIRL_DATA_DIR", before.c_str(), 1);
  else
    ::unsetenv("GAIRL_DATA_DIR");
  fs::remove_all(root);
}

}  // namespace
}  // namespace gairl
