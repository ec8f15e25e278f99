// 2-D drawing primitives in world units: what the web page and any offline renderer draw. All six
// tasks are planar (x horizontal, y up), so a scene describes a frame exactly.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace gairl {

struct Color {
  float r = 0, g = 0, b = 0, a = 1;  // 0 … 1
};

// An opaque colour from 0–255 channels (the values Gymnasium's renderers use).
inline Color rgb(int r, int g, int b) { return {r / 255.f, g / 255.f, b / 255.f, 1.f}; }

struct Shape {
  enum class Kind { kPolygon, kCapsule, kCircle, kLine };
  Kind kind = Kind::kPolygon;
  // Polygon: closed outline; Line: polyline; Capsule: the two end points of the axis;
  // Circle: the centre.
  std::vector<std::array<float, 2>> points;
  float radius = 0;  // Capsule and Circle
  float width = 0;   // stroke width for Line (and outlines), world units
  Color fill;        // Polygon, Capsule, Circle
  Color stroke{0, 0, 0, 0};
  std::string label;  // optional, e.g. "pole", "leg_left"
};

struct Scene {
  // The view box in world units: what the viewer should show.
  float xmin = -1, xmax = 1, ymin = -1, ymax = 1;
  Color background{1, 1, 1, 1};
  std::vector<Shape> shapes;

  Shape& polygon(std::vector<std::array<float, 2>> pts, Color fill, std::string label = "");
  Shape& capsule(std::array<float, 2> a, std::array<float, 2> b, float radius, Color fill,
                 std::string label = "");
  Shape& circle(std::array<float, 2> c, float radius, Color fill, std::string label = "");
  Shape& line(std::vector<std::array<float, 2>> pts, float width, Color stroke,
              std::string label = "");

  // {"view": [xmin, xmax, ymin, ymax], "background": [r,g,b,a], "shapes": [{"kind": "polygon",
  //  "points": [[x,y],…], "radius": r, "width": w, "fill": [r,g,b,a], "stroke": [...], "label"}]}
  nlohmann::json to_json() const;
};

}  // namespace gairl
