// Reading a JSON file: strictly (the file must exist and parse; the error names it) or leniently
// (a run folder's record that may be missing or half written while a run is going on); and the
// program's one way to write a file whole or not at all.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace gairl {

// The file's JSON; IoError "<file>: not found (<missing_hint>)" or "<file>: not valid JSON (…)".
nlohmann::json read_json_file(const std::filesystem::path& file,
                              const std::string& missing_hint = "");

// The file's JSON, or a null value when it is missing or does not parse.
nlohmann::json read_json_file_or_null(const std::filesystem::path& file);

// Writes `bytes` to `file` through a temporary file beside it (FILE.tmp<pid>) and a rename, so a
// reader sees the old file or the new one, never half of one. On any failure the temporary file
// is removed and IoError names `file` and the reason; an existing `file` is left as it was.
void write_file_atomic(const std::filesystem::path& file, std::string_view bytes);

}  // namespace gairl
