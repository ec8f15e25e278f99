// safetensors reading (fully validated), writing (reference layout) and Mlp save/load.
#include "gairl/nn/safetensors.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <system_error>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"

namespace gairl {
namespace {

constexpr uint64_t kMaxHeaderBytes = 100'000'000;  // the reference implementation's limit

// Order of the reference implementation's Dtype enum (BOOL < … < F32 < F64 < I64 < U64); tensors
// are laid out by descending rank so that wider types come first and stay aligned.
int dtype_rank(DType d) {
  switch (d) {
    case DType::kF32:
      return 11;
    case DType::kF64:
      return 12;
    case DType::kI64:
      return 13;
  }
  return 0;
}

std::optional<DType> parse_dtype(const std::string& s) {
  for (DType d : {DType::kF32, DType::kF64, DType::kI64})
    if (s == dtype_name(d)) return d;
  return std::nullopt;
}

bool is_other_safetensors_dtype(const std::string& s) {
  static const std::set<std::string> kOthers = {"BOOL", "U8",  "I8",   "F8_E5M2", "F8_E4M3", "I16",
                                                "U16",  "F16", "BF16", "I32",     "U32",     "U64"};
  return kOthers.count(s) > 0;
}

void put_u64_le(std::string& out, uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

uint64_t get_u64_le(std::string_view b) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(b[i]);
  return v;
}

}  // namespace

std::string serialize_safetensors(const TensorMap& tensors, const TensorMetadata& metadata) {
  std::vector<std::pair<const std::string*, const Tensor*>> order;
  for (const auto& [name, t] : tensors) {
    if (name == "__metadata__")
      throw ConfigError("safetensors: a tensor cannot be named __metadata__");
    for (int64_t s : t.shape)
      if (s < 0)
        throw ShapeError(fmt::format("safetensors: tensor '{}' has a negative dimension in {}",
                                     name, t.shape_string()));
    const uint64_t need = static_cast<uint64_t>(t.numel()) * dtype_size(t.dtype);
    if (t.data.size() != need)
      throw ShapeError(
          fmt::format("safetensors: tensor '{}' is {} and needs {} bytes, but holds {}", name,
                      t.describe(), need, t.data.size()));
    order.emplace_back(&name, &t);
  }
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
    const int ra = dtype_rank(a.second->dtype), rb = dtype_rank(b.second->dtype);
    return ra != rb ? ra > rb : *a.first < *b.first;
  });

  nlohmann::ordered_json header = nlohmann::ordered_json::object();
  if (!metadata.empty()) {
    nlohmann::ordered_json m = nlohmann::ordered_json::object();
    for (const auto& [k, v] : metadata) m[k] = v;
    header["__metadata__"] = std::move(m);
  }
  uint64_t offset = 0;
  for (const auto& [name, t] : order) {
    nlohmann::ordered_json info = nlohmann::ordered_json::object();
    info["dtype"] = dtype_name(t->dtype);
    info["shape"] = t->shape;
    info["data_offsets"] = {offset, offset + t->data.size()};
    offset += t->data.size();
    header[*name] = std::move(info);
  }
  std::string json;
  try {
    json = header.dump();
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(
        fmt::format("safetensors: a name or metadata value is not UTF-8 ({})", e.what()));
  }
  json.append((8 - json.size() % 8) % 8, ' ');

  std::string out;
  out.reserve(8 + json.size() + offset);
  put_u64_le(out, json.size());
  out += json;
  for (const auto& [name, t] : order)
    out.append(reinterpret_cast<const char*>(t->data.data()), t->data.size());
  return out;
}

namespace {

// The length prefix and the JSON header of `bytes` (a file from its start; the tensor data may
// be missing), checked: `n` gets the header's length.
nlohmann::json parse_header(std::string_view bytes, const std::string& source, uint64_t& n) {
  auto fail = [&](const std::string& what) { return IoError(fmt::format("{}: {}", source, what)); };
  if (bytes.size() < 8)
    throw fail(
        fmt::format("file is truncated: {} bytes, shorter than the 8-byte header length "
                    "of a safetensors file",
                    bytes.size()));
  n = get_u64_le(bytes);
  if (n > kMaxHeaderBytes)
    throw fail(
        fmt::format("header length {} exceeds the 100 MB limit (not a safetensors file?)", n));
  if (8 + n > bytes.size())
    throw fail(fmt::format("file is truncated: the header length says {} bytes but only {} follow",
                           n, bytes.size() - 8));
  nlohmann::json header;
  try {
    header = parse_json_text(bytes.substr(8, n));
  } catch (const nlohmann::json::exception& e) {
    throw fail(fmt::format("header is not valid JSON ({})", e.what()));
  }
  if (!header.is_object()) throw fail("header is JSON but not an object {…}");
  return header;
}

// The header's __metadata__ entry, checked (an object of strings).
TensorMetadata parse_metadata(const nlohmann::json& val, const std::string& source) {
  if (!val.is_object())
    throw IoError(fmt::format("{}: __metadata__ must be an object of strings", source));
  TensorMetadata out;
  for (const auto& [mk, mv] : val.items()) {
    if (!mv.is_string())
      throw IoError(fmt::format("{}: __metadata__ value of '{}' is {}, expected a string", source,
                                mk, mv.type_name()));
    out[mk] = mv.get<std::string>();
  }
  return out;
}

// One tensor's header entry: its dtype, shape and byte range in the data section.
struct SafetensorsEntry {
  std::string name;
  DType dtype;
  std::vector<int64_t> shape;
  uint64_t begin, end;
};

// The entry parsers' messages start with `where`: "SOURCE: tensor 'NAME'".
DType parse_entry_dtype(const nlohmann::json& val, const std::string& where) {
  if (!val.contains("dtype") || !val["dtype"].is_string())
    throw IoError(where + ": missing string field \"dtype\"");
  const std::string ds = val["dtype"].get<std::string>();
  const std::optional<DType> dt = parse_dtype(ds);
  if (!dt) {
    if (is_other_safetensors_dtype(ds))
      throw IoError(fmt::format("{} has dtype {}; gairl reads F32, F64 and I64", where, ds));
    throw IoError(fmt::format("{} has unknown dtype \"{}\"", where, ds));
  }
  return *dt;
}

// The entry's shape; `numel` gets its element count (checked against 64-bit overflow).
std::vector<int64_t> parse_entry_shape(const nlohmann::json& val, const std::string& where,
                                       uint64_t& numel) {
  if (!val.contains("shape") || !val["shape"].is_array())
    throw IoError(where + ": missing array field \"shape\"");
  std::vector<int64_t> shape;
  numel = 1;
  for (const auto& d : val["shape"]) {
    if (!d.is_number_unsigned())
      throw IoError(fmt::format("{}: shape entries must be non-negative integers (got {})", where,
                                json_excerpt(d)));
    const uint64_t dim = d.get<uint64_t>();
    if (dim > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()) ||
        __builtin_mul_overflow(numel, dim, &numel))
      throw IoError(
          fmt::format("{}: shape {} overflows 64 bits", where, json_excerpt(val["shape"])));
    shape.push_back(static_cast<int64_t>(dim));
  }
  return shape;
}

// A tensor entry of the header, checked: a known dtype, a shape, and data_offsets inside the
// data section (`data_size` bytes) spanning exactly the bytes the dtype and shape need.
SafetensorsEntry parse_tensor_entry(const std::string& key, const nlohmann::json& val,
                                    uint64_t data_size, const std::string& source) {
  const std::string where = fmt::format("{}: tensor '{}'", source, key);
  if (!val.is_object()) throw IoError(where + ": entry is not an object");
  const DType dtype = parse_entry_dtype(val, where);
  uint64_t numel = 1;
  SafetensorsEntry e{key, dtype, parse_entry_shape(val, where, numel), 0, 0};
  const auto& off = val.contains("data_offsets") ? val["data_offsets"] : nlohmann::json();
  if (!off.is_array() || off.size() != 2 || !off[0].is_number_unsigned() ||
      !off[1].is_number_unsigned())
    throw IoError(where + ": \"data_offsets\" must be two non-negative integers [begin, end]");
  e.begin = off[0].get<uint64_t>();
  e.end = off[1].get<uint64_t>();
  if (e.end < e.begin || e.end > data_size)
    throw IoError(
        fmt::format("{}: data_offsets [{}, {}] lie outside the data section ({} bytes "
                    "after the header)",
                    where, e.begin, e.end, data_size));
  uint64_t need = 0;
  if (__builtin_mul_overflow(numel, static_cast<uint64_t>(dtype_size(e.dtype)), &need))
    throw IoError(fmt::format("{}: shape {} overflows 64 bits", where, json_excerpt(val["shape"])));
  if (e.end - e.begin != need)
    throw IoError(fmt::format("{}: {} {} needs {} bytes but data_offsets [{}, {}] span {}", where,
                              val["dtype"].get<std::string>(), json_excerpt(val["shape"]), need,
                              e.begin, e.end, e.end - e.begin));
  return e;
}

// The tensors must tile the data section exactly, as the reference implementation requires.
// Sorts `entries` by their byte range.
void check_tensors_tile_data(std::vector<SafetensorsEntry>& entries, uint64_t data_size,
                             const std::string& source) {
  std::sort(entries.begin(), entries.end(),
            [](const SafetensorsEntry& a, const SafetensorsEntry& b) {
              return a.begin != b.begin ? a.begin < b.begin : a.end < b.end;
            });
  uint64_t pos = 0;
  for (const SafetensorsEntry& e : entries) {
    if (e.begin != pos)
      throw IoError(
          fmt::format("{}: tensor '{}' starts at byte {} but the previous one ends at {} "
                      "(tensors overlap or leave a gap)",
                      source, e.name, e.begin, pos));
    pos = e.end;
  }
  if (pos != data_size)
    throw IoError(
        fmt::format("{}: {} bytes after the last tensor: the data section has {} bytes, the "
                    "tensors cover {}",
                    source, data_size - pos, data_size, pos));
}

}  // namespace

SafetensorsContent parse_safetensors(std::string_view bytes, const std::string& source) {
  uint64_t n = 0;
  const nlohmann::json header = parse_header(bytes, source, n);
  const std::string_view data = bytes.substr(8 + n);
  std::vector<SafetensorsEntry> entries;
  SafetensorsContent out;
  for (const auto& [key, val] : header.items()) {
    if (key == "__metadata__")
      out.metadata = parse_metadata(val, source);
    else
      entries.push_back(parse_tensor_entry(key, val, data.size(), source));
  }
  check_tensors_tile_data(entries, data.size(), source);
  for (SafetensorsEntry& e : entries) {
    Tensor t;
    t.dtype = e.dtype;
    t.shape = std::move(e.shape);
    t.data.assign(reinterpret_cast<const unsigned char*>(data.data()) + e.begin,
                  reinterpret_cast<const unsigned char*>(data.data()) + e.end);
    out.tensors.emplace(std::move(e.name), std::move(t));
  }
  return out;
}

void write_safetensors(const std::filesystem::path& path, const TensorMap& tensors,
                       const TensorMetadata& metadata) {
  const std::string bytes = serialize_safetensors(tensors, metadata);
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  if (ec)
    throw IoError(
        fmt::format("cannot create directory {}: {}", path.parent_path().string(), ec.message()));
  write_file_atomic(path, bytes);
}

SafetensorsContent read_safetensors(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw IoError(fmt::format("cannot open {}: {}", path.string(), std::strerror(errno)));
  std::ostringstream ss;
  ss << f.rdbuf();
  if (f.bad()) throw IoError(fmt::format("cannot read {}", path.string()));
  return parse_safetensors(ss.str(), path.string());
}

TensorMetadata read_safetensors_metadata(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw IoError(fmt::format("cannot open {}: {}", path.string(), std::strerror(errno)));
  // The length prefix, then as much of the header as it announces (within the limit):
  // parse_header checks both as a whole read does; the tensor data is not read.
  std::string head(8, '\0');
  f.read(head.data(), 8);
  head.resize(static_cast<size_t>(f.gcount()));
  if (head.size() == 8) {
    const uint64_t len = get_u64_le(head);
    if (len <= kMaxHeaderBytes) {
      head.resize(8 + len);
      f.read(head.data() + 8, static_cast<std::streamsize>(len));
      head.resize(8 + static_cast<size_t>(f.gcount()));
    }
  }
  uint64_t n = 0;
  const nlohmann::json header = parse_header(head, path.string(), n);
  return header.contains("__metadata__") ? parse_metadata(header["__metadata__"], path.string())
                                         : TensorMetadata{};
}

// ---- Mlp ----

namespace {

std::string linear_name(const std::string& prefix, int layer, const char* what) {
  return fmt::format("{}{}.{}", prefix, 2 * layer, what);
}

const std::string& meta(const TensorMetadata& m, const std::string& key,
                        const std::string& source) {
  auto it = m.find(key);
  if (it == m.end())
    throw IoError(fmt::format("{}: metadata key '{}' is missing (not saved by gairl's save_mlp?)",
                              source, key));
  return it->second;
}

Activation meta_activation(const TensorMetadata& m, const std::string& key,
                           const std::string& source) {
  const std::string& v = meta(m, key, source);
  const std::optional<Activation> a = parse_activation(v);
  if (!a)
    throw IoError(fmt::format("{}: metadata '{}' is \"{}\", expected identity, tanh or relu",
                              source, key, v));
  return *a;
}

// The widths a file's metadata names must be those of its weight tensors before a network of
// that size is allocated: the header alone could otherwise ask for any amount of memory (found by
// fuzz/safetensors_fuzz.cc: "100000,100000,1" over a few bytes of tensors).
void check_sizes_match_tensors(const MlpConfig& c, const TensorMap& tensors,
                               const std::string& prefix, const std::string& source) {
  for (size_t l = 0; l + 1 < c.sizes.size(); ++l) {
    const std::string name = linear_name(prefix, static_cast<int>(l), "weight");
    const std::vector<int64_t> want = {c.sizes[l + 1], c.sizes[l]};
    auto it = tensors.find(name);
    if (it == tensors.end() || it->second.shape != want)
      throw IoError(fmt::format(
          "{}: metadata '{}mlp.sizes' is \"{}\", but tensor '{}' is {} (the sizes need [{}, {}])",
          source, prefix, fmt::join(c.sizes, ","), name,
          it == tensors.end() ? "missing" : it->second.describe(), want[0], want[1]));
  }
}

}  // namespace

void mlp_to_tensors(const Mlp& net, TensorMap& tensors, TensorMetadata& metadata,
                    const std::string& prefix) {
  for (int l = 0; l < net.num_layers(); ++l) {
    const auto w = net.weight(l);
    const auto b = net.bias(l);
    tensors[linear_name(prefix, l, "weight")] = Tensor::f32({w.rows(), w.cols()}, w.data());
    tensors[linear_name(prefix, l, "bias")] = Tensor::f32({b.size()}, b.data());
  }
  const MlpConfig& c = net.config();
  metadata[prefix + "mlp.sizes"] = fmt::format("{}", fmt::join(c.sizes, ","));
  metadata[prefix + "mlp.hidden"] = std::string(activation_name(c.hidden));
  metadata[prefix + "mlp.output"] = std::string(activation_name(c.output));
  metadata[prefix + "mlp.output_scale"] = fmt::format("{}", c.output_scale);
  metadata[prefix + "mlp.torch"] = net.torch_module();
}

MlpConfig mlp_config_from_metadata(const TensorMetadata& metadata, const std::string& prefix,
                                   const std::string& source) {
  MlpConfig c;
  const std::string key = prefix + "mlp.sizes";
  const std::string& sizes = meta(metadata, key, source);
  const char* p = sizes.data();
  const char* end = p + sizes.size();
  while (p < end) {
    int v = 0;
    auto [q, ec] = std::from_chars(p, end, v);
    if (ec != std::errc() || v < 1 || (q != end && *q != ','))
      throw IoError(
          fmt::format("{}: metadata '{}' is \"{}\", expected positive widths like "
                      "\"4,100,100,2\"",
                      source, key, sizes));
    c.sizes.push_back(v);
    p = q == end ? q : q + 1;
  }
  if (c.sizes.size() < 2)
    throw IoError(fmt::format("{}: metadata '{}' is \"{}\", expected at least two widths", source,
                              key, sizes));
  c.hidden = meta_activation(metadata, prefix + "mlp.hidden", source);
  c.output = meta_activation(metadata, prefix + "mlp.output", source);
  const std::string skey = prefix + "mlp.output_scale";
  const std::string& s = meta(metadata, skey, source);
  float scale = 0;
  auto [q, ec] = std::from_chars(s.data(), s.data() + s.size(), scale);
  if (ec != std::errc() || q != s.data() + s.size() || !std::isfinite(scale) || scale == 0.0f)
    throw IoError(fmt::format("{}: metadata '{}' is \"{}\", expected a finite non-zero number",
                              source, skey, s));
  c.output_scale = scale;
  return c;
}

void mlp_from_tensors(Mlp& net, const TensorMap& tensors, const std::string& prefix,
                      const std::string& source) {
  if (net.num_layers() == 0)
    throw InvalidState("mlp_from_tensors: the network is empty (default-constructed)");
  // Names under the prefix that look like a Sequential's parameters must all belong to the net.
  std::set<std::string> expected;
  for (int l = 0; l < net.num_layers(); ++l) {
    expected.insert(linear_name(prefix, l, "weight"));
    expected.insert(linear_name(prefix, l, "bias"));
  }
  for (const auto& [name, t] : tensors) {
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    const size_t dot = rest.find('.');
    const bool indexed = dot != std::string::npos && dot > 0 &&
                         std::all_of(rest.begin(), rest.begin() + dot,
                                     [](unsigned char ch) { return std::isdigit(ch) != 0; }) &&
                         (rest.substr(dot) == ".weight" || rest.substr(dot) == ".bias");
    if (indexed && !expected.count(name))
      throw IoError(
          fmt::format("{}: tensor '{}' does not fit {} (its linear layers are at "
                      "indices 0, 2, …, {})",
                      source, name, net.describe(), 2 * (net.num_layers() - 1)));
  }
  Vec p(net.num_params());
  for (int l = 0; l < net.num_layers(); ++l) {
    const int in = net.sizes()[l], out = net.sizes()[l + 1];
    for (const char* what : {"weight", "bias"}) {
      const std::string name = linear_name(prefix, l, what);
      auto it = tensors.find(name);
      if (it == tensors.end())
        throw IoError(
            fmt::format("{}: tensor '{}' is missing ({} needs it)", source, name, net.describe()));
      const bool is_w = what[0] == 'w';
      const std::vector<int64_t> shape =
          is_w ? std::vector<int64_t>{out, in} : std::vector<int64_t>{out};
      it->second.expect(DType::kF32, shape,
                        fmt::format("{}: tensor '{}' (for {})", source, name, net.describe()));
      const Eigen::Index off = is_w ? net.weight_offset(l) : net.bias_offset(l);
      std::memcpy(p.data() + off, it->second.data.data(), it->second.data.size());
      const Eigen::Index n = static_cast<Eigen::Index>(it->second.data.size() / sizeof(float));
      if (!p.segment(off, n).allFinite())
        throw IoError(fmt::format("{}: tensor '{}' holds a non-finite value", source, name));
    }
  }
  net.set_params(p);
}

void save_mlp(const Mlp& net, const std::filesystem::path& path) {
  TensorMap tensors;
  TensorMetadata metadata{{"format", "pt"}};
  mlp_to_tensors(net, tensors, metadata);
  write_safetensors(path, tensors, metadata);
}

void load_mlp_into(Mlp& net, const std::filesystem::path& path) {
  const SafetensorsContent c = read_safetensors(path);
  const std::string source = path.string();
  if (c.metadata.count("mlp.sizes")) {
    const MlpConfig fc = mlp_config_from_metadata(c.metadata, "", source);
    check_sizes_match_tensors(fc, c.tensors, "", source);
    const Mlp file_net(fc);
    if (fc.sizes != net.sizes() || fc.hidden != net.config().hidden ||
        fc.output != net.config().output || fc.output_scale != net.config().output_scale)
      throw IoError(fmt::format("{}: holds {}, the network to load into is {}", source,
                                file_net.describe(), net.describe()));
  }
  mlp_from_tensors(net, c.tensors, "", source);
}

Mlp load_mlp(const std::filesystem::path& path) {
  const SafetensorsContent c = read_safetensors(path);
  const MlpConfig config = mlp_config_from_metadata(c.metadata, "", path.string());
  check_sizes_match_tensors(config, c.tensors, "", path.string());
  Mlp net(config);
  mlp_from_tensors(net, c.tensors, "", path.string());
  return net;
}

}  // namespace gairl
