// The run-time table of custom environments (custom_envs.h).
#include "gairl/envs/custom_envs.h"

#include <fmt/format.h>

#include <map>
#include <mutex>
#include <utility>

#include "gairl/core/error.h"

namespace gairl {

namespace {

struct CustomEnvEntry {
  TaskProfile profile;
  CustomEnvFactory make;
};

// Entries are shared: a factory runs outside the lock (it may wait for Python's GIL), so an
// entry removed meanwhile lives on until that call returns.
struct CustomEnvTable {
  std::mutex mutex;
  std::map<std::string, std::shared_ptr<const CustomEnvEntry>> entries;
};

CustomEnvTable& custom_env_table() {
  static CustomEnvTable table;
  return table;
}

std::shared_ptr<const CustomEnvEntry> find_custom_entry(const std::string& id) {
  CustomEnvTable& t = custom_env_table();
  std::lock_guard<std::mutex> lock(t.mutex);
  auto it = t.entries.find(id);
  return it == t.entries.end() ? nullptr : it->second;
}

void check_custom_env_id(const std::string& id) {
  bool ok = !id.empty() && id.size() <= 64;
  for (char ch : id)
    ok = ok && ((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
                ch == '.' || ch == '_' || ch == '-');
  if (!ok)
    throw ConfigError(fmt::format("custom environment id '{}': expected 1 to 64 letters, digits, "
                                  "'.', '_' or '-' (it names run folders)",
                                  id));
  for (const TaskProfile& p : task_profiles())
    if (p.id == id)
      throw ConfigError(fmt::format("custom environment id '{}' is a built-in task's; pick "
                                    "another id",
                                    id));
}

}  // namespace

CustomEnvRegistration::CustomEnvRegistration(TaskProfile profile, CustomEnvFactory make)
    : id_(profile.id) {
  check_custom_env_id(id_);
  if (!make) throw ConfigError(fmt::format("custom environment '{}': no factory", id_));
  auto entry = std::make_shared<const CustomEnvEntry>(CustomEnvEntry{std::move(profile), std::move(make)});
  CustomEnvTable& t = custom_env_table();
  std::lock_guard<std::mutex> lock(t.mutex);
  if (!t.entries.emplace(id_, std::move(entry)).second)
    throw ConfigError(fmt::format("custom environment id '{}' is registered already (by a run "
                                  "still in progress?)",
                                  id_));
}

CustomEnvRegistration::~CustomEnvRegistration() {
  std::shared_ptr<const CustomEnvEntry> removed;  // released after the lock
  CustomEnvTable& t = custom_env_table();
  std::lock_guard<std::mutex> lock(t.mutex);
  auto it = t.entries.find(id_);
  if (it == t.entries.end()) return;
  removed = std::move(it->second);
  t.entries.erase(it);
}

std::unique_ptr<Env> make_custom_env(const std::string& id) {
  const auto entry = find_custom_entry(id);
  if (!entry) return nullptr;
  return entry->make();
}

const TaskProfile* find_custom_task_profile(const std::string& id) {
  const auto entry = find_custom_entry(id);
  return entry ? &entry->profile : nullptr;
}

}  // namespace gairl
