// A scene (scene.h) drawn into an RGB picture in memory, as the live page draws it on its canvas
// (web/scene.js): what render_mode="rgb_array" returns from Python, and for recording videos.
#pragma once

#include <cstdint>
#include <vector>

#include "gairl/envs/scene.h"

namespace gairl {

// height rows of width pixels, 3 bytes (R, G, B) each, row 0 at the top.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> pixels;  // height * width * 3
};

// The page's drawing: the view box fitted into width x height with its aspect ratio kept and
// centred (the margin grey #e9ecf0), y up, the shapes in order, clipped to the view, colours
// blended by their alpha. A pixel is covered when its centre is inside a shape (no
// anti-aliasing), so the same scene always gives the same bytes. Strokes are at least 1 px wide
// and radii at least 1 px, as on the page. ConfigError unless 1 <= width, height <= 8192.
RgbImage rasterize_scene(const Scene& scene, int width, int height);

}  // namespace gairl
