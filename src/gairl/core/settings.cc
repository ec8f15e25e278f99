// Settings binding: strict value readers, messages, TOML ↔ JSON conversion, TOML and JSON text
// (ConfigFile and `--set` overrides are in config_file.cc).
#include "gairl/core/settings.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "gairl/core/error.h"

namespace gairl {

void throw_config_error(const std::string& message) { throw ConfigError(message); }


namespace {

std::string join(const std::vector<std::string>& v, std::string_view sep) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? std::string(sep) : "") + v[i];
  return s;
}

size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// The known key closest to `key`, if it is close enough to be a likely typo.
std::optional<std::string> close_match(std::string_view key,
                                       const std::vector<std::string>& known) {
  std::optional<std::string> best;
  size_t best_d = std::max<size_t>(1, std::min<size_t>(2, key.size() / 3)) + 1;
  for (const auto& k : known) {
    size_t d = edit_distance(key, k);
    if (d < best_d) best_d = d, best = k;
  }
  return best;
}

void check_unique(const std::vector<std::string>& known) {
  std::vector<std::string> sorted = known;
  std::sort(sorted.begin(), sorted.end());
  auto dup = std::adjacent_find(sorted.begin(), sorted.end());
  if (dup != sorted.end())
    throw std::logic_error("settings struct lists key '" + *dup + "' twice in visit()");
}

// An integer held by a JSON number: exact integers, and floats with an integral value.
std::optional<int64_t> integral_value(const nlohmann::json& j) {
  if (j.is_number_unsigned()) {
    uint64_t u = j.get<uint64_t>();
    if (u > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) return std::nullopt;
    return static_cast<int64_t>(u);
  }
  if (j.is_number_integer()) return j.get<int64_t>();
  if (j.is_number_float()) {
    double d = j.get<double>();
    // 2^63 is exactly representable; anything at or above it does not fit in int64.
    if (std::isfinite(d) && d == std::trunc(d) && d >= -9223372036854775808.0 &&
        d < 9223372036854775808.0)
      return static_cast<int64_t>(d);
  }
  return std::nullopt;
}

std::optional<double> number_value(const nlohmann::json& j) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const auto& s = j.get_ref<const std::string&>();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
  }
  return std::nullopt;
}

std::string float_text(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{}", v);
}

std::string toml_quoted(std::string_view s) {
  std::string out = "\"";
  for (char ch : s) {
    auto u = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (u < 0x20 || u == 0x7f)
          out += fmt::format("\\u{:04X}", u);
        else
          out += ch;
    }
  }
  return out + "\"";
}

nlohmann::json node_to_json(const toml::node& n, const SettingsContext& c, const std::string& key);

nlohmann::json table_to_json(const toml::table& t, const SettingsContext& c) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : t) {
    std::string key(k.str());
    j[key] = v.is_table() ? table_to_json(*v.as_table(), c.nested(key)) : node_to_json(v, c, key);
  }
  return j;
}

nlohmann::json node_to_json(const toml::node& n, const SettingsContext& c, const std::string& key) {
  switch (n.type()) {
    case toml::node_type::table:
      return table_to_json(*n.as_table(), c.nested(key));
    case toml::node_type::array: {
      nlohmann::json a = nlohmann::json::array();
      const toml::array& arr = *n.as_array();
      for (size_t i = 0; i < arr.size(); ++i)
        a.push_back(node_to_json(arr[i], c, fmt::format("{}[{}]", key, i)));
      return a;
    }
    case toml::node_type::string:
      return n.as_string()->get();
    case toml::node_type::integer:
      return n.as_integer()->get();
    case toml::node_type::floating_point:
      return n.as_floating_point()->get();
    case toml::node_type::boolean:
      return n.as_boolean()->get();
    default: {
      std::ostringstream os;
      if (n.is_date())
        os << n.as_date()->get();
      else if (n.is_time())
        os << n.as_time()->get();
      else if (n.is_date_time())
        os << n.as_date_time()->get();
      c.fail(key, "is a TOML date or time, which no setting takes (got " + os.str() + ")");
    }
  }
}

}  // namespace

namespace detail {

bool is_bare_key(std::string_view k) {
  if (k.empty()) return false;
  return std::all_of(k.begin(), k.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-';
  });
}

std::string unknown_key_message(std::string_view key, const std::vector<std::string>& known) {
  std::string s = "unknown key '" + std::string(key) + "' (";
  s += known.empty() ? "this table takes no keys" : "known: " + join(known, ", ");
  if (auto m = close_match(key, known)) s += "; did you mean '" + *m + "'?";
  return s + ")";
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    default:
      return "a date or time";
  }
}

void fail_setting_name(const nlohmann::json& j, const std::vector<std::string_view>& names,
                       const SettingsContext& c, std::string_view k) {
  const std::string typed = j.is_string() ? j.get<std::string>() : std::string();
  c.fail(k, unknown_setting_name_message(names, value_text(j), typed));
}

}  // namespace detail

using detail::is_bare_key;
using detail::type_name;
using detail::unknown_key_message;

// ---- enum settings (setting_names.h) ----

std::string setting_names_text(const std::vector<std::string_view>& names) {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i)
    s += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + fmt::format("\"{}\"", names[i]);
  return s;
}

std::string unknown_setting_name_message(const std::vector<std::string_view>& names,
                                         const std::string& got, std::string_view typed) {
  std::string s = "must be " + setting_names_text(names) + " (got " + got;
  if (!typed.empty()) {
    if (auto m = close_match(typed, std::vector<std::string>(names.begin(), names.end())))
      s += "; did you mean \"" + *m + "\"?";
  }
  return s + ")";
}

void throw_unknown_setting_name(std::string_view what, const std::vector<std::string_view>& names,
                                std::string_view name) {
  throw ConfigError(std::string(what) + " " +
                    unknown_setting_name_message(names, fmt::format("\"{}\"", name), name));
}

// ---- SettingsContext ----

SettingsContext SettingsContext::nested(std::string_view key) const {
  return SettingsContext{file, path_of(key), origins};
}

std::string SettingsContext::path_of(std::string_view key) const {
  std::string k = is_bare_key(key) || key.find('[') != std::string_view::npos ? std::string(key)
                                                                              : toml_quoted(key);
  return table.empty() ? k : table + "." + k;
}

std::string SettingsContext::source_of(std::string_view key) const {
  if (!origins || origins->empty()) return file;
  std::string path = path_of(key);
  const std::string* best = nullptr;
  size_t best_len = 0;
  for (const auto& [k, src] : *origins) {
    bool covers = path == k || (path.size() > k.size() && path.compare(0, k.size(), k) == 0 &&
                                (path[k.size()] == '.' || path[k.size()] == '['));
    if (covers && (!best || k.size() > best_len)) best = &src, best_len = k.size();
  }
  return best ? *best : file;
}

std::string SettingsContext::prefix(std::string_view key) const {
  return source_of(key) + ": " + (table.empty() ? "" : "[" + table + "] ");
}

void SettingsContext::fail(std::string_view key, std::string_view message) const {
  std::string k(key);
  throw ConfigError(prefix(key) + (k.empty() ? "" : k + " ") + std::string(message));
}

// ---- readers ----

namespace detail {

void read_value(const nlohmann::json& j, int64_t& out, const SettingsContext& c,
                std::string_view k) {
  auto v = integral_value(j);
  if (!v) c.fail(k, "must be an integer (got " + value_text(j) + ")");
  out = *v;
}

void read_value(const nlohmann::json& j, int& out, const SettingsContext& c, std::string_view k) {
  int64_t v = 0;
  read_value(j, v, c, k);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    c.fail(k,
           fmt::format("must be an integer in [{}, {}] (got {})", std::numeric_limits<int>::min(),
                       std::numeric_limits<int>::max(), value_text(j)));
  out = static_cast<int>(v);
}

void read_value(const nlohmann::json& j, double& out, const SettingsContext& c,
                std::string_view k) {
  auto v = number_value(j);
  if (!v) c.fail(k, "must be a number (got " + value_text(j) + ")");
  out = *v;
}

void read_value(const nlohmann::json& j, float& out, const SettingsContext& c, std::string_view k) {
  double v = 0;
  read_value(j, v, c, k);
  if (std::isfinite(v) && std::abs(v) > std::numeric_limits<float>::max())
    c.fail(k, "must be a number within float32 range (got " + value_text(j) + ")");
  out = static_cast<float>(v);
}

void read_value(const nlohmann::json& j, bool& out, const SettingsContext& c, std::string_view k) {
  if (!j.is_boolean()) c.fail(k, "must be true or false (got " + value_text(j) + ")");
  out = j.get<bool>();
}

void read_value(const nlohmann::json& j, std::string& out, const SettingsContext& c,
                std::string_view k) {
  if (!j.is_string()) c.fail(k, "must be a string (got " + value_text(j) + ")");
  out = j.get<std::string>();
}

namespace {
template <class E>
void read_array(const nlohmann::json& j, std::vector<E>& out, const SettingsContext& c,
                std::string_view k, const char* what) {
  if (!j.is_array())
    c.fail(k, std::string("must be an array of ") + what + " (got " + value_text(j) + ")");
  std::vector<E> v(j.size());
  for (size_t i = 0; i < j.size(); ++i) read_value(j[i], v[i], c, fmt::format("{}[{}]", k, i));
  out = std::move(v);
}
}  // namespace

void read_value(const nlohmann::json& j, std::vector<int>& out, const SettingsContext& c,
                std::string_view k) {
  read_array(j, out, c, k, "integers");
}
void read_value(const nlohmann::json& j, std::vector<double>& out, const SettingsContext& c,
                std::string_view k) {
  read_array(j, out, c, k, "numbers");
}
void read_value(const nlohmann::json& j, std::vector<std::string>& out, const SettingsContext& c,
                std::string_view k) {
  read_array(j, out, c, k, "strings");
}

// ---- writers ----

nlohmann::json number_json(double v) {
  if (std::isfinite(v)) return v;
  return float_text(v);
}

nlohmann::json number_json(float v) {
  if (!std::isfinite(v)) return float_text(v);
  // The double nearest to the float's shortest decimal: prints as that decimal and converts back
  // to exactly the same float.
  return std::stod(fmt::format("{}", v));
}

std::string value_text(const nlohmann::json& v) {
  std::string s;
  switch (v.type()) {
    case nlohmann::json::value_t::string:
      s = toml_quoted(v.get_ref<const std::string&>());
      break;
    case nlohmann::json::value_t::number_float: {
      double d = v.get<double>();
      s = float_text(d);
      if (std::isfinite(d) && s.find_first_of(".eE") == std::string::npos) s += ".0";
      break;
    }
    case nlohmann::json::value_t::array: {
      std::vector<std::string> parts;
      for (const auto& e : v) parts.push_back(value_text(e));
      s = "[" + join(parts, ", ") + "]";
      break;
    }
    case nlohmann::json::value_t::object: {
      std::vector<std::string> parts;
      for (const auto& [k, e] : v.items()) parts.push_back(toml_key(k) + " = " + value_text(e));
      s = "{" + join(parts, ", ") + "}";
      break;
    }
    case nlohmann::json::value_t::null:
      s = "nothing";
      break;
    default:
      s = v.dump();
  }
  // A message should stay one readable line even when someone passes a huge array.
  if (s.size() > 80) s = s.substr(0, 77) + "...";
  return s;
}

std::string toml_value(int64_t v) { return std::to_string(v); }
std::string toml_value(bool v) { return v ? "true" : "false"; }
std::string toml_value(const std::string& v) { return toml_quoted(v); }

std::string toml_value(double v) {
  std::string s = float_text(v);
  if (std::isfinite(v) && s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string toml_value(float v) {
  if (!std::isfinite(v)) return float_text(v);
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

namespace {
template <class E>
std::string toml_array(const std::vector<E>& v) {
  std::vector<std::string> parts;
  for (const auto& e : v) {
    if constexpr (std::is_same_v<E, int>)
      parts.push_back(toml_value(static_cast<int64_t>(e)));
    else
      parts.push_back(toml_value(e));
  }
  return "[" + join(parts, ", ") + "]";
}
}  // namespace

std::string toml_value(const std::vector<int>& v) { return toml_array(v); }
std::string toml_value(const std::vector<double>& v) { return toml_array(v); }
std::string toml_value(const std::vector<std::string>& v) { return toml_array(v); }

std::string toml_key(std::string_view key) {
  return is_bare_key(key) ? std::string(key) : toml_quoted(key);
}

// ---- tables ----

void check_keys(const nlohmann::json& table, const std::vector<std::string>& known,
                const SettingsContext& c) {
  check_unique(known);
  for (const auto& [k, v] : table.items())
    if (std::find(known.begin(), known.end(), k) == known.end())
      throw ConfigError(c.prefix(k) + unknown_key_message(k, known));
}

nlohmann::json toml_to_json(const toml::table& t, const SettingsContext& c) {
  return table_to_json(t, c);
}

const toml::table* find_table(const toml::table& root, std::string_view path,
                              const SettingsContext& c) {
  const toml::table* t = &root;
  SettingsContext at{c.file, "", c.origins};
  std::string_view rest = path;
  while (!rest.empty()) {
    size_t dot = rest.find('.');
    std::string part(rest.substr(0, dot));
    rest = dot == std::string_view::npos ? std::string_view() : rest.substr(dot + 1);
    const toml::node* n = t->get(part);
    if (!n) return nullptr;
    if (!n->is_table())
      at.fail(part, "must be a table (got " + value_text(node_to_json(*n, at, part)) + ", " +
                        type_name(*n) + ")");
    t = n->as_table();
    at = at.nested(part);
  }
  return t;
}

}  // namespace detail

}  // namespace gairl
