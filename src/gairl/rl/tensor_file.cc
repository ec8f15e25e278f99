// Named-tensor files (nn/safetensors does the format) and cutting files back.
#include "gairl/rl/tensor_file.h"

#include <fmt/format.h>

#include "gairl/core/error.h"
#include "gairl/nn/safetensors.h"

namespace gairl {
namespace fs = std::filesystem;

void truncate_file(const fs::path& file, uint64_t bytes, const std::string& remedy) {
  std::error_code ec;
  const uint64_t size = fs::file_size(file, ec);
  if (ec)
    throw IoError(fmt::format("{}: missing ({}), though the checkpoint expects {} bytes; {}",
                              file.string(), ec.message(), bytes, remedy));
  if (size < bytes)
    throw IoError(fmt::format("{}: has {} bytes, the checkpoint expects at least {}; {}",
                              file.string(), size, bytes, remedy));
  if (size == bytes) return;
  fs::resize_file(file, bytes, ec);
  if (ec)
    throw IoError(
        fmt::format("{}: cannot be cut back to {} bytes ({})", file.string(), bytes, ec.message()));
}

void save_tensor_file(const fs::path& file, const TensorMap& tensors,
                      const TensorMetadata& metadata) {
  write_safetensors(file, tensors, metadata);
}

std::pair<TensorMap, TensorMetadata> load_tensor_file(const fs::path& file) {
  SafetensorsContent c = read_safetensors(file);
  return {std::move(c.tensors), std::move(c.metadata)};
}

void save_state_file(const fs::path& file, const TensorMap& tensors, const nlohmann::json& state) {
  save_tensor_file(file, tensors, {{"gairl_state", state.dump()}, {"format", "gairl"}});
}

namespace {

nlohmann::json state_of(const TensorMetadata& meta, const fs::path& file) {
  auto it = meta.find("gairl_state");
  if (it == meta.end())
    throw IoError(
        fmt::format("{}: not a gairl checkpoint (no gairl_state metadata)", file.string()));
  nlohmann::json state = nlohmann::json::parse(it->second, nullptr, false);
  if (state.is_discarded() || !state.is_object())
    throw IoError(fmt::format("{}: gairl_state is not a JSON object", file.string()));
  return state;
}

}  // namespace

std::pair<TensorMap, nlohmann::json> load_state_file(const fs::path& file) {
  auto [tensors, meta] = load_tensor_file(file);
  return {std::move(tensors), state_of(meta, file)};
}

nlohmann::json load_state_only(const fs::path& file) {
  return state_of(read_safetensors_metadata(file), file);
}

}  // namespace gairl
