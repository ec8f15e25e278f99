#include "gairl/core/json_file.h"

#include <fmt/format.h>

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

}  // namespace gairl
