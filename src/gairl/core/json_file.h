// Reading a JSON file: strictly (the file must exist and parse; the error names it) or leniently
// (a run folder's record that may be missing or half written while a run is going on).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace gairl {

// The file's JSON; IoError "<file>: not found (<missing_hint>)" or "<file>: not valid JSON (…)".
nlohmann::json read_json_file(const std::filesystem::path& file,
                              const std::string& missing_hint = "");

// The file's JSON, or a null value when it is missing or does not parse.
nlohmann::json read_json_file_or_null(const std::filesystem::path& file);

}  // namespace gairl
