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

// ---- JSON from outside (files, clients) ----
// nlohmann::json copies, compares and writes values recursively, so a value nested 100,000 deep
// (a few hundred kB of brackets) overflows the stack; everything gairl reads from a file or a
// client is parsed through parse_json_text, which refuses nesting deeper than this.
inline constexpr int kMaxJsonDepth = 64;

// Parses `text`; throws nlohmann::json::exception for text that is not JSON, a number out of
// double's range (1e400), nesting deeper than `max_depth` arrays/objects or, with `unique_keys`,
// a key that appears twice in one object (nlohmann would keep the last silently).
nlohmann::json parse_json_text(std::string_view text, int max_depth = kMaxJsonDepth,
                               bool unique_keys = false);

// The value as JSON text for an error message, cut to about `max_chars` (with "…") and never
// recursing: safe on any value, however deep or large.
std::string json_excerpt(const nlohmann::json& value, size_t max_chars = 60);

// Writes `bytes` to `file` through a temporary file beside it (FILE.tmp<pid>) and a rename, so a
// reader sees the old file or the new one, never half of one. On any failure the temporary file
// is removed and IoError names `file` and the reason; an existing `file` is left as it was.
void write_file_atomic(const std::filesystem::path& file, std::string_view bytes);

}  // namespace gairl
