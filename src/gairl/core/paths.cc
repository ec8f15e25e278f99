// Data-file lookup; see paths.h for the search order.
#include "gairl/core/paths.h"

#include <cstdlib>
#include <fmt/format.h>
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

fs::path find_data(const std::string& rel) {
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("GAIRL_DATA_DIR"); env && *env) candidates.push_back(fs::path(env) / rel);
  if (fs::path exe = executable_dir(); !exe.empty())
    candidates.push_back(exe.parent_path() / "share/gairl" / rel);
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
  std::vector<fs::path> roots;
  if (const char* env = std::getenv("GAIRL_DATA_DIR"); env && *env) roots.push_back(env);
  if (fs::path exe = executable_dir(); !exe.empty())
    roots.push_back(exe.parent_path() / "share/gairl");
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
