// Limits of number settings: their text and the check that settings.h runs after every load.
#include "gairl/core/setting_limits.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>

#include "gairl/core/settings.h"

namespace gairl {

namespace {

// Integral bounds as integers (4096, not 4096.0 or 4.096e+03).
std::string limit_number(double v) {
  if (v == std::trunc(v) && std::abs(v) < 1e17) return fmt::format("{}", static_cast<int64_t>(v));
  return fmt::format("{}", v);
}

std::string non_finite_text(double v) { return std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf"; }

}  // namespace

std::string Limit::text() const {
  const bool lo = std::isfinite(min), hi = std::isfinite(max);
  if (lo && hi)
    return fmt::format("in {}{}, {}]", min_open ? "(" : "[", limit_number(min), limit_number(max));
  if (lo) return fmt::format("{} {}", min_open ? ">" : ">=", limit_number(min));
  if (hi) return fmt::format("<= {}", limit_number(max));
  return "a number";
}

namespace detail {

void check_limit(int64_t v, const Limit& limit, const SettingsContext& c, std::string_view k) {
  const double d = static_cast<double>(v);
  if (d < limit.min || (limit.min_open && d == limit.min) || d > limit.max)
    c.fail(k, fmt::format("must be {} (got {})", limit.text(), v));
}

void check_limit(double v, const Limit& limit, const SettingsContext& c, std::string_view k) {
  if (!std::isfinite(v)) {
    if (limit.non_finite) return;
    const bool unbounded = std::isinf(limit.min) && std::isinf(limit.max);
    c.fail(k, fmt::format("must be {} (got {})", unbounded ? "a finite number" : limit.text(),
                          non_finite_text(v)));
  }
  if (v < limit.min || (limit.min_open && v == limit.min) || v > limit.max)
    c.fail(k, fmt::format("must be {} (got {})", limit.text(), value_text(number_json(v))));
}

void check_limit(const std::vector<int>& v, const Limit& limit, const SettingsContext& c,
                 std::string_view k) {
  for (size_t i = 0; i < v.size(); ++i)
    check_limit(int64_t{v[i]}, limit, c, fmt::format("{}[{}]", k, i));
}

void check_limit(const std::vector<double>& v, const Limit& limit, const SettingsContext& c,
                 std::string_view k) {
  for (size_t i = 0; i < v.size(); ++i) check_limit(v[i], limit, c, fmt::format("{}[{}]", k, i));
}

}  // namespace detail

}  // namespace gairl
