// Environments registered at run time beside the built-in table (registry.cc): an id, its row
// of per-task facts (task_profile.h) and a factory that makes a fresh environment per call. The
// Python module registers a Python Gymnasium environment so (python/bindings_custom_env.cc), so
// that make_env(id), task_profile(id) and with them every trainer and the whole pipeline work on
// it. A registration lasts as long as its CustomEnvRegistration object.
//
// This file links no environment (only the factories it is handed make one), so the fuzz targets
// that compile task_profile.cc can compile it too.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "gairl/envs/env.h"
#include "gairl/envs/task_profile.h"

namespace gairl {

// Makes a fresh environment on every call; may be called from any thread, at the same time.
using CustomEnvFactory = std::function<std::unique_ptr<Env>()>;

class CustomEnvRegistration {
 public:
  // Registers `profile.id`. ConfigError naming the id when it is a built-in id, already
  // registered, or not made of letters, digits, '.', '_' and '-' (1 to 64 of them; the id names
  // run folders).
  CustomEnvRegistration(TaskProfile profile, CustomEnvFactory make);
  ~CustomEnvRegistration();  // removes the id again
  CustomEnvRegistration(const CustomEnvRegistration&) = delete;
  CustomEnvRegistration& operator=(const CustomEnvRegistration&) = delete;

  const std::string& id() const { return id_; }

 private:
  std::string id_;
};

// A fresh environment of a registered id; nullptr for an id not registered.
std::unique_ptr<Env> make_custom_env(const std::string& id);

// The row of a registered id, or nullptr; valid while the id stays registered.
const TaskProfile* find_custom_task_profile(const std::string& id);

}  // namespace gairl
