// Discriminator folders: discriminator.json (spaces, settings, network shape, normaliser count)
// and discriminator.safetensors (nn.Sequential tensors, obs_mean, obs_var).
#include <fmt/format.h>

#include <fstream>
#include <sstream>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/core/settings.h"
#include "gairl/imitation/discriminator.h"
#include "gairl/nn/safetensors.h"
#include "gairl/rl/agent_state.h"
#include "gairl/rl/policy.h"
#include "gairl/rl/tensor_file.h"

namespace gairl {
namespace fs = std::filesystem;
namespace {
constexpr const char* kFormat = "gairl-discriminator";
constexpr int kVersion = 1;
}  // namespace

void Discriminator::save(const fs::path& dir) const {
  if (net_.num_layers() == 0)
    throw InvalidState("discriminator: nothing to save (not initialised)");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(fmt::format("{}: cannot create folder ({})", dir.string(), ec.message()));
  TensorMap t;
  TensorMetadata meta{{"format", "pt"}};
  mlp_to_tensors(net_, t, meta);
  t["obs_mean"] = Tensor::from_vec(VecD(obs_rms_.mean64()));
  t["obs_var"] = Tensor::from_vec(VecD(obs_rms_.var()));
  save_tensor_file(dir / "discriminator.safetensors", t, meta);
  const nlohmann::json j = {
      {"format", kFormat},
      {"version", kVersion},
      {"label_convention", "sigmoid(D) = P(expert); c_gail = -log(sigmoid(-D) + 1e-8)"},
      {"observation_space", obs_space_.to_json()},
      {"action_space", act_space_.to_json()},
      {"settings", settings_to_json(config_)},
      {"network", mlp_shape_json(net_)},
      {"obs_count", obs_rms_.count()}};
  write_file_atomic(dir / "discriminator.json", j.dump(2) + "\n");
}

Discriminator Discriminator::load(const fs::path& dir) {
  const fs::path jf = dir / "discriminator.json";
  const std::string js = jf.string();
  const nlohmann::json j =
      read_json_file(jf, fmt::format("is {} a discriminator folder?", dir.string()));
  auto field = [&](const char* key) -> const nlohmann::json& {
    if (!j.is_object() || !j.contains(key))
      throw IoError(fmt::format("{}: field '{}' is missing", js, key));
    return j.at(key);
  };
  if (field("format") != kFormat)
    throw IoError(
        fmt::format("{}: format is {}, expected \"{}\"", js, field("format").dump(), kFormat));
  if (field("version") != kVersion)
    throw IoError(fmt::format("{}: version {} is not supported (this build reads {})", js,
                              field("version").dump(), kVersion));
  Discriminator d;
  try {
    d.obs_space_ = Space::from_json(field("observation_space"));
    d.act_space_ = Space::from_json(field("action_space"));
    d.config_ =
        settings_from_json<DiscriminatorConfig>(field("settings"), SettingsContext{js, "settings"});
  } catch (const IoError&) {
    throw;
  } catch (const Error& e) {
    throw IoError(fmt::format("{}: {}", js, e.what()));
  }
  const MlpConfig mc = mlp_shape_from_json(field("network"), js);
  const int in_dim = d.obs_space_.flat_dim() + d.act_space_.flat_dim();
  if (mc.sizes.front() != in_dim || mc.sizes.back() != 1)
    throw IoError(
        fmt::format("{}: network.sizes must start with {} inputs (observation and "
                    "action) and end with 1 output",
                    js, in_dim));
  const nlohmann::json& count = field("obs_count");
  if (!count.is_number() || count.get<double>() < 0)
    throw IoError(fmt::format("{}: obs_count must be a number >= 0 (got {})", js, count.dump()));

  const fs::path mf = dir / "discriminator.safetensors";
  const std::string ms = mf.string();
  if (!fs::exists(mf))
    throw IoError(fmt::format("{}: not found (the discriminator's weights)", ms));
  const TensorMap t = load_tensor_file(mf).first;
  d.net_ = Mlp(mc);
  mlp_from_tensors(d.net_, t, "", ms);
  const int od = d.obs_space_.flat_dim();
  auto vec = [&](const char* name) {
    auto it = t.find(name);
    if (it == t.end()) throw IoError(fmt::format("{}: tensor '{}' is missing", ms, name));
    it->second.expect(DType::kF64, {od}, fmt::format("{}: {}", ms, name));
    const std::vector<double> v = it->second.to_f64();
    return Eigen::Map<const VecD>(v.data(), od).eval();
  };
  const VecD mean = vec("obs_mean"), var = vec("obs_var");
  if (!mean.allFinite() || !var.allFinite() || (var.array() < 0).any())
    throw IoError(fmt::format("{}: obs_mean/obs_var hold non-finite or negative values", ms));
  d.obs_rms_ = RunningMeanStd(od);
  d.obs_rms_.set_moments(mean, var, count.get<double>());
  AdamConfig ac;
  ac.lr = static_cast<float>(d.config_.lr);
  d.adam_ = Adam(d.net_.num_params(), ac);
  return d;
}

void Discriminator::save_state(TensorMap& t, const std::string& prefix) const {
  save_net(t, prefix + "net", net_);
  adam_.save_state(t, prefix + "adam/");
  save_rms(t, prefix + "obs_rms", obs_rms_);
}

void Discriminator::load_state(const TensorMap& t, const std::string& prefix,
                               const std::string& source) {
  load_net(t, prefix + "net", net_, source);
  adam_.load_state(t, prefix + "adam/", source);
  load_rms(t, prefix + "obs_rms", obs_rms_, source);
}

}  // namespace gairl
