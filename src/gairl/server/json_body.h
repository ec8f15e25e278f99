// The JSON request bodies of `gairl serve` (POST /api/feedback, /api/control), parsed without
// trusting them: no NUL byte, and core's parse_json_text with a small nesting depth and
// duplicate keys refused; every failure (numbers out of range included) a ConfigError. A pure
// function of its input, so it can be fuzzed on its own.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace gairl {

// Arrays and objects nested deeper than this are refused (the API's bodies are flat objects).
constexpr int kJsonBodyMaxDepth = 16;

// Parses `body`; ConfigError "WHAT: …" naming the fault (malformed JSON with the parser's
// position, a number out of range, nesting deeper than `max_depth`, a duplicate key by name, a
// NUL byte by offset).
nlohmann::json parse_json_body(std::string_view body, const std::string& what,
                               int max_depth = kJsonBodyMaxDepth);

}  // namespace gairl
