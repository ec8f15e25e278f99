// libFuzzer target: the TOML settings loader (core/settings.h, config_file.cc). The input is a
// TOML document; its comment lines "#set KEY=VALUE" are applied as `--set` overrides. Every
// top-level table and the top level itself are bound onto a settings struct with one field of
// each supported type. Only gairl::Error may escape (the CLI's messages); a struct that loaded
// must write to TOML and JSON and read back to the same values.
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "gairl/core/error.h"
#include "gairl/core/settings.h"

namespace {

struct FuzzNetSettings {
  std::vector<int> hidden = {100, 100};
  double lr = 1e-3;
  int batch_size = 64;
  std::string activation = "tanh";
  template <class V>
  void visit(V& v) {
    v("hidden", hidden);
    v("lr", lr);
    v("batch_size", batch_size);
    v("activation", activation);
  }
  void validate(const gairl::SettingsContext& c) const {
    c.require(batch_size > 0, "batch_size", "> 0", batch_size);
    c.require(lr > 0, "lr", "> 0", lr);
  }
};

struct FuzzRunSettings {
  std::string env = "CartPole-v1";
  int64_t seed = 0;
  int demo_episodes = 10;
  double alpha = 1.0;
  float alpha1 = 0.05f;
  bool resume = false;
  std::vector<double> weights = {0.5};
  std::vector<std::string> tags;
  FuzzNetSettings hrn;
  FuzzNetSettings gail;
  template <class V>
  void visit(V& v) {
    v("env", env);
    v("seed", seed);
    v("demo_episodes", demo_episodes);
    v("alpha", alpha);
    v("alpha1", alpha1);
    v("resume", resume);
    v("weights", weights);
    v("tags", tags);
    v("hrn", hrn);
    v("gail", gail);
  }
};

template <class T>
void fuzz_round_trips(const T& s) {
  const nlohmann::json j = gairl::settings_to_json(s);
  const std::string toml = gairl::settings_to_toml(s, "t");
  const T from_toml = gairl::ConfigFile::parse(toml, "written.toml").template section<T>("t");
  gairl::fuzz::check(gairl::settings_to_json(from_toml) == j,
                     "settings_to_toml does not read back to the same values");
  const T from_json =
      gairl::settings_from_json<T>(j, gairl::SettingsContext{"written.json", "", nullptr});
  gairl::fuzz::check(gairl::settings_to_json(from_json) == j,
                     "settings_to_json does not read back to the same values");
}

template <class T>
void fuzz_bind(const gairl::ConfigFile& doc, std::string_view section) {
  try {
    fuzz_round_trips(doc.section<T>(section));
  } catch (const gairl::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text = gairl::fuzz::as_text(data, size);
  gairl::ConfigFile doc;
  try {
    doc = gairl::ConfigFile::parse(text, "fuzz.toml");
  } catch (const gairl::Error&) {
    return 0;
  }
  for (size_t pos = 0; pos < text.size();) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    if (line.substr(0, 5) == "#set ") {
      try {
        doc.set(line.substr(5));
      } catch (const gairl::Error&) {
      }
    }
    pos = end + 1;
  }
  try {
    doc.check_top_level(gairl::settings_keys<FuzzRunSettings>());
  } catch (const gairl::Error&) {
  }
  fuzz_bind<FuzzRunSettings>(doc, "");
  for (const auto& [key, node] : doc.table())
    if (node.is_table()) fuzz_bind<FuzzNetSettings>(doc, key.str());
  (void)doc.has("hrn.hidden");
  return 0;
}
