// The policy folder: acting with each kind of policy, and policy.json + model.safetensors I/O
// with a checked error for every malformed piece.
#include "gairl/rl/policy.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/core/paths.h"
#include "gairl/core/sha256.h"
#include "gairl/nn/safetensors.h"
#include "gairl/rl/tensor_file.h"

namespace gairl {
namespace fs = std::filesystem;

namespace {
constexpr const char* kFormat = "gairl-policy";
constexpr int kVersion = 1;

const PolicyKind kKinds[] = {PolicyKind::kQGreedy, PolicyKind::kDeterministic,
                             PolicyKind::kCategorical, PolicyKind::kGaussian};

bool discrete_kind(PolicyKind k) {
  return k == PolicyKind::kQGreedy || k == PolicyKind::kCategorical;
}

// The network output size a kind needs for an action space.
int output_size_for(PolicyKind k, const Space& act) {
  return discrete_kind(k) ? act.n() : act.dim();
}

Eigen::Index argmax(const Vec& v) {
  Eigen::Index i;
  v.maxCoeff(&i);
  return i;
}

// policy.json's "sha256": {file name: SHA-256 hex} of model.safetensors and of every extra file
// that extra["files"] lists (TD3's critic.safetensors).
nlohmann::json policy_file_digests(const fs::path& dir, const nlohmann::json& extra) {
  nlohmann::json d = {{"model.safetensors", sha256_file(dir / "model.safetensors")}};
  if (extra.is_object() && extra.contains("files") && extra["files"].is_object())
    for (const auto& [name, what] : extra["files"].items()) d[name] = sha256_file(dir / name);
  return d;
}

// Checks every file policy.json's "sha256" names. A folder without it (written before digests
// were recorded) loads, unless it is shipped data (paths.h): those must have one.
void check_policy_digests(const fs::path& dir, const nlohmann::json& j, const std::string& js) {
  auto it = j.find("sha256");
  if (it == j.end()) {
    if (is_shipped_data(dir))
      throw IoError(fmt::format(
          "{}: no 'sha256' field: a shipped policy folder records the SHA-256 of its files "
          "(scripts/write-digests.sh writes them)",
          js));
    return;
  }
  if (!it->is_object() || !it->contains("model.safetensors"))
    throw IoError(fmt::format(
        "{}: 'sha256' must map file names to SHA-256 digests, model.safetensors among them "
        "(got {})",
        js, it->dump()));
  for (const auto& [name, digest] : it->items()) {
    if (!digest.is_string() || digest.get<std::string>().size() != 64 ||
        name.find('/') != std::string::npos || name.empty() || name[0] == '.')
      throw IoError(
          fmt::format("{}: sha256.{} must be 64 hex digits of a file in the folder", js, name));
    check_sha256(dir / name, digest.get<std::string>(), js);
  }
}
}  // namespace

const char* policy_kind_name(PolicyKind k) {
  switch (k) {
    case PolicyKind::kQGreedy:
      return "q_greedy";
    case PolicyKind::kDeterministic:
      return "deterministic";
    case PolicyKind::kCategorical:
      return "categorical";
    case PolicyKind::kGaussian:
      return "gaussian";
  }
  return "?";
}

Policy::Policy(PolicyKind kind, Mlp net, Space observation_space, Space action_space,
               std::string algo, std::string env_id)
    : kind_(kind),
      net_(std::move(net)),
      obs_space_(std::move(observation_space)),
      act_space_(std::move(action_space)),
      algo_(std::move(algo)),
      env_id_(std::move(env_id)) {
  if (discrete_kind(kind_) != act_space_.is_discrete())
    throw ConfigError(
        fmt::format("a {} policy needs a {} action space (got {})", policy_kind_name(kind_),
                    discrete_kind(kind_) ? "Discrete" : "Box", act_space_.describe()));
  if (net_.input_size() != obs_space_.flat_dim() ||
      net_.output_size() != output_size_for(kind_, act_space_))
    throw ShapeError(fmt::format(
        "{} policy network {} does not fit {} → {} (needs {} inputs and "
        "{} outputs)",
        policy_kind_name(kind_), net_.describe(), obs_space_.describe(), act_space_.describe(),
        obs_space_.flat_dim(), output_size_for(kind_, act_space_)));
  if (kind_ == PolicyKind::kGaussian) log_std = Vec::Zero(act_space_.dim());
}

const Vec& Policy::net_input(const Vec& obs) const {
  if (!obs_normalizer) return obs;
  norm_buf_ = (obs - obs_normalizer->first).cwiseQuotient(obs_normalizer->second);
  return norm_buf_;
}

Action Policy::act(const Vec& obs) const {
  const Vec& y = net_.forward(net_input(obs));
  switch (kind_) {
    case PolicyKind::kQGreedy:
    case PolicyKind::kCategorical:
      return Action::discrete(static_cast<int>(argmax(y)));
    case PolicyKind::kDeterministic:
      return Action::box(
          act_space_.low() +
          ((y.array() + 1.0f) * 0.5f * (act_space_.high() - act_space_.low()).array()).matrix());
    case PolicyKind::kGaussian:
      return Action::box(y);
  }
  return Action();
}

Action Policy::sample(const Vec& obs, Rng& rng) const {
  if (kind_ == PolicyKind::kCategorical) {
    const Vec& logits = net_.forward(net_input(obs));
    const float m = logits.maxCoeff();
    double total = 0;
    for (Eigen::Index i = 0; i < logits.size(); ++i) total += std::exp(double(logits[i] - m));
    double u = rng.uniform() * total;
    for (Eigen::Index i = 0; i < logits.size(); ++i) {
      u -= std::exp(double(logits[i] - m));
      if (u < 0) return Action::discrete(static_cast<int>(i));
    }
    return Action::discrete(static_cast<int>(logits.size() - 1));
  }
  if (kind_ == PolicyKind::kGaussian) {
    Vec a = net_.forward(net_input(obs));
    for (Eigen::Index i = 0; i < a.size(); ++i)
      a[i] += static_cast<float>(std::exp(double(log_std[i])) * rng.normal());
    return Action::box(std::move(a));
  }
  return act(obs);
}

// ---- tensors and shapes ----

nlohmann::json mlp_shape_json(const Mlp& net) {
  const MlpConfig& c = net.config();
  return {{"sizes", c.sizes},
          {"hidden", std::string(activation_name(c.hidden))},
          {"output", std::string(activation_name(c.output))},
          {"output_scale", c.output_scale},
          {"torch", net.torch_module()}};
}

MlpConfig mlp_shape_from_json(const nlohmann::json& j, const std::string& source,
                              const std::string& what) {
  if (!j.is_object()) throw IoError(fmt::format("{}: '{}' must be an object", source, what));
  MlpConfig c;
  auto it = j.find("sizes");
  if (it == j.end() || !it->is_array() || it->size() < 2)
    throw IoError(
        fmt::format("{}: {}.sizes must be a list of at least two layer widths", source, what));
  for (const auto& s : *it) {
    if (!s.is_number_integer() || s.get<int64_t>() < 1 || s.get<int64_t>() > (1 << 24))
      throw IoError(fmt::format("{}: {}.sizes must hold positive integers (got {})", source, what,
                                it->dump()));
    c.sizes.push_back(s.get<int>());
  }
  for (const char* key : {"hidden", "output"}) {
    auto a = j.find(key);
    if (a == j.end() || !a->is_string())
      throw IoError(fmt::format("{}: {}.{} must be an activation name (tanh, relu, identity)",
                                source, what, key));
    const auto act = parse_activation(a->get<std::string>());
    if (!act)
      throw IoError(fmt::format("{}: {}.{} is '{}'; expected tanh, relu or identity", source, what,
                                key, a->get<std::string>()));
    (std::string(key) == "hidden" ? c.hidden : c.output) = *act;
  }
  if (auto s = j.find("output_scale"); s != j.end()) {
    if (!s->is_number() || !std::isfinite(s->get<double>()) || s->get<double>() == 0)
      throw IoError(fmt::format("{}: {}.output_scale must be a finite non-zero number (got {})",
                                source, what, s->dump()));
    c.output_scale = s->get<float>();
  }
  return c;
}

// ---- the folder ----

void Policy::save(const fs::path& dir) const { save(dir, "", TensorMap()); }

void Policy::save(const fs::path& dir, const std::string& extra_file,
                  const TensorMap& extra_tensors) const {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(fmt::format("{}: cannot create folder ({})", dir.string(), ec.message()));
  TensorMap t;
  TensorMetadata meta{{"format", "pt"}};
  mlp_to_tensors(net_, t, meta);
  if (kind_ == PolicyKind::kGaussian) t["log_std"] = Tensor::from_vec(log_std);
  if (obs_normalizer) {
    t["obs_mean"] = Tensor::from_vec(obs_normalizer->first);
    t["obs_std"] = Tensor::from_vec(obs_normalizer->second);
  }
  nlohmann::json ex = extra;
  if (!extra_file.empty()) {
    save_tensor_file(dir / extra_file, extra_tensors, {{"format", "pt"}});
    ex["files"][extra_file] = "extra tensors (see the algorithm's docs)";
  }
  save_tensor_file(dir / "model.safetensors", t, meta);
  const nlohmann::json j = {{"format", kFormat},
                            {"sha256", policy_file_digests(dir, ex)},
                            {"version", kVersion},
                            {"kind", policy_kind_name(kind_)},
                            {"algo", algo_},
                            {"env_id", env_id_},
                            {"observation_space", obs_space_.to_json()},
                            {"action_space", act_space_.to_json()},
                            {"network", mlp_shape_json(net_)},
                            {"obs_normalizer", obs_normalizer.has_value()},
                            {"extra", ex}};
  write_file_atomic(dir / "policy.json", j.dump(2) + "\n");
}

namespace {
// policy.json's fields by name: IoError naming the file and the field when one is missing or
// not of the expected type.
struct PolicyJsonFields {
  const nlohmann::json& j;
  const std::string& js;

  const nlohmann::json& field(const char* key) const {
    auto it = j.find(key);
    if (it == j.end()) throw IoError(fmt::format("{}: field '{}' is missing", js, key));
    return *it;
  }
  std::string text(const char* key) const {
    const nlohmann::json& v = field(key);
    if (!v.is_string())
      throw IoError(fmt::format("{}: field '{}' must be a string (got {})", js, key, v.dump()));
    return v.get<std::string>();
  }
  Space space(const char* key) const {
    try {
      return Space::from_json(field(key));
    } catch (const Error& e) {
      throw IoError(fmt::format("{}: {}: {}", js, key, e.what()));
    }
  }
};

// What policy.json says the policy is, each part checked against the others.
struct PolicyFileHeader {
  PolicyKind kind;
  std::string kind_name, algo, env_id;
  Space obs_space, act_space;
  MlpConfig network;
  bool obs_normalizer;
};

PolicyKind policy_kind_from_name(const std::string& kind_name, const std::string& js) {
  for (PolicyKind k : kKinds)
    if (kind_name == policy_kind_name(k)) return k;
  throw IoError(
      fmt::format("{}: kind '{}' is unknown; expected q_greedy, deterministic, "
                  "categorical or gaussian",
                  js, kind_name));
}

PolicyFileHeader read_policy_header(const PolicyJsonFields& f) {
  const std::string& js = f.js;
  if (f.text("format") != kFormat)
    throw IoError(fmt::format("{}: format is '{}', expected '{}'", js, f.text("format"), kFormat));
  const nlohmann::json& version = f.field("version");
  if (!version.is_number_integer() || version.get<int>() != kVersion)
    throw IoError(fmt::format("{}: version {} is not supported (this build reads version {})", js,
                              version.dump(), kVersion));
  const std::string kind_name = f.text("kind");
  const PolicyKind kind = policy_kind_from_name(kind_name, js);
  std::string algo = f.text("algo"), env_id = f.text("env_id");
  Space obs_space = f.space("observation_space"), act_space = f.space("action_space");
  if (discrete_kind(kind) != act_space.is_discrete())
    throw IoError(fmt::format("{}: a {} policy needs a {} action space, action_space is {}", js,
                              kind_name, discrete_kind(kind) ? "Discrete" : "Box",
                              act_space.describe()));
  MlpConfig mc = mlp_shape_from_json(f.field("network"), js);
  if (mc.sizes.front() != obs_space.flat_dim())
    throw IoError(
        fmt::format("{}: network.sizes starts with {} inputs, observation_space {} has "
                    "{} values",
                    js, mc.sizes.front(), obs_space.describe(), obs_space.flat_dim()));
  if (mc.sizes.back() != output_size_for(kind, act_space))
    throw IoError(fmt::format("{}: network.sizes ends with {} outputs, a {} policy for {} needs {}",
                              js, mc.sizes.back(), kind_name, act_space.describe(),
                              output_size_for(kind, act_space)));
  const nlohmann::json& norm = f.field("obs_normalizer");
  if (!norm.is_boolean())
    throw IoError(
        fmt::format("{}: obs_normalizer must be true or false (got {})", js, norm.dump()));
  return PolicyFileHeader{kind,      kind_name, std::move(algo), std::move(env_id),
                          obs_space, act_space, std::move(mc),   norm.get<bool>()};
}

// model.safetensors: the network, log_std (Gaussian) and the observation normaliser, and no
// tensor besides them.
Policy load_policy_weights(const fs::path& dir, const PolicyFileHeader& h) {
  const fs::path mf = dir / "model.safetensors";
  const std::string ms = mf.string();
  if (!fs::exists(mf)) throw IoError(fmt::format("{}: not found (the policy's weights)", ms));
  const TensorMap tensors = load_tensor_file(mf).first;
  Mlp net{h.network};
  mlp_from_tensors(net, tensors, "", ms);
  Policy p(h.kind, std::move(net), h.obs_space, h.act_space, h.algo, h.env_id);
  auto vec = [&](const char* name, int n) {
    auto it = tensors.find(name);
    if (it == tensors.end()) throw IoError(fmt::format("{}: tensor '{}' is missing", ms, name));
    it->second.expect(DType::kF32, {n}, fmt::format("{}: {}", ms, name));
    Vec v = it->second.to_vec();
    if (!v.allFinite()) throw IoError(fmt::format("{}: {} holds a non-finite value", ms, name));
    return v;
  };
  std::set<std::string> known;
  for (int l = 0; l < p.net().num_layers(); ++l) {
    known.insert(fmt::format("{}.weight", 2 * l));
    known.insert(fmt::format("{}.bias", 2 * l));
  }
  if (h.kind == PolicyKind::kGaussian) {
    p.log_std = vec("log_std", h.act_space.dim());
    known.insert("log_std");
  }
  if (h.obs_normalizer) {
    Vec mean = vec("obs_mean", h.obs_space.flat_dim());
    Vec std = vec("obs_std", h.obs_space.flat_dim());
    if ((std.array() <= 0).any())
      throw IoError(fmt::format("{}: obs_std must be > 0 everywhere", ms));
    p.obs_normalizer = std::make_pair(std::move(mean), std::move(std));
    known.insert({"obs_mean", "obs_std"});
  }
  for (const auto& [name, t] : tensors)
    if (!known.count(name))
      throw IoError(fmt::format("{}: unexpected tensor '{}' for a {} policy with network {}", ms,
                                name, h.kind_name, p.net().describe()));
  return p;
}
}  // namespace

Policy Policy::load(const fs::path& dir) {
  const fs::path jf = dir / "policy.json";
  const std::string js = jf.string();
  if (!fs::is_directory(dir))
    throw IoError(
        fmt::format("{}: not a folder (a policy folder holds policy.json and "
                    "model.safetensors)",
                    dir.string()));
  const nlohmann::json j = read_json_file(jf, fmt::format("is {} a policy folder?", dir.string()));
  if (!j.is_object()) throw IoError(fmt::format("{}: must hold a JSON object", js));
  Policy p = load_policy_weights(dir, read_policy_header(PolicyJsonFields{j, js}));
  if (auto e = j.find("extra"); e != j.end()) {
    if (!e->is_object()) throw IoError(fmt::format("{}: extra must be an object", js));
    p.extra = *e;
  }
  // Last: a damaged file that does not parse gets the more precise message above; one that
  // parses but is not what was written (a flipped bit in the weights) is caught here.
  check_policy_digests(dir, j, js);
  return p;
}

void write_policy_digests(const fs::path& dir) {
  const fs::path jf = dir / "policy.json";
  nlohmann::json j = read_json_file(jf, fmt::format("is {} a policy folder?", dir.string()));
  if (!j.is_object() || j.value("format", "") != kFormat)
    throw IoError(fmt::format("{}: not a gairl policy (format '{}')", jf.string(), kFormat));
  j["sha256"] = policy_file_digests(dir, j.value("extra", nlohmann::json::object()));
  write_file_atomic(jf, j.dump(2) + "\n");
}

}  // namespace gairl
