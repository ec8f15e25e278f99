// A Scene from its JSON form (Scene::to_json's inverse): a Python environment's scene()
// (docs/python.md) drawn by the live page and render().
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "gairl/envs/scene.h"

namespace gairl {

// "view" and "shapes" required; "background", and a shape's "radius", "width", "fill", "stroke",
// "label" optional; colours have 3 or 4 channels in 0 … 1. ConfigError naming `what` and the
// field for anything else.
Scene scene_from_json(const nlohmann::json& j, const std::string& what);

}  // namespace gairl
