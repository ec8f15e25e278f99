// parse_json_body: NUL, depth and duplicate-key checks around nlohmann's (iterative) parser.
#include "gairl/server/json_body.h"

#include <fmt/format.h>

#include <set>
#include <vector>

#include "gairl/core/error.h"

namespace gairl {

namespace {

// The deepest nesting of arrays and objects in `s`, counted outside strings; stops counting at
// `limit` + 1. Malformed text is left to the parser (this only has to bound the depth).
int json_body_depth(std::string_view s, int limit) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char c : s) {
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > deepest && (deepest = depth) > limit) return deepest;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

std::string json_body_cut(std::string_view s, size_t n) {
  return s.size() <= n ? std::string(s) : std::string(s.substr(0, n)) + "…";
}

}  // namespace

nlohmann::json parse_json_body(std::string_view body, const std::string& what, int max_depth) {
  if (const size_t nul = body.find('\0'); nul != std::string_view::npos)
    throw ConfigError(fmt::format("{}: the body holds a NUL byte (at offset {})", what, nul));
  if (json_body_depth(body, max_depth) > max_depth)
    throw ConfigError(
        fmt::format("{}: JSON nested deeper than {} arrays/objects", what, max_depth));
  // One set of keys per open object (the depth is bounded above, so is this stack).
  std::vector<std::set<std::string>> keys;
  using Event = nlohmann::json::parse_event_t;
  auto check = [&](int, Event event, nlohmann::json& parsed) {
    if (event == Event::object_start) {
      keys.emplace_back();
    } else if (event == Event::object_end) {
      keys.pop_back();
    } else if (event == Event::key) {
      const std::string& k = parsed.get_ref<const std::string&>();
      if (!keys.back().insert(k).second)
        throw ConfigError(fmt::format("{}: duplicate key '{}'", what, json_body_cut(k, 40)));
    }
    return true;
  };
  try {
    return nlohmann::json::parse(body.begin(), body.end(), check);
  } catch (const nlohmann::json::exception& e) {
    // parse_error, and out_of_range for a number beyond double (1e400).
    throw ConfigError(fmt::format("{}: malformed JSON ({})", what, json_body_cut(e.what(), 200)));
  }
}

std::string json_body_excerpt(const nlohmann::json& v) {
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  if (v.is_string()) {
    const auto& s = v.get_ref<const std::string&>();
    return nlohmann::json(json_body_cut(s, 40))
        .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }
  return v.dump();
}

}  // namespace gairl
