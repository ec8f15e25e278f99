// Built-in CartPole demonstrations and reading dataset folders.
#include "gairl/pipeline/demos.h"

#include <fmt/format.h>

#include <filesystem>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/core/paths.h"
#include "gairl/core/rng.h"
#include "gairl/envs/registry.h"
#include "gairl/imitation/controller_demos.h"

namespace gairl {

namespace fs = std::filesystem;

namespace {
constexpr double kSuboptimalRandomShare = 0.4;  // share of random actions of the weak variant
}

Dataset builtin_demos(const std::string& env_id, const std::string& quality, int episodes,
                      uint64_t seed) {
  if (env_id != "CartPole-v1")
    throw ConfigError(
        fmt::format("built-in demonstrations exist only for CartPole-v1, not {}", env_id));
  if (episodes <= 0) episodes = 10;
  if (quality == "optimal") return cartpole_controller_demos(episodes, seed);
  if (quality != "suboptimal")
    throw ConfigError(fmt::format("demo_quality must be optimal or suboptimal (got {})", quality));
  auto env = make_env(env_id);
  Dataset d;
  d.info = dataset_info_for(*env);
  d.info.dataset_id = "gairl/CartPole-v1/controller-suboptimal-v0";
  d.info.algorithm_name = "linear state feedback with 40% random actions (hand-written)";
  Rng rng(seed ^ 0x5bd1e995ULL);
  record_discrete_episodes(
      *env, episodes, seed,
      [&rng](const Vec& obs) {
        int a = cartpole_controller_action(obs);
        if (rng.bernoulli(kSuboptimalRandomShare)) a = rng.integer(2);
        return a;
      },
      d);
  return d;
}

Dataset read_demos(const std::string& path, const Env& env, int episodes) {
  fs::path dir = path;
  if (!fs::exists(dir) && dir.is_relative()) {
    try {
      dir = find_data(path);
    } catch (const IoError&) {
    }
  }
  Dataset d = read_dataset(dir, env);
  if (episodes > 0 && static_cast<int>(d.episodes.size()) > episodes) d.episodes.resize(episodes);
  return d;
}

}  // namespace gairl
