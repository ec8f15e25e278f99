// Data-file lookup; see paths.h for the search order.
#include "gairl/core/paths.h"

#include <algorithm>
#include <cstdlib>
#include <fmt/format.h>
#include <mutex>
#include <vector>

#include "gairl/core/error.h"

namespace gairl {
namespace fs = std::filesystem;

fs::path executable_dir() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : p.parent_path();
}

namespace {
std::mutex& added_data_roots_mutex() {
  static std::mutex mu;
  return mu;
}
std::vector<fs::path>& added_data_roots() {
  static std::vector<fs::path> roots;
  return roots;
}
// $GAIRL_DATA_DIR, then the added roots, then share/gairl beside the executable.
std::vector<fs::path> leading_data_roots() {
  std::vector<fs::path> roots;
  if (const char* env = std::getenv("GAIRL_DATA_DIR"); env && *env) roots.emplace_back(env);
  {
    std::lock_guard<std::mutex> lock(added_data_roots_mutex());
    roots.insert(roots.end(), added_data_roots().begin(), added_data_roots().end());
  }
  if (fs::path exe = executable_dir(); !exe.empty())
    roots.push_back(exe.parent_path() / "share/gairl");
  return roots;
}

// Where each data kind lives in the source tree (the installed layout is share/gairl/<kind>/).
fs::path source_location(const std::string& rel) {
  const fs::path src(GAIRL_SOURCE_DIR);
  const std::string kind = rel.substr(0, rel.find('/'));
  const std::string rest = rel.find('/') == std::string::npos ? "" : rel.substr(rel.find('/') + 1);
  if (kind == "mujoco") return src / "src/gairl/envs/mujoco/assets" / rest;
  if (kind == "web") return src / "web" / rest;
  if (kind == "demos") return src / "data/demos" / rest;
  if (kind == "configs") return src / "configs" / rest;
  if (kind == "data") return src / rel;  // "data/demos/…", "data/demonstrators/…"
  return src / "data" / rel;
}
}  // namespace

void add_data_root(const fs::path& root) {
  std::lock_guard<std::mutex> lock(added_data_roots_mutex());
  auto& roots = added_data_roots();
  if (std::find(roots.begin(), roots.end(), root) == roots.end()) roots.push_back(root);
}

fs::path find_data(const std::string& rel) {
  std::vector<fs::path> candidates;
  for (const fs::path& root : leading_data_roots()) candidates.push_back(root / rel);
  candidates.push_back(source_location(rel));
  candidates.push_back(fs::path(GAIRL_INSTALL_DATADIR) / rel);
  std::error_code ec;
  for (const auto& c : candidates)
    if (fs::exists(c, ec)) return c;
  std::string tried;
  for (const auto& c : candidates) tried += "\n  " + c.string();
  throw IoError(fmt::format("data file '{}' not found; looked in:{}\n(set GAIRL_DATA_DIR to override)",
                            rel, tried));
}

bool is_shipped_data(const fs::path& p) {
  std::vector<fs::path> roots = leading_data_roots();
  roots.push_back(GAIRL_SOURCE_DIR);
  roots.push_back(GAIRL_INSTALL_DATADIR);
  std::error_code ec;
  const fs::path abs = fs::weakly_canonical(p, ec);
  if (ec) return false;
  for (const fs::path& r : roots) {
    const fs::path data = fs::weakly_canonical(r / "data", ec);
    if (ec) continue;
    // `abs` is inside `data` when the relative path does not climb out of it.
    const fs::path rel = abs.lexically_relative(data);
    if (!rel.empty() && *rel.begin() != "..") return true;
  }
  return false;
}

}  // namespace gairl
