// Pictures on the live page: an environment that shows itself as RGB frames (a Python
// environment's render(), docs/python.md) in place of drawing primitives. Bounded: a frame is
// downscaled until its longer side is at most kFrameImageMaxSide pixels and refused above
// kFrameImageLimit; the page receives it as a PNG (8-bit RGB, zlib) in the frame's scene.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "gairl/envs/env.h"
#include "gairl/envs/scene_raster.h"

namespace gairl {

inline constexpr int kFrameImageMaxSide = 256;  // px: larger frames are downscaled to fit
inline constexpr int kFrameImageLimit = 4096;   // px: a frame with a longer side is refused

// An Env that is shown by pictures: the live page asks it for one per frame shown.
class FramePicture {
 public:
  virtual ~FramePicture() = default;
  // The picture of the current state; nullopt: none (the page draws scene()). Called on the
  // thread that shows the step. ConfigError for a picture that cannot be had.
  virtual std::optional<RgbImage> frame_picture() const = 0;
};

// The frame message's "scene" of `env` after a step: its picture when it is a FramePicture
// that has one (frame_image_scene_json), else Env::scene()'s JSON.
nlohmann::json frame_scene_json(const Env& env);

// `img` shrunk by the smallest integer factor k that brings both sides to at most
// kFrameImageMaxSide: each pixel the rounded mean of a k x k block (blocks cut by the right or
// bottom edge average what they hold). Unchanged when it fits already.
RgbImage fit_frame_image(RgbImage img);

// The scene of a picture: {"view": [0, w, 0, h], "background": white, "shapes": [], "image":
// {"width": w, "height": h, "png": base64}} of the fitted picture. ConfigError naming `what`
// unless 1 <= width, height <= kFrameImageLimit and pixels holds width * height * 3 bytes.
nlohmann::json frame_image_scene_json(RgbImage img, const std::string& what);

// The PNG file of `img`: 8-bit RGB, no interlacing, filter type 0 on every row, one IDAT chunk.
std::string png_bytes(const RgbImage& img);
// Standard base64 (RFC 4648, with '=' padding).
std::string base64_text(std::string_view bytes);

}  // namespace gairl
