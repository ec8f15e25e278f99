// safetensors: byte layout against the format's reference examples and committed golden files,
// exact round trips, PyTorch naming of Mlp parameters, and an error for every kind of bad file.
#include "gairl/nn/safetensors.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gairl/core/error.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;

const fs::path kGoldenDir = fs::path(GAIRL_TEST_DATA_DIR) / "nn";

std::string read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void write_bytes(const fs::path& p, const std::string& b) {
  std::ofstream f(p, std::ios::binary);
  f.write(b.data(), static_cast<std::streamsize>(b.size()));
}

std::string le64(uint64_t n) {
  std::string s;
  for (int i = 0; i < 8; ++i) s.push_back(static_cast<char>((n >> (8 * i)) & 0xff));
  return s;
}

// A file from a header text and data bytes, the header padded as the format asks.
std::string make_file(std::string header, const std::string& data) {
  header.append((8 - header.size() % 8) % 8, ' ');
  return le64(header.size()) + header + data;
}

class SafetensorsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("gairl_st_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// The small network of the golden file: exact binary fractions so the bytes are reproducible.
Mlp golden_net() {
  MlpConfig c;
  c.sizes = {2, 3, 1};
  c.hidden = Activation::kTanh;
  c.output = Activation::kTanh;
  c.output_scale = 2.f;
  Mlp net(c);
  for (Eigen::Index i = 0; i < net.num_params(); ++i) net.params()(i) = 0.125f * float(i - 6);
  return net;
}

TensorMap mixed_tensors() {
  TensorMap t;
  const float f[] = {1.f, -2.f, 0.5f, 3.25f};
  const double d[] = {0.1, -1e300};
  t["z.f32"] = Tensor::f32({2, 2}, f);
  t["a.f64"] = Tensor::f64({2}, d);
  t["m.step"] = Tensor::scalar_i64(-7);
  t["empty"] = Tensor::f32({0, 3}, nullptr);
  return t;
}

TEST_F(SafetensorsTest, MatchesTheFormatsReferenceExamples) {
  // Facts from the format's reference implementation: one F32 tensor [1, 2, 3] = 0…5.
  const float v[] = {0, 1, 2, 3, 4, 5};
  TensorMap t{{"attn.0", Tensor::f32({1, 2, 3}, v)}};
  std::string data(reinterpret_cast<const char*>(v), sizeof(v));
  EXPECT_EQ(serialize_safetensors(t),
            make_file(R"({"attn.0":{"dtype":"F32","shape":[1,2,3],"data_offsets":[0,24]}})", data));
  // No tensors: "{}" padded to 8 bytes; with metadata it comes first.
  EXPECT_EQ(serialize_safetensors({}), le64(8) + "{}      ");
  EXPECT_EQ(serialize_safetensors({}, {{"framework", "pt"}}),
            le64(40) + R"({"__metadata__":{"framework":"pt"}})" + "     ");
}

TEST_F(SafetensorsTest, LayoutIsDtypeDescendingThenName) {
  const std::string bytes = serialize_safetensors(mixed_tensors(), {{"k", "v"}, {"a", "b"}});
  const uint64_t n =
      static_cast<unsigned char>(bytes[0]) | (uint64_t(static_cast<unsigned char>(bytes[1])) << 8);
  const std::string header = bytes.substr(8, n);
  EXPECT_EQ(
      header.find(
          R"({"__metadata__":{"a":"b","k":"v"},"m.step":{"dtype":"I64","shape":[],)"
          R"("data_offsets":[0,8]},"a.f64":{"dtype":"F64","shape":[2],"data_offsets":[8,24]},)"
          R"("empty":{"dtype":"F32","shape":[0,3],"data_offsets":[24,24]},)"
          R"("z.f32":{"dtype":"F32","shape":[2,2],"data_offsets":[24,40]}})"),
      0u);
  EXPECT_EQ(n % 8, 0u);
  EXPECT_EQ(bytes.size(), 8 + n + 40);
}

TEST_F(SafetensorsTest, NamedTensorsRoundTripExactly) {
  const TensorMap t = mixed_tensors();
  const TensorMetadata m = {{"note", "ünïcode ✓"}, {"format", "pt"}};
  const fs::path p = dir_ / "sub" / "mixed.safetensors";
  write_safetensors(p, t, m);
  const SafetensorsContent c = read_safetensors(p);
  EXPECT_EQ(c.tensors, t);
  EXPECT_EQ(c.metadata, m);
  EXPECT_EQ(c.tensors.at("a.f64").to_f64()[1], -1e300);
  EXPECT_EQ(c.tensors.at("m.step").to_i64()[0], -7);
  // Written through a temporary file (core/json_file.h's write_file_atomic), none left behind,
  // also when the write fails.
  auto entries = [&] {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_ / "sub"))
      names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  };
  EXPECT_EQ(entries(), std::vector<std::string>{"mixed.safetensors"});
  fs::create_directories(dir_ / "sub" / "blocked.safetensors");  // a folder in the way
  EXPECT_THROW(write_safetensors(dir_ / "sub" / "blocked.safetensors", t, m), IoError);
  EXPECT_EQ(entries(), (std::vector<std::string>{"blocked.safetensors", "mixed.safetensors"}));
}

TEST_F(SafetensorsTest, GoldenFilesAreByteExact) {
  // To regenerate after a deliberate format change: GAIRL_UPDATE_GOLDEN=1 gairl_nn_tests.
  const bool update = std::getenv("GAIRL_UPDATE_GOLDEN") != nullptr;
  const fs::path mlp_file = dir_ / "mlp.safetensors";
  save_mlp(golden_net(), mlp_file);
  const std::string mixed = serialize_safetensors(mixed_tensors(), {{"k", "v"}, {"a", "b"}});
  if (update) {
    fs::copy_file(mlp_file, kGoldenDir / "mlp_2_3_1.safetensors",
                  fs::copy_options::overwrite_existing);
    write_bytes(kGoldenDir / "mixed_dtypes.safetensors", mixed);
  }
  EXPECT_EQ(read_bytes(mlp_file), read_bytes(kGoldenDir / "mlp_2_3_1.safetensors"));
  EXPECT_EQ(mixed, read_bytes(kGoldenDir / "mixed_dtypes.safetensors"));
  // The committed file loads back into the same network.
  const Mlp loaded = load_mlp(kGoldenDir / "mlp_2_3_1.safetensors");
  EXPECT_EQ(loaded.params(), golden_net().params());
  EXPECT_EQ(loaded.config().output_scale, 2.f);
}

TEST_F(SafetensorsTest, MlpUsesSequentialNamesAndRoundTrips) {
  Rng rng(5);
  MlpConfig c;
  c.sizes = {26, 100, 100, 6};
  c.hidden = Activation::kRelu;
  c.output = Activation::kTanh;
  c.output_scale = 0.75f;
  const Mlp net(c, rng);
  TensorMap t;
  TensorMetadata m;
  mlp_to_tensors(net, t, m, "actor.");
  ASSERT_EQ(t.size(), 6u);
  EXPECT_EQ(t.at("actor.0.weight").shape, (std::vector<int64_t>{100, 26}));
  EXPECT_EQ(t.at("actor.2.bias").shape, (std::vector<int64_t>{100}));
  EXPECT_EQ(t.at("actor.4.weight").shape, (std::vector<int64_t>{6, 100}));
  // [out, in] row-major: element (i, j) is W(i, j), as torch's weight[i][j].
  EXPECT_EQ(t.at("actor.0.weight").to_f32()[1 * 26 + 3], net.weight(0)(1, 3));
  EXPECT_EQ(m.at("actor.mlp.sizes"), "26,100,100,6");
  EXPECT_EQ(m.at("actor.mlp.hidden"), "relu");
  EXPECT_EQ(m.at("actor.mlp.output_scale"), "0.75");
  EXPECT_EQ(m.at("actor.mlp.torch"),
            "nn.Sequential(nn.Linear(26, 100), nn.ReLU(), nn.Linear(100, 100), nn.ReLU(), "
            "nn.Linear(100, 6), nn.Tanh()) then times 0.75");

  const fs::path p = dir_ / "net.safetensors";
  save_mlp(net, p);
  const Mlp back = load_mlp(p);
  EXPECT_EQ(back.params(), net.params());
  EXPECT_EQ(back.config().sizes, c.sizes);
  EXPECT_EQ(back.config().hidden, Activation::kRelu);
  EXPECT_EQ(back.config().output, Activation::kTanh);
  Mlp into(c);
  load_mlp_into(into, p);
  EXPECT_EQ(into.params(), net.params());
  EXPECT_EQ(read_safetensors(p).metadata.at("format"), "pt");
}

// Runs `f`, expects an IoError whose message contains every fragment.
template <typename F>
void expect_io_error(F f, std::initializer_list<std::string> fragments) {
  try {
    f();
    ADD_FAILURE() << "no IoError";
  } catch (const IoError& e) {
    for (const std::string& frag : fragments)
      EXPECT_NE(std::string(e.what()).find(frag), std::string::npos)
          << "message: " << e.what() << "\nmissing: " << frag;
  }
}

// The metadata alone comes from the header; a file cut inside its tensor data still gives it,
// one cut inside the header gets the same errors as a whole read.
TEST_F(SafetensorsTest, MetadataIsReadFromTheHeaderAlone) {
  const fs::path good = dir_ / "meta.safetensors";
  save_mlp(golden_net(), good);
  const TensorMetadata whole = read_safetensors(good).metadata;
  ASSERT_FALSE(whole.empty());
  EXPECT_EQ(read_safetensors_metadata(good), whole);
  const std::string bytes = read_bytes(good);
  const fs::path cut = dir_ / "cut.safetensors";
  write_bytes(cut, bytes.substr(0, bytes.size() - 4));  // the tensors are not read
  EXPECT_EQ(read_safetensors_metadata(cut), whole);
  write_bytes(cut, bytes.substr(0, 40));
  expect_io_error([&] { read_safetensors_metadata(cut); }, {cut.string(), "truncated"});
  write_bytes(cut, bytes.substr(0, 5));
  expect_io_error([&] { read_safetensors_metadata(cut); }, {cut.string(), "5 bytes"});
  expect_io_error([&] { read_safetensors_metadata(dir_ / "none.safetensors"); },
                  {"cannot open", "none.safetensors"});
}

TEST_F(SafetensorsTest, EveryBadFileGetsItsError) {
  const fs::path good = dir_ / "good.safetensors";
  save_mlp(golden_net(), good);
  const std::string bytes = read_bytes(good);
  const fs::path bad = dir_ / "bad.safetensors";
  const std::string name = bad.string();
  auto load_bad = [&](const std::string& content) {
    write_bytes(bad, content);
    return [&] { load_mlp(bad); };
  };
  const std::string w4 = std::string(16, '\0');  // 4 floats

  expect_io_error([&] { load_mlp(dir_ / "missing.safetensors"); }, {"cannot open", "missing"});
  expect_io_error(load_bad(bytes.substr(0, 5)), {name, "truncated", "5 bytes"});
  expect_io_error(load_bad(bytes.substr(0, 40)), {name, "truncated", "header length"});
  expect_io_error(load_bad(bytes.substr(0, bytes.size() - 4)), {name, "outside the data section"});
  expect_io_error(load_bad(le64(1ull << 40) + "{}"), {name, "100 MB"});
  expect_io_error(load_bad(make_file("{\"a\": [1, 2", "")), {name, "not valid JSON"});
  expect_io_error(load_bad(make_file("[1, 2]", "")), {name, "not an object"});
  expect_io_error(
      load_bad(make_file(R"({"0.weight":{"dtype":"F16","shape":[2],"data_offsets":[0,4]}})",
                         std::string(4, '\0'))),
      {name, "'0.weight'", "F16"});
  expect_io_error(load_bad(make_file(R"({"x":{"dtype":"Q7","shape":[1],"data_offsets":[0,4]}})",
                                     w4.substr(12))),
                  {name, "unknown dtype"});
  expect_io_error(
      load_bad(make_file(R"({"x":{"dtype":"F32","shape":[4],"data_offsets":[0,32]}})", w4)),
      {name, "'x'", "outside the data section"});
  expect_io_error(
      load_bad(make_file(R"({"x":{"dtype":"F32","shape":[3],"data_offsets":[0,16]}})", w4)),
      {name, "needs 12 bytes"});
  expect_io_error(load_bad(make_file(R"({"x":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                                     R"("y":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})",
                                     w4)),
                  {name, "overlap or leave a gap"});
  expect_io_error(
      load_bad(make_file(R"({"x":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", w4)),
      {name, "8 bytes after the last tensor"});
  expect_io_error(
      load_bad(make_file(R"({"x":{"dtype":"F32","shape":[-2],"data_offsets":[0,8]}})", w4)),
      {name, "non-negative"});
  expect_io_error(load_bad(make_file(R"({"__metadata__":{"a":3}})", "")), {name, "'a'", "string"});
}

TEST_F(SafetensorsTest, TensorsThatDoNotFitTheNetwork) {
  const Mlp net = golden_net();  // 2-3-1
  TensorMap t;
  TensorMetadata m;
  mlp_to_tensors(net, t, m);
  Mlp target(net.config());
  const std::string src = "ckpt.safetensors";

  TensorMap missing = t;
  missing.erase("2.bias");
  expect_io_error([&] { mlp_from_tensors(target, missing, "", src); },
                  {src, "'2.bias'", "missing"});
  TensorMap extra = t;
  extra["4.weight"] = Tensor::f32({1, 1}, std::vector<float>{1.f}.data());
  expect_io_error([&] { mlp_from_tensors(target, extra, "", src); },
                  {src, "'4.weight'", "does not fit"});
  TensorMap wrong_shape = t;
  wrong_shape["0.weight"] = Tensor::f32({3, 3}, std::vector<float>(9).data());
  expect_io_error([&] { mlp_from_tensors(target, wrong_shape, "", src); },
                  {src, "'0.weight'", "F32 [3, 3]", "F32 [3, 2]"});
  TensorMap wrong_dtype = t;
  wrong_dtype["2.bias"] = Tensor::f64({1}, std::vector<double>{1.0}.data());
  expect_io_error([&] { mlp_from_tensors(target, wrong_dtype, "", src); },
                  {src, "'2.bias'", "F64 [1]", "expected F32 [1]"});
  EXPECT_EQ(target.params().cwiseAbs().sum(), 0.f);  // unchanged by the failed loads

  // Other names (another network's, optimiser state) are ignored.
  TensorMap with_other = t;
  with_other["critic.0.weight"] = Tensor::f32({1}, std::vector<float>{1.f}.data());
  with_other["adam.step"] = Tensor::scalar_i64(3);
  mlp_from_tensors(target, with_other, "", src);
  EXPECT_EQ(target.params(), net.params());

  // A file of another architecture, loaded into an existing network.
  const fs::path p = dir_ / "other.safetensors";
  MlpConfig oc;
  oc.sizes = {2, 5, 1};
  save_mlp(Mlp(oc), p);
  expect_io_error([&] { load_mlp_into(target, p); }, {p.string(), "Mlp 2-5-1", "Mlp 2-3-1"});
  // Metadata that is not an architecture.
  expect_io_error(
      [&] {
        mlp_config_from_metadata({{"mlp.sizes", "4,x"}}, "", src);
      },
      {src, "mlp.sizes", "4,x"});
  expect_io_error([&] { mlp_config_from_metadata({}, "", src); }, {src, "mlp.sizes", "missing"});
}

// Found by fuzz/safetensors_fuzz.cc: metadata naming a huge network over small tensors made
// load_mlp allocate what the metadata said (std::bad_alloc, or an out-of-memory abort) before it
// compared the tensors; now the sizes are checked against the tensors first.
TEST_F(SafetensorsTest, MetadataSizesMustMatchTheTensorsBeforeAllocating) {
  TensorMap t;
  TensorMetadata m;
  mlp_to_tensors(golden_net(), t, m);  // 2-3-1
  m["mlp.sizes"] = "2000000000,2000000000,1";
  const fs::path p = dir_ / "huge.safetensors";
  write_safetensors(p, t, m);
  expect_io_error([&] { load_mlp(p); },
                  {p.string(), "mlp.sizes", "2000000000,2000000000,1", "'0.weight'", "F32 [3, 2]"});
  Mlp into(golden_net().config());
  expect_io_error([&] { load_mlp_into(into, p); }, {p.string(), "mlp.sizes", "'0.weight'"});
  m["mlp.sizes"] = "2,3,1,1";  // one layer more than the file holds
  write_safetensors(p, t, m);
  expect_io_error([&] { load_mlp(p); }, {p.string(), "'4.weight'", "missing"});
}

// Found by fuzz/safetensors_fuzz.cc: a shape entry nested 100,000 deep was written into the
// error message recursively and overflowed the stack.
TEST_F(SafetensorsTest, DeeplyNestedHeaderIsAnIoError) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const fs::path p = dir_ / "deep.safetensors";
  write_bytes(
      p, make_file(R"({"x":{"dtype":"F32","shape":[)" + deep + R"(],"data_offsets":[0,0]}})", ""));
  expect_io_error([&] { read_safetensors(p); }, {p.string(), "header is not valid JSON", "deep"});
}

}  // namespace
}  // namespace gairl
