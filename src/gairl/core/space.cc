// Spaces: construction, membership checks with actionable errors, and Minari-style JSON.
#include "gairl/core/space.h"

#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"

namespace gairl {
namespace {

std::string fmt_float(float v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{}", v);
}

std::string bounds_text(const Vec& v) {
  if (v.size() == 0) return "[]";
  bool uniform = (v.array() == v(0)).all();
  if (uniform) return fmt_float(v(0));
  std::string s = "[";
  for (int i = 0; i < v.size(); ++i) s += (i ? ", " : "") + fmt_float(v(i));
  return s + "]";
}

nlohmann::json bounds_json(const Vec& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) {
    if (std::isinf(v(i)))
      a.push_back(v(i) > 0 ? "inf" : "-inf");
    else
      a.push_back(v(i));
  }
  return a;
}

Vec bounds_from_json(const nlohmann::json& a, const char* field) {
  if (!a.is_array()) throw IoError(fmt::format("space field '{}' must be an array", field));
  Vec v(static_cast<int>(a.size()));
  for (size_t i = 0; i < a.size(); ++i) {
    const auto& e = a[i];
    if (e.is_number()) {
      v(static_cast<int>(i)) = e.get<float>();
    } else if (e.is_string() && (e == "inf" || e == "-inf")) {
      v(static_cast<int>(i)) = (e == "inf" ? 1.f : -1.f) * std::numeric_limits<float>::infinity();
    } else {
      throw IoError(fmt::format("space field '{}[{}]' must be a number, 'inf' or '-inf' (got {})",
                                field, i, json_excerpt(e)));
    }
  }
  return v;
}

}  // namespace

std::string Action::describe() const {
  if (values.size() == 0) return std::to_string(index);
  std::string s = "[";
  for (int i = 0; i < values.size(); ++i) s += (i ? ", " : "") + fmt::format("{}", values(i));
  return s + "]";
}

Space Space::discrete(int n) {
  if (n <= 0) throw ConfigError(fmt::format("Discrete space needs n > 0 (got {})", n));
  Space s;
  s.kind_ = Kind::kDiscrete;
  s.n_ = n;
  return s;
}

Space Space::box(Vec low, Vec high) {
  if (low.size() != high.size() || low.size() == 0)
    throw ShapeError(fmt::format("Box bounds must have the same non-zero length (low {}, high {})",
                                 low.size(), high.size()));
  Space s;
  s.kind_ = Kind::kBox;
  s.low_ = std::move(low);
  s.high_ = std::move(high);
  return s;
}

Space Space::box(int dim, float low, float high) {
  return box(Vec::Constant(dim, low), Vec::Constant(dim, high));
}

int Space::dim() const { return is_discrete() ? 1 : static_cast<int>(low_.size()); }
int Space::flat_dim() const { return is_discrete() ? n_ : static_cast<int>(low_.size()); }

void Space::encode(const Action& a, float* out) const {
  if (is_discrete()) {
    for (int i = 0; i < n_; ++i) out[i] = 0.f;
    if (a.index >= 0 && a.index < n_) out[a.index] = 1.f;
    return;
  }
  for (int i = 0; i < a.values.size() && i < low_.size(); ++i) out[i] = a.values(i);
}

Vec Space::encode(const Action& a) const {
  Vec v(flat_dim());
  encode(a, v.data());
  return v;
}

Action Space::decode(const float* flat) const {
  if (is_discrete()) {
    int best = 0;
    for (int i = 1; i < n_; ++i)
      if (flat[i] > flat[best]) best = i;
    return Action::discrete(best);
  }
  return Action::box(Eigen::Map<const Vec>(flat, low_.size()));
}

bool Space::contains(const Action& a) const {
  if (is_discrete()) return a.values.size() == 0 && a.index >= 0 && a.index < n_;
  if (a.values.size() != low_.size()) return false;
  for (int i = 0; i < a.values.size(); ++i) {
    float v = a.values(i);
    if (!std::isfinite(v) || v < low_(i) || v > high_(i)) return false;
  }
  return true;
}

void Space::check(const Action& a, const std::string& what) const {
  if (is_discrete()) {
    if (a.values.size() != 0)
      throw InvalidAction(fmt::format("{}: expected an integer in {} (got a vector of {} values)",
                                      what, describe(), a.values.size()));
    if (a.index < 0 || a.index >= n_)
      throw InvalidAction(
          fmt::format("{}: index {} is outside {} (expected 0 … {})", what, a.index, describe(),
                      n_ - 1));
    return;
  }
  if (a.values.size() != low_.size())
    throw InvalidAction(fmt::format("{}: expected {} values for {} (got {})", what, low_.size(),
                                    describe(), a.values.size()));
  for (int i = 0; i < a.values.size(); ++i) {
    if (!std::isfinite(a.values(i)))
      throw InvalidAction(
          fmt::format("{}: value {} is {} (expected a finite number)", what, i,
                      std::isnan(a.values(i)) ? "NaN" : fmt_float(a.values(i))));
  }
}

std::string Space::describe() const {
  if (is_discrete()) return fmt::format("Discrete({})", n_);
  return fmt::format("Box({}, {}, ({},), float32)", bounds_text(low_), bounds_text(high_),
                     low_.size());
}

nlohmann::json Space::to_json() const {
  if (is_discrete()) return {{"type", "Discrete"}, {"dtype", "int64"}, {"start", 0}, {"n", n_}};
  return {{"type", "Box"},
          {"dtype", "float32"},
          {"shape", {low_.size()}},
          {"low", bounds_json(low_)},
          {"high", bounds_json(high_)}};
}

Space Space::from_json(const nlohmann::json& j) {
  if (!j.is_object() || !j.contains("type") || !j["type"].is_string())
    throw IoError("space must be an object with a string 'type' (\"Box\" or \"Discrete\")");
  const std::string type = j["type"];
  if (type == "Discrete") {
    if (!j.contains("n") || !j["n"].is_number_integer())
      throw IoError("Discrete space needs an integer 'n'");
    return discrete(j["n"].get<int>());
  }
  if (type == "Box") {
    if (!j.contains("low") || !j.contains("high")) throw IoError("Box space needs 'low' and 'high'");
    return box(bounds_from_json(j["low"], "low"), bounds_from_json(j["high"], "high"));
  }
  throw IoError(fmt::format("unknown space type '{}' (expected \"Box\" or \"Discrete\")", type));
}

bool Space::operator==(const Space& o) const {
  if (kind_ != o.kind_) return false;
  if (is_discrete()) return n_ == o.n_;
  if (low_.size() != o.low_.size()) return false;
  auto same = [](const Vec& a, const Vec& b) {
    for (int i = 0; i < a.size(); ++i)
      if (!(a(i) == b(i))) return false;
    return true;
  };
  return same(low_, o.low_) && same(high_, o.high_);
}

}  // namespace gairl
