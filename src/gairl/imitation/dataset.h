// Demonstration datasets in the Farama Minari layout (a folder with data/main_data.hdf5 and
// data/metadata.json): the in-memory Episode/Dataset, a writer, a validating reader, and the
// helpers training and `gairl demos info` need.
//
// On disk (what Minari 0.5's HDF5 storage reads and writes):
//   DIR/data/main_data.hdf5  groups episode_0 … episode_{N-1}, each with
//     observations  (T+1) × obs_dim float32 (Discrete observation spaces: T+1 int64)
//     actions       T int64 for Discrete, T × act_dim float32 for Box
//     rewards       T float64
//     terminations, truncations  T bool, stored as h5py stores numpy bool: an HDF5 enum over
//                   int8 {FALSE = 0, TRUE = 1}
//     attributes id (int64, = the episode's index) and total_steps (int64, = T)
//   DIR/data/metadata.json  dataset_id, total_episodes, total_steps, data_format ("hdf5"),
//     observation_space and action_space (Minari's space serialisation, a JSON string as Minari
//     writes it; an object is accepted on reading), env_spec (Gymnasium's EnvSpec JSON as a
//     string; an object is accepted), algorithm_name, author, author_email, code_permalink,
//     description, minari_version, dataset_size (MB), and `gairl` (our extras: return_mean,
//     return_std, episode_returns, sha256 {"main_data.hdf5": hex digest, checked on reading},
//     plus whatever the recorder adds, e.g. quality and policy).
//
// Reading accepts float32 or float64 for Box data and any integer type for Discrete data, any
// float type for rewards, and enum-of-int8 or (u)int8 for the flags; everything else, and every
// missing or misshapen piece, is an IoError that names the dataset folder, the episode and the
// field.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gairl/core/space.h"
#include "gairl/core/types.h"

namespace gairl {

class Env;

// The Minari version whose dataset layout we write (metadata "minari_version").
inline constexpr const char* kMinariVersion = "0.5.1";

// One recorded episode of T = steps() steps.
struct Episode {
  Mat observations;                   // obs_dim × (T+1); column t is the observation before step t
  Mat actions;                        // act_dim × T; Discrete: 1 × T holding the action index
  std::vector<double> rewards;        // T true rewards
  std::vector<uint8_t> terminations;  // T flags (0/1): the MDP ended after this step
  std::vector<uint8_t> truncations;   // T flags (0/1): the time limit ended it after this step

  int steps() const { return static_cast<int>(rewards.size()); }
  double total_return() const;  // sum of rewards
  bool operator==(const Episode& o) const;
};

// What metadata.json says about a dataset.
struct DatasetInfo {
  std::string dataset_id;       // Minari id, e.g. "gairl/CartPole-v1/optimal-v0"
  std::string env_id;           // env_spec.id, e.g. "CartPole-v1"
  int max_episode_steps = 0;    // env_spec.max_episode_steps; 0 = none
  double reward_threshold = 0;  // env_spec.reward_threshold; 0 = none
  Space observation_space = Space::discrete(1);
  Space action_space = Space::discrete(1);
  std::string algorithm_name;  // e.g. "DQN"
  std::string author;          // who made it
  std::string author_email;
  std::string code_permalink;  // e.g. the repository URL
  std::string description;     // how it was made, one paragraph
  // Our extras, stored under "gairl". The writer sets return_mean, return_std and
  // episode_returns from the data and keeps every other key (quality, policy, seed, …).
  nlohmann::json gairl = nlohmann::json::object();
  // Read back only (the writer computes them): totals and the file's minari_version.
  int total_episodes = 0;
  int64_t total_steps = 0;
  std::string minari_version;
};

struct Dataset {
  DatasetInfo info;
  std::vector<Episode> episodes;

  int64_t total_steps() const;
};

// Fills the env-derived fields of `info` (env_id, max_episode_steps, reward_threshold, spaces).
DatasetInfo dataset_info_for(const Env& env);

// Writes `d` to DIR (creating DIR/data); replaces an existing dataset there. Every episode must
// fit d.info's spaces (ShapeError naming episode and field otherwise). Files are written under
// temporary names and renamed, so a crash never leaves half a dataset that looks whole.
// Throws IoError when the files cannot be written.
void write_dataset(const std::filesystem::path& dir, const Dataset& d);

// Reads DIR and validates every episode against the dataset's own metadata: groups episode_0 …
// episode_{total_episodes-1}, shapes, dtypes, the id/total_steps attributes, totals, finite
// values, discrete actions inside the space. The first problem throws IoError, e.g.
// "demos/x: episode_3/actions has 2 columns, metadata.json's action_space expects 3".
Dataset read_dataset(const std::filesystem::path& dir);
// As above, and first checks the metadata against `env`: its id ("demos/x: recorded on
// CartPole-v1, not Hopper-v4") and spaces ("demos/x: observation has 11 values, Hopper-v4
// expects 17"); episode messages then name the env ("… Hopper-v4 expects 3").
Dataset read_dataset(const std::filesystem::path& dir, const Env& env);
// Only metadata.json (fast; for listings and config checks).
DatasetInfo read_dataset_info(const std::filesystem::path& dir);
// (Re)writes metadata.json's gairl.sha256, the SHA-256 of data/main_data.hdf5 as it is now, which
// write_dataset records and read_dataset checks (scripts/write-digests.sh, for shipped datasets).
void write_dataset_digest(const std::filesystem::path& dir);

// State–action pairs for imitation: observations of steps 0 … T-1 of every episode and the
// actions taken there, as columns (obs_dim × N and act_dim × N, N = total steps).
struct StateActionPairs {
  Mat observations;
  Mat actions;  // Discrete: 1 × N action indices
};
StateActionPairs state_action_pairs(const Dataset& d);

struct ReturnStats {
  double mean = 0;  // mean episode return
  double std = 0;   // population standard deviation (ddof = 0, as numpy.std)
  double min = 0, max = 0;
  int episodes = 0;
};
ReturnStats episode_returns(const Dataset& d);

// One screen for `gairl demos info`: id, env, spaces, episodes, steps, return statistics,
// episode lengths, terminations/truncations, algorithm, author, extras.
std::string describe(const Dataset& d, const std::filesystem::path& dir);

namespace detail {
// The folder as the user wrote it, without trailing separators ("demos/hopper"): how messages
// and `describe` name a dataset.
std::string dataset_folder_name(const std::filesystem::path& dir);
}  // namespace detail

}  // namespace gairl
