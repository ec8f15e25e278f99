// ConfigFile: TOML documents read from disk, `--set` overrides applied to them, and the
// top-level key check (the binding itself is in settings.cc).
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

#include "gairl/core/error.h"
#include "gairl/core/settings.h"

namespace gairl {

using detail::is_bare_key;
using detail::type_name;
using detail::unknown_key_message;

namespace {

bool override_bare_word(std::string_view v) {
  return !v.empty() && std::all_of(v.begin(), v.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) ||
           std::string_view("_-./:+@").find(ch) != std::string_view::npos;
  });
}

std::string trim(std::string_view s) {
  size_t b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return "";
  size_t e = s.find_last_not_of(" \t");
  return std::string(s.substr(b, e - b + 1));
}

toml::table parse_toml_text(std::string_view text, const std::string& name) {
  try {
    return toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}:{}: invalid TOML: {}", name, e.source().begin.line,
                                  e.source().begin.column, e.description()));
  }
}

}  // namespace

// ---- overrides and files ----

std::string apply_override(toml::table& root, std::string_view assignment,
                           std::vector<std::string>* created) {
  const std::string a(assignment);
  auto bad = [&](const std::string& why) -> ConfigError {
    return ConfigError("--set '" + a + "': " + why);
  };
  size_t eq = a.find('=');
  if (eq == std::string::npos) throw bad("expected KEY=VALUE, e.g. dqn.batch_size=32");
  const std::string key = trim(std::string_view(a).substr(0, eq));
  const std::string value = trim(std::string_view(a).substr(eq + 1));
  std::vector<std::string> parts;
  for (size_t start = 0;;) {
    size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  for (const auto& p : parts)
    if (!is_bare_key(p))
      throw bad("malformed key '" + key +
                "' (expected names of letters, digits, '_' or '-' joined by '.', e.g. "
                "dqn.batch_size)");
  if (value.empty()) throw bad("missing value after '='");
  if (value.find_first_of("\r\n") != std::string::npos) throw bad("the value spans lines");

  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value, std::string_view("--set"));
  } catch (const toml::parse_error& e) {
    if (!override_bare_word(value))
      throw bad("value '" + value + "' is not a TOML value (" + std::string(e.description()) +
                "); write strings as words or \"quoted\", arrays as [256, 256]");
    parsed = toml::table{{"v", value}};
  }
  if (parsed.size() != 1 || !parsed.contains("v"))
    throw bad("value '" + value + "' is more than one TOML value");

  toml::table* t = &root;
  std::string walked;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    walked += (i ? "." : "") + parts[i];
    toml::node* n = t->get(parts[i]);
    if (!n) {
      t->insert(parts[i], toml::table{});
      n = t->get(parts[i]);
      if (created) created->push_back(walked);
    }
    if (!n->is_table()) throw bad("'" + walked + "' is " + type_name(*n) + ", not a table");
    t = n->as_table();
  }
  t->insert_or_assign(parts.back(), std::move(*parsed.get("v")));
  return key;
}

toml::table parse_toml_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw IoError(path.string() + ": no such file");
  if (!std::filesystem::is_regular_file(path, ec))
    throw IoError(path.string() + ": not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string() + ": cannot open for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw IoError(path.string() + ": read error");
  return parse_toml_text(text.str(), path.string());
}

ConfigFile ConfigFile::load(const std::filesystem::path& path) {
  ConfigFile f;
  f.name_ = path.string();
  f.root_ = parse_toml_file(path);
  return f;
}

ConfigFile ConfigFile::parse(std::string_view text, std::string name) {
  ConfigFile f;
  f.root_ = parse_toml_text(text, name);
  f.name_ = std::move(name);
  return f;
}

void ConfigFile::set(std::string_view assignment) {
  std::vector<std::string> created;
  origins_[apply_override(root_, assignment, &created)] = "--set";
  for (const auto& t : created) origins_[t] = "--set";
}

void ConfigFile::set_all(const std::vector<std::string>& assignments) {
  for (const auto& a : assignments) set(a);
}

bool ConfigFile::has(std::string_view path) const {
  const toml::table* t = &root_;
  std::string_view rest = path;
  while (true) {
    size_t dot = rest.find('.');
    const toml::node* n = t->get(rest.substr(0, dot));
    if (!n) return false;
    if (dot == std::string_view::npos) return true;
    if (!n->is_table()) return false;
    t = n->as_table();
    rest = rest.substr(dot + 1);
  }
}

void ConfigFile::check_top_level(const std::vector<std::string>& known) const {
  SettingsContext c{name_, "", &origins_};
  for (const auto& [k, v] : root_) {
    std::string key(k.str());
    if (std::find(known.begin(), known.end(), key) == known.end())
      throw ConfigError(c.prefix(key) + unknown_key_message(key, known));
  }
}

}  // namespace gairl
