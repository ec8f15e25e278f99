// Named-tensor files (nn/safetensors does the format) and atomic file replacement.
#include "gairl/rl/tensor_file.h"

#include <fmt/format.h>
#include <unistd.h>

#include <fstream>

#include "gairl/core/error.h"
#include "gairl/nn/safetensors.h"

namespace gairl {
namespace fs = std::filesystem;

void write_file_atomic(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.string() + fmt::format(".tmp{}", static_cast<long>(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError(fmt::format("{}: cannot open for writing", tmp.string()));
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    if (!out) throw IoError(fmt::format("{}: write failed (disk full?)", tmp.string()));
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw IoError(fmt::format("{}: cannot replace ({})", file.string(), ec.message()));
  }
}

void save_tensor_file(const fs::path& file, const TensorMap& tensors,
                      const TensorMetadata& metadata) {
  write_safetensors(file, tensors, metadata);
}

std::pair<TensorMap, TensorMetadata> load_tensor_file(const fs::path& file) {
  SafetensorsContent c = read_safetensors(file);
  return {std::move(c.tensors), std::move(c.metadata)};
}

}  // namespace gairl
