// Named-tensor files for policies and checkpoints in the safetensors format (8-byte little-endian
// header length, JSON header with dtype/shape/data_offsets and __metadata__, then the bytes),
// written atomically: to a temporary name in the same folder, then renamed over the target.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "gairl/core/json_file.h"  // write_file_atomic, which the tensor files use
#include "gairl/nn/tensor.h"

namespace gairl {

// IoError naming the file when it cannot be written.
void save_tensor_file(const std::filesystem::path& file, const TensorMap& tensors,
                      const TensorMetadata& metadata = {});
// IoError naming the file and what is wrong (missing, truncated, bad header, unknown dtype,
// offsets outside the data) for anything that is not a well-formed file.
std::pair<TensorMap, TensorMetadata> load_tensor_file(const std::filesystem::path& file);

// A checkpoint file: tensors plus a JSON object under the metadata key "gairl_state" (what
// `gairl train` and the agents of `gairl run` save their loop state in), written atomically.
void save_state_file(const std::filesystem::path& file, const TensorMap& tensors,
                     const nlohmann::json& state);
// IoError naming the file when it is not a tensor file, has no "gairl_state" entry, or that
// entry is not a JSON object. The caller checks the state's own format fields.
std::pair<TensorMap, nlohmann::json> load_state_file(const std::filesystem::path& file);
// The "gairl_state" object alone, from the file's header (the tensors are not read).
nlohmann::json load_state_only(const std::filesystem::path& file);

// Cuts an append-only file (a log, a curve, monitor.csv) back to `bytes`, its length when a
// checkpoint was taken. IoError naming the file when it is missing, shorter than that, or cannot
// be cut; `remedy` (e.g. "remove the run folder to start afresh") ends the message.
void truncate_file(const std::filesystem::path& file, uint64_t bytes, const std::string& remedy);

}  // namespace gairl
