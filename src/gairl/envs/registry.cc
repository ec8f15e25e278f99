// The id table.
#include "gairl/envs/registry.h"

#include <fmt/format.h>
#include <functional>
#include <utility>

#include "gairl/core/error.h"
#include "gairl/envs/custom_envs.h"
#include "gairl/envs/factories.h"

namespace gairl {
namespace {
using Factory = std::function<std::unique_ptr<Env>(const nlohmann::json&)>;

const std::vector<std::pair<std::string, Factory>>& table() {
  static const std::vector<std::pair<std::string, Factory>> t = {
      {"CartPole-v1", make_cartpole},
      {"MountainCar-v0", make_mountain_car},
      {"LunarLander-v2", [](const nlohmann::json& o) { return make_lunar_lander(false, o); }},
      {"LunarLanderContinuous-v2",
       [](const nlohmann::json& o) { return make_lunar_lander(true, o); }},
      {"InvertedDoublePendulum-v4", make_inverted_double_pendulum},
      {"Hopper-v4", make_hopper},
      {"HalfCheetah-v4", make_half_cheetah},
  };
  return t;
}
}  // namespace

std::vector<std::string> env_ids() {
  std::vector<std::string> ids;
  for (const auto& [id, f] : table()) ids.push_back(id);
  return ids;
}

std::unique_ptr<Env> make_env(const std::string& id, const nlohmann::json& options) {
  if (!options.is_null() && !options.is_object())
    throw ConfigError(fmt::format("{}: options must be a table/object (got {})", id, options.dump()));
  for (const auto& [known, factory] : table())
    if (known == id) return factory(options.is_null() ? nlohmann::json::object() : options);
  if (std::unique_ptr<Env> custom = make_custom_env(id)) {
    if (!options.is_null() && !options.empty())
      throw ConfigError(fmt::format("{}: a custom environment takes no options (got {})", id,
                                    options.dump()));
    return custom;
  }
  throw ConfigError(fmt::format("unknown environment id '{}'; known ids: {}", id,
                                fmt::join(env_ids(), ", ")));
}

}  // namespace gairl
