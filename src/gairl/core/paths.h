// Locating the program's data files (MJCF models, the web page, shipped demonstrations) without
// absolute paths in the repository: $GAIRL_DATA_DIR, then the roots added with add_data_root
// (the installed Python package's share/), then share/gairl beside the installed executable,
// then the source tree the build came from.
#pragma once

#include <filesystem>
#include <string>

namespace gairl {

// `rel` is relative to the data root, e.g. "mujoco/hopper.xml", "web/index.html",
// "demos/CartPole-v1/optimal". Throws IoError listing every place searched if none has it.
std::filesystem::path find_data(const std::string& rel);

// Whether `p` lies inside the shipped data (the data/ folder of a place find_data searches:
// $GAIRL_DATA_DIR/data, an added root's data/, share/gairl/data beside the executable, the
// source tree's data/, the install prefix's): shipped policy and dataset folders must record
// their files' SHA-256.
bool is_shipped_data(const std::filesystem::path& p);

// Adds a data root searched after $GAIRL_DATA_DIR, laid out as share/gairl/ (web/, mujoco/, ...):
// the Python package registers its own share/ folder, so that a pip-installed gairl finds the
// files shipped inside it. Safe to call from any thread; adding a root twice adds it once.
void add_data_root(const std::filesystem::path& root);

// The directory that holds the running executable (empty if unknown).
std::filesystem::path executable_dir();

}  // namespace gairl
