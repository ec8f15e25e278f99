// The Python module _gairl: render_mode="rgb_array", an environment's scene (what the live page
// draws) rasterised in C++ (envs/scene_raster.h) into an (H, W, 3) uint8 array.
#include <cstring>

#include "gairl/envs/env.h"
#include "gairl/envs/scene_raster.h"
#include "python/bindings.h"

namespace gairl::py_bind {

py::array_t<uint8_t> render_rgb(const Env& env, int width, int height) {
  const Scene scene = env.scene();
  RgbImage img;
  {
    py::gil_scoped_release nogil;
    img = rasterize_scene(scene, width, height);
  }
  py::array_t<uint8_t> out({static_cast<py::ssize_t>(height), static_cast<py::ssize_t>(width),
                            static_cast<py::ssize_t>(3)});
  std::memcpy(out.mutable_data(), img.pixels.data(), img.pixels.size());
  return out;
}

}  // namespace gairl::py_bind
