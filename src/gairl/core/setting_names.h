// Enum settings: a setting that takes one of a few names ("huber" or "mse") is an enum in C++,
// parsed once when the settings are loaded. This header is light so that every settings
// struct's header can declare its enums' names; settings.h binds them.
//
// An enum becomes a setting by a function `setting_names(E)`, found by argument-dependent lookup
// (declare it in the enum's namespace), that lists every enumerator with its name in the files:
//
//   enum class DqnLoss { kHuber, kMse };
//   inline SettingNames<DqnLoss> setting_names(DqnLoss) {
//     static constexpr SettingName<DqnLoss> names[] = {{DqnLoss::kHuber, "huber"},
//                                                      {DqnLoss::kMse, "mse"}};
//     return names;
//   }
//
// TOML, JSON and `--set` give the name; an unknown one is a ConfigError naming the key and the
// allowed names. settings_to_json / settings_to_toml write the name, so files written before a
// string setting became an enum read back the same. An enum setting also converts to JSON as
// its name (nlohmann's adl_serializer), e.g. `summary["source"] = config.source`.
#pragma once

#include <concepts>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace gairl {

template <class E>
struct SettingName {
  E value;
  std::string_view name;
};
template <class E>
using SettingNames = std::span<const SettingName<E>>;

template <class E>
concept SettingEnum = std::is_enum_v<E> && requires(E e) {
  { setting_names(e) } -> std::convertible_to<SettingNames<E>>;
};

// The name of `value` in the files ("huber").
template <SettingEnum E>
std::string_view setting_name(E value) {
  for (const SettingName<E>& n : setting_names(E{}))
    if (n.value == value) return n.name;
  throw std::logic_error("setting enum value without a name in its setting_names()");
}

// The enumerator named `name`; nullopt for another name.
template <SettingEnum E>
std::optional<E> setting_from_name(std::string_view name) {
  for (const SettingName<E>& n : setting_names(E{}))
    if (n.name == name) return n.value;
  return std::nullopt;
}

template <SettingEnum E>
std::vector<std::string_view> setting_name_list() {
  std::vector<std::string_view> out;
  for (const SettingName<E>& n : setting_names(E{})) out.push_back(n.name);
  return out;
}

// `"a" or "b"`, `"a", "b" or "c"`: the allowed names, for messages.
std::string setting_names_text(const std::vector<std::string_view>& names);

// `must be "a" or "b" (got "x"; did you mean "a"?)`: the message for a value `got` (its text as
// written, e.g. "\"x\"" or "3") that is not one of `names`; `typed` is the name given, if a string.
std::string unknown_setting_name_message(const std::vector<std::string_view>& names,
                                         const std::string& got, std::string_view typed);

// For code outside the binder (command-line flags, older files): the enumerator named `name`,
// else ConfigError "<what> must be "a" or "b" (got "x")".
[[noreturn]] void throw_unknown_setting_name(std::string_view what,
                                             const std::vector<std::string_view>& names,
                                             std::string_view name);
template <SettingEnum E>
E parse_setting_name(std::string_view name, std::string_view what) {
  if (std::optional<E> v = setting_from_name<E>(name)) return *v;
  throw_unknown_setting_name(what, setting_name_list<E>(), name);
}

}  // namespace gairl

// JSON of an enum setting is its name (`json j = DqnLoss::kMse` is "mse", not 1), whatever the
// enum's namespace. There is no conversion back: the settings binder reads names (with messages).
template <gairl::SettingEnum E>
struct nlohmann::adl_serializer<E, void> {
  template <class Json>
  static void to_json(Json& j, E value) {
    j = std::string(gairl::setting_name(value));
  }
};
