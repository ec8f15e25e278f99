// The JSON request bodies of `gairl serve` (POST /api/feedback, /api/control), parsed without
// trusting them: no NUL byte, a bounded nesting depth checked by a flat scan before the parser
// runs, no duplicate key in any object, and every parser failure (numbers out of range
// included) a ConfigError. A pure function of its input, so it can be fuzzed on its own.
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

// A short, non-recursive description of an untrusted value for an error message: numbers,
// booleans and null as JSON, strings quoted and cut to 40 characters, "an array" / "an object".
std::string json_body_excerpt(const nlohmann::json& value);

}  // namespace gairl
