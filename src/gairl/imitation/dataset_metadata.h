// metadata.json of a Minari dataset: conversion of DatasetInfo to and from Minari's JSON (spaces
// and env_spec as JSON strings, as Minari writes them). Internal to the dataset reader/writer.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "gairl/imitation/dataset.h"

namespace gairl::detail {

// The metadata object for `d` (totals and return statistics computed from the episodes);
// `size_mb` is the size of main_data.hdf5 in MB.
nlohmann::json metadata_json(const Dataset& d, double size_mb);

// Parses metadata.json text; `file` names it in messages. Throws IoError on text that is not
// JSON, a missing required key (dataset_id, total_episodes, total_steps, observation_space,
// action_space, env_spec) or a value of the wrong type.
DatasetInfo parse_metadata(const std::string& text, const std::string& file);

// Checks data/main_data.hdf5 against the SHA-256 in metadata.json's gairl.sha256 (IoError naming
// the file and both digests); a dataset without one is accepted unless it is shipped data
// (core/paths.h). `name` is the folder as the user gave it.
void check_data_digest(const std::filesystem::path& dir, const DatasetInfo& info,
                       const std::string& name);

// Minari's space serialisation as text: Space::to_json with infinities as Python's json module
// writes them (Infinity, -Infinity), so Minari (Python) reads the bounds back as floats.
std::string space_text(const Space& s);

}  // namespace gairl::detail
