#include "gairl/core/json_file.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "gairl/core/error.h"

namespace gairl {

nlohmann::json read_json_file(const std::filesystem::path& file, const std::string& missing_hint) {
  std::ifstream in(file);
  if (!in)
    throw IoError(missing_hint.empty()
                      ? fmt::format("{}: not found", file.string())
                      : fmt::format("{}: not found ({})", file.string(), missing_hint));
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw IoError(fmt::format("{}: not valid JSON ({})", file.string(), e.what()));
  }
}

nlohmann::json read_json_file_or_null(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return nullptr;
  nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  return j.is_discarded() ? nlohmann::json(nullptr) : j;
}

void write_file_atomic(const std::filesystem::path& file, std::string_view bytes) {
  namespace fs = std::filesystem;
  const fs::path tmp = file.string() + fmt::format(".tmp{}", static_cast<long>(::getpid()));
  std::error_code ec;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw IoError(fmt::format("{}: cannot be written ({})", file.string(), std::strerror(errno)));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      const int err = errno;
      fs::remove(tmp, ec);
      throw IoError(fmt::format("{}: write failed ({})", file.string(),
                                err ? std::strerror(err) : "disk full?"));
    }
  }
  fs::rename(tmp, file, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw IoError(fmt::format("{}: cannot be replaced ({})", file.string(), ec.message()));
  }
}

}  // namespace gairl
