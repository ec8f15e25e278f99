#include "gairl/core/json_file.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include "gairl/core/error.h"

namespace gairl {

nlohmann::json read_json_file(const std::filesystem::path& file, const std::string& missing_hint) {
  std::ifstream in(file);
  if (!in)
    throw IoError(missing_hint.empty()
                      ? fmt::format("{}: not found", file.string())
                      : fmt::format("{}: not found ({})", file.string(), missing_hint));
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return parse_json_text(text.str());
  } catch (const nlohmann::json::exception& e) {
    throw IoError(fmt::format("{}: not valid JSON ({})", file.string(), e.what()));
  }
}

nlohmann::json read_json_file_or_null(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return nullptr;
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return parse_json_text(text.str());
  } catch (const nlohmann::json::exception&) {
    return nullptr;
  }
}

nlohmann::json parse_json_text(std::string_view text, int max_depth, bool unique_keys) {
  using Event = nlohmann::json::parse_event_t;
  // The keys of each open object (bounded by max_depth), when duplicates are refused.
  std::vector<std::set<std::string>> keys;
  return nlohmann::json::parse(text, [&](int depth, Event event, nlohmann::json& parsed) {
    // `depth` counts the arrays and objects around the one that starts here.
    const bool opens = event == Event::array_start || event == Event::object_start;
    if (opens && depth >= max_depth)
      throw nlohmann::json::parse_error::create(
          101, 0, fmt::format("nested more than {} levels deep", max_depth), nullptr);
    if (!unique_keys) return true;
    if (event == Event::object_start) {
      keys.emplace_back();
    } else if (event == Event::object_end) {
      keys.pop_back();
    } else if (event == Event::key &&
               !keys.back().insert(parsed.get_ref<const std::string&>()).second) {
      throw nlohmann::json::parse_error::create(
          101, 0, "duplicate key " + json_excerpt(parsed, 40), nullptr);
    }
    return true;
  });
}

std::string json_excerpt(const nlohmann::json& value, size_t max_chars) {
  // Written by hand with an explicit stack, stopping once the text is long enough: the work and
  // the stack are bounded by max_chars whatever the value holds.
  struct Level {
    const nlohmann::json* v;
    nlohmann::json::const_iterator it;
  };
  std::string out;
  std::vector<Level> stack;
  auto open = [&](const nlohmann::json& v) {
    if (v.is_array() || v.is_object()) {
      out += v.is_array() ? '[' : '{';
      stack.push_back({&v, v.cbegin()});
    } else {
      out += v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    }
  };
  open(value);
  while (!stack.empty() && out.size() <= max_chars) {
    Level& top = stack.back();
    if (top.it == top.v->cend()) {
      out += top.v->is_array() ? ']' : '}';
      stack.pop_back();
      continue;
    }
    if (top.it != top.v->cbegin()) out += ',';
    const nlohmann::json& e = *top.it;
    if (top.v->is_object())
      out += nlohmann::json(top.it.key())
                 .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
             ':';
    ++top.it;
    open(e);  // may grow `stack`: `top` is not used after this
  }
  if (out.size() > max_chars || !stack.empty()) {
    // Cut on a UTF-8 character boundary.
    size_t cut = std::min(out.size(), max_chars);
    while (cut > 0 && (static_cast<unsigned char>(out[cut]) & 0xC0) == 0x80) --cut;
    out.resize(cut);
    out += "…";
  }
  return out;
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
