// parse_json_body: a NUL check, then core's bounded parser with duplicate keys refused.
#include "gairl/server/json_body.h"

#include <fmt/format.h>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"

namespace gairl {

nlohmann::json parse_json_body(std::string_view body, const std::string& what, int max_depth) {
  if (const size_t nul = body.find('\0'); nul != std::string_view::npos)
    throw ConfigError(fmt::format("{}: the body holds a NUL byte (at offset {})", what, nul));
  try {
    return parse_json_text(body, max_depth, /*unique_keys=*/true);
  } catch (const nlohmann::json::exception& e) {
    // parse_error (malformed, too deep, a duplicate key), out_of_range for 1e400.
    const std::string why = e.what();
    throw ConfigError(fmt::format("{}: malformed JSON ({})", what,
                                  why.size() > 200 ? why.substr(0, 200) + "…" : why));
  }
}

}  // namespace gairl
