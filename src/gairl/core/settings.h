// Settings binding: plain settings structs list their fields once in a visit() member, and this
// file turns that list into TOML loading (strict: unknown keys and wrong types are errors that
// name file, table and key), `--set key=value` overrides, range checks, and JSON/TOML output.
//
// A settings struct:
//
//   struct DqnConfig {
//     int batch_size = 64;           // transitions per gradient step
//     double learning_rate = 1e-4;   // Adam step size
//     template <class V> void visit(V& v) {
//       v("batch_size", batch_size);
//       v("learning_rate", learning_rate);
//     }
//     // Optional; called after every load, nested structs first.
//     void validate(const SettingsContext& c) const {
//       c.require(batch_size > 0, "batch_size", "> 0", batch_size);
//     }
//   };
//
// A number's allowed range is the optional third argument, a Limit (the named ones below;
// docs/gairl.md "Limits" lists them):
//
//       v("hidden", hidden, limits::kWidth);   // every element in [1, 4096]
//
// It is checked after every load and by validate_settings(), after validate(), with a message
// naming the key, the value and the range. Every size and count of the program's settings has
// one (tests/experiment/settings_limits_test.cc checks that every integer field does). A
// floating-point field must be finite whether or not it has a Limit, unless its Limit allows
// non-finite values (limits::kAnyNumber, limits::kOptional: nan meaning "not given").
//
// Field types: int, int64_t, double, float, bool, std::string, std::vector<int>,
// std::vector<double>, std::vector<std::string>, enums with setting_names() (setting_names.h: the
// file gives one of the enum's names, a string), and nested structs with their own visit() (a
// TOML subtable [dqn.net] or inline table; a JSON object). Keys absent from the input keep the
// struct's defaults. An int is accepted for a double; a float for an int only when integral
// (so `total_steps = 1e6` works). Non-finite numbers are written to JSON as "inf", "-inf" and
// "nan" (JSON has no literal for them) and read back from those strings.
#pragma once

#include <toml++/toml.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "gairl/core/setting_limits.h"
#include "gairl/core/setting_names.h"

namespace gairl {

// Where a settings table came from; the start of every message: "config.toml: [dqn] …".
struct SettingsContext {
  std::string file = "settings";  // file name (or "--set", "checkpoint.json") shown first
  std::string table;              // dotted table path, "" for the top level
  // Optional: dotted key → the source that set it, when not `file` (e.g. "--set"). A key's
  // source is that of its longest listed prefix.
  const std::map<std::string, std::string>* origins = nullptr;

  SettingsContext nested(std::string_view key) const;  // context of subtable `key`
  std::string path_of(std::string_view key) const;     // "dqn.batch_size"
  std::string source_of(std::string_view key) const;   // origins entry or `file`
  // "config.toml: [dqn] " (no brackets for the top level).
  std::string prefix(std::string_view key) const;

  // Throws ConfigError("<prefix>key message"), e.g. fail("tau", "must be in (0, 1] (got 2)").
  [[noreturn]] void fail(std::string_view key, std::string_view message) const;
  // Range-check helper for validate(): "config.toml: [td3] batch_size must be > 0 (got -3)".
  template <class V>
  void require(bool ok, std::string_view key, std::string_view rule, const V& got) const;
};

[[noreturn]] void throw_config_error(const std::string& message);  // throws ConfigError

namespace detail {

struct KeyLister {
  std::vector<std::string> keys;
  template <class F>
  void operator()(std::string_view key, F&, const Limit& = {}) {
    keys.emplace_back(key);
  }
};

template <class T>
concept Visitable = requires(T& t, KeyLister& v) {
  t.visit(v);
};
template <class T>
concept Validatable = requires(const T& t, const SettingsContext& c) {
  t.validate(c);
};
template <class T>
concept SettingsScalar = SettingEnum<T> || std::is_same_v<T, int> || std::is_same_v<T, int64_t> ||
    std::is_same_v<T, double> || std::is_same_v<T, float> || std::is_same_v<T, bool> ||
    std::is_same_v<T, std::string> || std::is_same_v<T, std::vector<int>> ||
    std::is_same_v<T, std::vector<double>> || std::is_same_v<T, std::vector<std::string>>;

// Strict readers of one value; each throws ConfigError naming source, table, key, the expected
// type and the value found.
void read_value(const nlohmann::json& j, int& out, const SettingsContext& c, std::string_view k);
void read_value(const nlohmann::json& j, int64_t& out, const SettingsContext& c,
                std::string_view k);
void read_value(const nlohmann::json& j, double& out, const SettingsContext& c, std::string_view k);
void read_value(const nlohmann::json& j, float& out, const SettingsContext& c, std::string_view k);
void read_value(const nlohmann::json& j, bool& out, const SettingsContext& c, std::string_view k);
void read_value(const nlohmann::json& j, std::string& out, const SettingsContext& c,
                std::string_view k);
void read_value(const nlohmann::json& j, std::vector<int>& out, const SettingsContext& c,
                std::string_view k);
void read_value(const nlohmann::json& j, std::vector<double>& out, const SettingsContext& c,
                std::string_view k);
void read_value(const nlohmann::json& j, std::vector<std::string>& out, const SettingsContext& c,
                std::string_view k);
// An enum setting: one of its names (ConfigError listing them for anything else).
[[noreturn]] void fail_setting_name(const nlohmann::json& j,
                                    const std::vector<std::string_view>& names,
                                    const SettingsContext& c, std::string_view k);
template <SettingEnum E>
void read_value(const nlohmann::json& j, E& out, const SettingsContext& c, std::string_view k) {
  std::optional<E> v;
  if (j.is_string()) v = setting_from_name<E>(j.get_ref<const std::string&>());
  if (!v) fail_setting_name(j, setting_name_list<E>(), c, k);
  out = *v;
}

// ConfigError naming `k` unless every number of `v` is within `limit` (see Limit); no-op for
// bool and strings.
void check_limit(int64_t v, const Limit& limit, const SettingsContext& c, std::string_view k);
void check_limit(double v, const Limit& limit, const SettingsContext& c, std::string_view k);
void check_limit(const std::vector<int>& v, const Limit& limit, const SettingsContext& c,
                 std::string_view k);
void check_limit(const std::vector<double>& v, const Limit& limit, const SettingsContext& c,
                 std::string_view k);
template <class F>
void check_field_limit(const F& v, const Limit& limit, const SettingsContext& c,
                       std::string_view k) {
  if constexpr (std::is_same_v<F, int> || std::is_same_v<F, int64_t>)
    check_limit(static_cast<int64_t>(v), limit, c, k);
  else if constexpr (std::is_floating_point_v<F>)
    check_limit(static_cast<double>(v), limit, c, k);
  else if constexpr (std::is_same_v<F, std::vector<int>> || std::is_same_v<F, std::vector<double>>)
    check_limit(v, limit, c, k);
}

nlohmann::json number_json(double v);  // non-finite → "inf" / "-inf" / "nan"
nlohmann::json number_json(float v);   // shortest decimal of the float, so 0.1f shows as 0.1
std::string value_text(const nlohmann::json& v);  // TOML-like: 3, 0.5, "relu", [100, 100]

bool is_bare_key(std::string_view key);  // letters, digits, '_' and '-' only
// "unknown key 'x' (known: a, b; did you mean 'a'?)"
std::string unknown_key_message(std::string_view key, const std::vector<std::string>& known);
std::string type_name(const toml::node& n);  // "an integer", "a table", … for messages

// TOML text of one value and of a table key.
std::string toml_value(int64_t v);
std::string toml_value(double v);
std::string toml_value(float v);
std::string toml_value(bool v);
std::string toml_value(const std::string& v);
std::string toml_value(const std::vector<int>& v);
std::string toml_value(const std::vector<double>& v);
std::string toml_value(const std::vector<std::string>& v);
std::string toml_key(std::string_view key);  // bare if possible, else quoted

// Throws unless every key of `table` is in `known` (names the first unknown key, the known keys
// and a close match if there is one); throws std::logic_error when `known` repeats a name,
// which is a mistake in a visit() member.
void check_keys(const nlohmann::json& table, const std::vector<std::string>& known,
                const SettingsContext& c);
// TOML table → JSON object (integers stay integers); dates and times are rejected.
nlohmann::json toml_to_json(const toml::table& t, const SettingsContext& c);
// The table at dotted `path` below `root` ("" = root itself); nullptr when absent; ConfigError
// when something on the way is not a table.
const toml::table* find_table(const toml::table& root, std::string_view path,
                              const SettingsContext& c);

template <class V>
nlohmann::json write_value(const V& v) {
  if constexpr (std::is_same_v<V, bool>) {
    return v;
  } else if constexpr (SettingEnum<V>) {
    return std::string(setting_name(v));
  } else if constexpr (std::is_floating_point_v<V>) {
    return number_json(v);
  } else if constexpr (std::is_arithmetic_v<V>) {
    return v;
  } else if constexpr (std::is_convertible_v<const V&, std::string_view>) {
    return std::string(std::string_view(v));
  } else {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& e : v) a.push_back(write_value(e));
    return a;
  }
}

template <class T>
std::vector<std::string> keys_of(const T& s) {
  KeyLister l;
  const_cast<T&>(s).visit(l);  // KeyLister only reads names
  return l.keys;
}

template <class T>
void read_struct(const nlohmann::json& j, T& out, const SettingsContext& c);

struct JsonReader {
  const nlohmann::json& table;
  const SettingsContext& ctx;
  template <class F>
  void operator()(std::string_view key, F& field, const Limit& = {}) {
    auto it = table.find(key);
    if (it == table.end()) return;
    if constexpr (Visitable<F>) {
      if (!it->is_object()) ctx.fail(key, "must be a table (got " + value_text(*it) + ")");
      read_struct(*it, field, ctx.nested(key));
    } else {
      static_assert(SettingsScalar<F>, "unsupported settings field type (see settings.h)");
      read_value(*it, field, ctx, key);
    }
  }
};

template <class T>
void validate_all(const T& s, const SettingsContext& c);

// The Limits of a struct's own numbers (not of its nested structs).
struct LimitChecker {
  const SettingsContext& ctx;
  template <class F>
  void operator()(std::string_view key, F& field, const Limit& limit = {}) {
    if constexpr (!Visitable<F>) check_field_limit(field, limit, ctx, key);
  }
};

struct Validator {
  const SettingsContext& ctx;
  template <class F>
  void operator()(std::string_view key, F& field, const Limit& = {}) {
    if constexpr (Visitable<F>) validate_all(field, ctx.nested(key));
  }
};

template <class T>
void validate_all(const T& s, const SettingsContext& c) {
  Validator v{c};
  const_cast<T&>(s).visit(v);  // Validator only reads
  if constexpr (Validatable<T>) s.validate(c);
  LimitChecker l{c};
  const_cast<T&>(s).visit(l);  // so does LimitChecker
}

template <class T>
void read_struct(const nlohmann::json& j, T& out, const SettingsContext& c) {
  check_keys(j, keys_of(out), c);
  JsonReader r{j, c};
  out.visit(r);
  if constexpr (Validatable<T>) out.validate(c);
  LimitChecker l{c};
  out.visit(l);
}

struct JsonWriter {
  nlohmann::json& out;
  template <class F>
  void operator()(std::string_view key, F& field, const Limit& = {});
};

struct TomlWriter {
  std::string& text;
  std::string table;  // dotted path of the table being written
  bool subtables;     // false: this table's own values; true: its nested tables
  template <class F>
  void operator()(std::string_view key, F& field, const Limit& = {});
};

}  // namespace detail

// ---- JSON (summary.json "resolved config", checkpoints) ----

// Every field, nested structs as objects. Keys in JSON's sorted order.
template <class T>
nlohmann::json settings_to_json(const T& s) {
  nlohmann::json j = nlohmann::json::object();
  detail::JsonWriter w{j};
  const_cast<T&>(s).visit(w);  // JsonWriter only reads fields
  return j;
}

// Overwrites the fields present in `j` (strict like TOML: unknown keys and wrong types throw
// ConfigError prefixed by `ctx`), then validates.
template <class T>
void settings_from_json(const nlohmann::json& j, T& out, const SettingsContext& ctx) {
  if (!j.is_object())
    throw_config_error(ctx.prefix("") + "settings must be an object (got " + detail::value_text(j) +
                       ")");
  detail::read_struct(j, out, ctx);
}
template <class T>
T settings_from_json(const nlohmann::json& j, const SettingsContext& ctx) {
  T out;
  settings_from_json(j, out, ctx);
  return out;
}

// ---- TOML ----

// TOML text of `s` under the header [table] ("" = top-level keys, no header), fields in visit()
// order, nested structs as [table.sub] sections. Parses back to the same values.
template <class T>
std::string settings_to_toml(const T& s, std::string_view table = "") {
  std::string text;
  if (!table.empty()) text += "[" + std::string(table) + "]\n";
  detail::TomlWriter own{text, std::string(table), false};
  const_cast<T&>(s).visit(own);  // TomlWriter only reads fields
  detail::TomlWriter sub{text, std::string(table), true};
  const_cast<T&>(s).visit(sub);
  return text;
}

// Binds table [section] (dotted path; "" = top level) of `root` onto `out`: keys present
// overwrite, others keep `out`'s values; an absent section leaves `out` as is. Then validates.
// `file` is the name used in messages.
template <class T>
void load_settings(const toml::table& root, std::string_view section, T& out,
                   const std::string& file,
                   const std::map<std::string, std::string>* origins = nullptr) {
  SettingsContext ctx{file, std::string(section), origins};
  if (const toml::table* t = detail::find_table(root, section, ctx))
    detail::read_struct(detail::toml_to_json(*t, ctx), out, ctx);
  else
    detail::validate_all(out, ctx);
}
template <class T>
T load_settings(const toml::table& root, std::string_view section, const std::string& file) {
  T out;
  load_settings(root, section, out, file);
  return out;
}

// Runs the validate() members (nested first) of settings built in code.
template <class T>
void validate_settings(const T& s, const SettingsContext& ctx) {
  detail::validate_all(s, ctx);
}

template <class T>
std::vector<std::string> settings_keys() {
  return detail::keys_of(T{});
}

// Applies one `--set` assignment to `root`: "dqn.batch_size=32", "dqn.hidden=[256, 256]",
// "dqn.activation=relu" (a value that is not TOML but a bare word is taken as a string).
// Creates missing tables on the way. Throws ConfigError naming the assignment when it is
// malformed (no '=', bad key, value that is not TOML) or a key on the way is not a table.
// Returns the dotted key that was set; appends the dotted names of tables it had to create to
// `created` when given.
std::string apply_override(toml::table& root, std::string_view assignment,
                           std::vector<std::string>* created = nullptr);

// Reads a TOML file: IoError when it cannot be read, ConfigError "file:line:col: …" when it is
// not valid TOML.
toml::table parse_toml_file(const std::filesystem::path& path);

// A TOML configuration document with `--set` overrides applied, remembering which keys came
// from the command line so messages name "--set" instead of the file for those.
class ConfigFile {
 public:
  ConfigFile() = default;  // empty document: every section takes its defaults
  static ConfigFile load(const std::filesystem::path& path);
  static ConfigFile parse(std::string_view text, std::string name);  // `name` shown in messages

  void set(std::string_view assignment);  // see apply_override
  void set_all(const std::vector<std::string>& assignments);

  // Section [path] bound onto T's defaults (or onto `out`), validated.
  template <class T>
  T section(std::string_view path) const {
    T out;
    section(path, out);
    return out;
  }
  template <class T>
  void section(std::string_view path, T& out) const {
    load_settings(root_, path, out, name_, &origins_);
  }
  bool has(std::string_view path) const;
  // The context of table `table` of this document: messages name "--set" for overridden keys.
  SettingsContext context(std::string_view table = "") const {
    return SettingsContext{name_, std::string(table), &origins_};
  }
  // Throws ConfigError naming the first top-level key not in `known` (e.g. a misspelt [dqnn]).
  void check_top_level(const std::vector<std::string>& known) const;

  const toml::table& table() const { return root_; }
  const std::string& name() const { return name_; }

 private:
  std::string name_ = "(built-in defaults)";
  toml::table root_;
  std::map<std::string, std::string> origins_;
};

// Loads section [section] of a TOML file with overrides applied (a missing file is an error).
template <class T>
T load_settings(const std::filesystem::path& file, std::string_view section,
                const std::vector<std::string>& overrides = {}) {
  ConfigFile doc = ConfigFile::load(file);
  doc.set_all(overrides);
  return doc.section<T>(section);
}

// ---- implementation of the templates above ----

template <class V>
void SettingsContext::require(bool ok, std::string_view key, std::string_view rule,
                              const V& got) const {
  if (ok) return;
  std::string text;
  if constexpr (detail::Visitable<V>)
    text = detail::value_text(settings_to_json(got));
  else
    text = detail::value_text(detail::write_value(got));
  fail(key, "must be " + std::string(rule) + " (got " + text + ")");
}

template <class F>
void detail::JsonWriter::operator()(std::string_view key, F& field, const Limit&) {
  if constexpr (Visitable<F>)
    out[std::string(key)] = settings_to_json(field);
  else
    out[std::string(key)] = write_value(field);
}

template <class F>
void detail::TomlWriter::operator()(std::string_view key, F& field, const Limit&) {
  if constexpr (Visitable<F>) {
    if (!subtables) return;
    std::string path = table.empty() ? toml_key(key) : table + "." + toml_key(key);
    text += "\n" + settings_to_toml(field, path);
  } else {
    if (subtables) return;
    if constexpr (std::is_same_v<F, int>)
      text += toml_key(key) + " = " + toml_value(static_cast<int64_t>(field)) + "\n";
    else if constexpr (SettingEnum<F>)
      text += toml_key(key) + " = " + toml_value(std::string(setting_name(field))) + "\n";
    else
      text += toml_key(key) + " = " + toml_value(field) + "\n";
  }
}

}  // namespace gairl
