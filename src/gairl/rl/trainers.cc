// The trainer table; DQN and TD3 are entered on first use.
#include "gairl/rl/trainers.h"

#include <fmt/format.h>

#include <map>

#include "gairl/core/error.h"
#include "gairl/rl/off_policy_train.h"

namespace gairl {
namespace {
std::map<std::string, TrainerInfo>& table() {
  static std::map<std::string, TrainerInfo> t = {
      {"dqn", {"dqn", "DQN (discrete actions) on the true reward", train_dqn}},
      {"td3", {"td3", "TD3 (continuous actions) on the true reward", train_td3}},
  };
  return t;
}
}  // namespace

void register_trainer(const std::string& algo, const std::string& description, TrainerFn fn) {
  table()[algo] = TrainerInfo{algo, description, std::move(fn)};
}

const TrainerInfo* find_trainer(const std::string& algo) {
  auto it = table().find(algo);
  return it == table().end() ? nullptr : &it->second;
}

std::vector<TrainerInfo> trainers() {
  std::vector<TrainerInfo> out;
  for (const auto& [name, info] : table()) out.push_back(info);
  return out;
}

TrainResult run_training(const TrainRequest& req) {
  const TrainerInfo* t = find_trainer(req.algo);
  if (!t) {
    std::string known;
    for (const auto& [name, info] : table()) known += (known.empty() ? "" : ", ") + name;
    throw ConfigError(fmt::format("unknown algorithm '{}' (--algo); known: {}", req.algo, known));
  }
  return t->run(req);
}

}  // namespace gairl
