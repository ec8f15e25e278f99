// Scene builders and JSON form.
#include "gairl/envs/scene.h"

#include <fmt/format.h>

#include <cmath>

#include "gairl/core/error.h"
#include "gairl/envs/scene_json.h"

namespace gairl {
namespace {
nlohmann::json color_json(const Color& c) { return {c.r, c.g, c.b, c.a}; }
const char* kind_name(Shape::Kind k) {
  switch (k) {
    case Shape::Kind::kPolygon: return "polygon";
    case Shape::Kind::kCapsule: return "capsule";
    case Shape::Kind::kCircle: return "circle";
    case Shape::Kind::kLine: return "line";
  }
  return "polygon";
}

// The finite number `v` (`where` names it in errors).
float scene_number(const nlohmann::json& v, const std::string& where) {
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    throw ConfigError(fmt::format("{}: expected a finite number, got {}", where, v.dump()));
  return v.get<float>();
}

Color scene_color(const nlohmann::json& v, const std::string& where) {
  if (!v.is_array() || (v.size() != 3 && v.size() != 4))
    throw ConfigError(fmt::format(
        "{}: expected a colour [r, g, b] or [r, g, b, a] in 0 … 1, got {}", where, v.dump()));
  float c[4] = {0, 0, 0, 1};
  for (size_t i = 0; i < v.size(); ++i) {
    c[i] = scene_number(v[i], fmt::format("{}[{}]", where, i));
    if (c[i] < 0 || c[i] > 1)
      throw ConfigError(fmt::format("{}[{}]: expected a value in 0 … 1, got {}", where, i, c[i]));
  }
  return {c[0], c[1], c[2], c[3]};
}

Shape scene_shape(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw ConfigError(where + ": expected an object {\"kind\", \"points\", …}");
  Shape s;
  const std::string kind = j.value("kind", std::string());
  const Shape::Kind kinds[] = {Shape::Kind::kPolygon, Shape::Kind::kCapsule, Shape::Kind::kCircle,
                               Shape::Kind::kLine};
  bool known = false;
  for (Shape::Kind k : kinds) {
    if (kind != kind_name(k)) continue;
    s.kind = k;
    known = true;
  }
  if (!known)
    throw ConfigError(fmt::format("{}.kind: expected polygon, capsule, circle or line, got {}",
                                  where, j.contains("kind") ? j["kind"].dump() : "nothing"));
  const auto pts = j.find("points");
  const size_t need = s.kind == Shape::Kind::kCircle ? 1 : s.kind == Shape::Kind::kPolygon ? 3 : 2;
  if (pts == j.end() || !pts->is_array() || pts->size() < need ||
      (s.kind == Shape::Kind::kCapsule && pts->size() != 2))
    throw ConfigError(fmt::format("{}.points: a {} needs {}{} [x, y] points", where, kind,
                                  s.kind == Shape::Kind::kCapsule ? "exactly " : "at least ",
                                  need));
  for (size_t i = 0; i < pts->size(); ++i) {
    const auto& p = (*pts)[i];
    const std::string at = fmt::format("{}.points[{}]", where, i);
    if (!p.is_array() || p.size() != 2) throw ConfigError(at + ": expected [x, y]");
    s.points.push_back({scene_number(p[0], at), scene_number(p[1], at)});
  }
  if (j.contains("radius")) s.radius = scene_number(j["radius"], where + ".radius");
  if (j.contains("width")) s.width = scene_number(j["width"], where + ".width");
  if (j.contains("fill")) s.fill = scene_color(j["fill"], where + ".fill");
  if (j.contains("stroke")) s.stroke = scene_color(j["stroke"], where + ".stroke");
  if (j.contains("label")) {
    if (!j["label"].is_string()) throw ConfigError(where + ".label: expected a string");
    s.label = j["label"].get<std::string>();
  }
  return s;
}
}  // namespace

Shape& Scene::polygon(std::vector<std::array<float, 2>> pts, Color fill, std::string label) {
  Shape s;
  s.kind = Shape::Kind::kPolygon;
  s.points = std::move(pts);
  s.fill = fill;
  s.label = std::move(label);
  shapes.push_back(std::move(s));
  return shapes.back();
}

Shape& Scene::capsule(std::array<float, 2> a, std::array<float, 2> b, float radius, Color fill,
                      std::string label) {
  Shape s;
  s.kind = Shape::Kind::kCapsule;
  s.points = {a, b};
  s.radius = radius;
  s.fill = fill;
  s.label = std::move(label);
  shapes.push_back(std::move(s));
  return shapes.back();
}

Shape& Scene::circle(std::array<float, 2> c, float radius, Color fill, std::string label) {
  Shape s;
  s.kind = Shape::Kind::kCircle;
  s.points = {c};
  s.radius = radius;
  s.fill = fill;
  s.label = std::move(label);
  shapes.push_back(std::move(s));
  return shapes.back();
}

Shape& Scene::line(std::vector<std::array<float, 2>> pts, float width, Color stroke,
                   std::string label) {
  Shape s;
  s.kind = Shape::Kind::kLine;
  s.points = std::move(pts);
  s.width = width;
  s.stroke = stroke;
  s.label = std::move(label);
  shapes.push_back(std::move(s));
  return shapes.back();
}

nlohmann::json Scene::to_json() const {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& s : shapes) {
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& p : s.points) pts.push_back({p[0], p[1]});
    nlohmann::json j = {{"kind", kind_name(s.kind)}, {"points", pts}};
    if (s.radius > 0) j["radius"] = s.radius;
    if (s.width > 0) j["width"] = s.width;
    if (s.kind != Shape::Kind::kLine) j["fill"] = color_json(s.fill);
    if (s.stroke.a > 0) j["stroke"] = color_json(s.stroke);
    if (!s.label.empty()) j["label"] = s.label;
    arr.push_back(std::move(j));
  }
  return {{"view", {xmin, xmax, ymin, ymax}}, {"background", color_json(background)},
          {"shapes", arr}};
}

Scene scene_from_json(const nlohmann::json& j, const std::string& what) {
  if (!j.is_object() || !j.contains("view") || !j.contains("shapes"))
    throw ConfigError(what + ": expected {\"view\": [xmin, xmax, ymin, ymax], \"shapes\": […]}");
  const auto& v = j["view"];
  if (!v.is_array() || v.size() != 4)
    throw ConfigError(what + ".view: expected [xmin, xmax, ymin, ymax]");
  Scene sc;
  float* box[4] = {&sc.xmin, &sc.xmax, &sc.ymin, &sc.ymax};
  for (size_t i = 0; i < 4; ++i) *box[i] = scene_number(v[i], fmt::format("{}.view[{}]", what, i));
  if (!(sc.xmin < sc.xmax && sc.ymin < sc.ymax))
    throw ConfigError(what + ".view: expected xmin < xmax and ymin < ymax");
  if (j.contains("background")) sc.background = scene_color(j["background"], what + ".background");
  if (!j["shapes"].is_array()) throw ConfigError(what + ".shapes: expected a list of shapes");
  for (size_t i = 0; i < j["shapes"].size(); ++i)
    sc.shapes.push_back(scene_shape(j["shapes"][i], fmt::format("{}.shapes[{}]", what, i)));
  return sc;
}

}  // namespace gairl
