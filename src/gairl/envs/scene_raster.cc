// The scene rasteriser: every primitive is an inside-test at pixel centres over its bounding box.
#include "gairl/envs/scene_raster.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "gairl/core/error.h"

namespace gairl {
namespace {

using RasterPoint = std::array<float, 2>;

bool raster_visible(const Color& c) { return c.a > 0; }

// Squared distance from p to the segment a-b.
float segment_distance2(RasterPoint p, RasterPoint a, RasterPoint b) {
  const float dx = b[0] - a[0], dy = b[1] - a[1];
  const float len2 = dx * dx + dy * dy;
  float t = len2 > 0 ? ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2 : 0.f;
  t = std::clamp(t, 0.f, 1.f);
  const float ex = p[0] - (a[0] + t * dx), ey = p[1] - (a[1] + t * dy);
  return ex * ex + ey * ey;
}

// The picture being drawn, its clip rectangle (the view box, in pixels) and the world -> pixel map.
class RasterCanvas {
 public:
  RasterCanvas(const Scene& sc, RgbImage* img) : img_(img) {
    const float vw = sc.xmax - sc.xmin, vh = sc.ymax - sc.ymin;
    s_ = vw > 0 && vh > 0 ? std::min(img->width / vw, img->height / vh) : 0.f;
    ox_ = (img->width - vw * s_) / 2;
    oy_ = (img->height - vh * s_) / 2;
    xmin_ = sc.xmin;
    ymax_ = sc.ymax;
    clip_ = {ox_, oy_, ox_ + vw * s_, oy_ + vh * s_};
  }
  float scale() const { return s_; }
  bool empty_view() const { return !(s_ > 0) || !std::isfinite(s_); }
  RasterPoint to_pixels(RasterPoint w) const {
    return {ox_ + (w[0] - xmin_) * s_, oy_ + (ymax_ - w[1]) * s_};
  }

  // Blends `c` into every pixel of the rectangle [x0, x1] x [y0, y1] (pixels) whose centre passes `inside` and lies in the clip rectangle.
  template <class Inside>
  void fill(float x0, float y0, float x1, float y1, const Color& c, Inside&& inside) {
    if (!raster_visible(c)) return;
    x0 = std::max(x0, clip_[0]);
    y0 = std::max(y0, clip_[1]);
    x1 = std::min(x1, clip_[2]);
    y1 = std::min(y1, clip_[3]);
    if (!(x0 <= x1 && y0 <= y1)) return;
    const int c0 = std::max(0, static_cast<int>(std::floor(x0 - 0.5f)));
    const int c1 = std::min(img_->width - 1, static_cast<int>(std::ceil(x1)));
    const int r0 = std::max(0, static_cast<int>(std::floor(y0 - 0.5f)));
    const int r1 = std::min(img_->height - 1, static_cast<int>(std::ceil(y1)));
    const float a = std::clamp(c.a, 0.f, 1.f);
    const float rgb[3] = {std::clamp(c.r, 0.f, 1.f) * 255.f, std::clamp(c.g, 0.f, 1.f) * 255.f,
                          std::clamp(c.b, 0.f, 1.f) * 255.f};
    const uint8_t opaque[3] = {static_cast<uint8_t>(std::lround(rgb[0])),
                               static_cast<uint8_t>(std::lround(rgb[1])),
                               static_cast<uint8_t>(std::lround(rgb[2]))};
    for (int y = r0; y <= r1; ++y) {
      const float py = y + 0.5f;
      if (py < clip_[1] || py > clip_[3]) continue;
      for (int x = c0; x <= c1; ++x) {
        const float px = x + 0.5f;
        if (px < clip_[0] || px > clip_[2] || !inside(RasterPoint{px, py})) continue;
        uint8_t* p = img_->pixels.data() + (static_cast<size_t>(y) * img_->width + x) * 3;
        if (a >= 1) {  // the common case: no blending
          p[0] = opaque[0];
          p[1] = opaque[1];
          p[2] = opaque[2];
          continue;
        }
        for (int k = 0; k < 3; ++k)
          p[k] = static_cast<uint8_t>(std::lround(rgb[k] * a + p[k] * (1 - a)));
      }
    }
  }

  // Pixels within `half` of the polyline `pts` (closed: back to the first point as well).
  void stroke(const std::vector<RasterPoint>& pts, bool closed, float half, const Color& c) {
    if (pts.empty()) return;
    const auto [lo, hi] = bounds(pts, half);
    const size_t n = pts.size(), segments = closed ? n : n - 1;
    const float h2 = half * half;
    fill(lo[0], lo[1], hi[0], hi[1], c, [&](RasterPoint p) {
      if (segments == 0) return segment_distance2(p, pts[0], pts[0]) <= h2;
      for (size_t i = 0; i < segments; ++i)
        if (segment_distance2(p, pts[i], pts[(i + 1) % n]) <= h2) return true;
      return false;
    });
  }

  // The inside of the closed outline `pts` (even-odd rule, as a canvas fill of a simple polygon).
  void polygon(const std::vector<RasterPoint>& pts, const Color& c) {
    const auto [lo, hi] = bounds(pts, 0);
    fill(lo[0], lo[1], hi[0], hi[1], c, [&](RasterPoint p) {
      bool in = false;
      for (size_t i = 0, j = pts.size() - 1; i < pts.size(); j = i++) {
        const RasterPoint &a = pts[i], &b = pts[j];
        if ((a[1] > p[1]) != (b[1] > p[1]) &&
            p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0])
          in = !in;
      }
      return in;
    });
  }

  // Pixels whose distance d from `centre` has lo <= d <= hi.
  void ring(RasterPoint centre, float lo, float hi, const Color& c) {
    fill(centre[0] - hi, centre[1] - hi, centre[0] + hi, centre[1] + hi, c, [&](RasterPoint p) {
      const float d = std::sqrt(segment_distance2(p, centre, centre));
      return d >= lo && d <= hi;
    });
  }

 private:
  static std::array<RasterPoint, 2> bounds(const std::vector<RasterPoint>& pts, float pad) {
    RasterPoint lo = pts[0], hi = pts[0];
    for (const RasterPoint& p : pts)
      for (int k = 0; k < 2; ++k) {
        lo[k] = std::min(lo[k], p[k]);
        hi[k] = std::max(hi[k], p[k]);
      }
    return {RasterPoint{lo[0] - pad, lo[1] - pad}, RasterPoint{hi[0] + pad, hi[1] + pad}};
  }

  RgbImage* img_;
  float s_ = 0, ox_ = 0, oy_ = 0, xmin_ = 0, ymax_ = 0;
  std::array<float, 4> clip_{};  // x0, y0, x1, y1 in pixels
};

void draw_raster_shape(RasterCanvas& cv, const Shape& sh) {
  std::vector<RasterPoint> pts;
  pts.reserve(sh.points.size());
  for (const auto& p : sh.points) pts.push_back(cv.to_pixels(p));
  const float lw = std::max(1.f, sh.width * cv.scale());
  switch (sh.kind) {
    case Shape::Kind::kPolygon:
      if (pts.size() < 2) return;
      cv.polygon(pts, sh.fill);
      if (raster_visible(sh.stroke)) cv.stroke(pts, true, lw / 2, sh.stroke);
      return;
    case Shape::Kind::kCapsule: {
      if (pts.size() < 2) return;
      const std::vector<RasterPoint> axis(pts.begin(), pts.begin() + 2);
      const float r = std::max(1.f, sh.radius * cv.scale());
      if (raster_visible(sh.stroke)) cv.stroke(axis, false, r + lw, sh.stroke);
      cv.stroke(axis, false, r, sh.fill);
      return;
    }
    case Shape::Kind::kCircle: {
      if (pts.empty()) return;
      const float r = std::max(1.f, sh.radius * cv.scale());
      cv.ring(pts[0], 0, r, sh.fill);
      if (raster_visible(sh.stroke)) cv.ring(pts[0], r - lw / 2, r + lw / 2, sh.stroke);
      return;
    }
    case Shape::Kind::kLine:
      if (pts.size() < 2) return;
      cv.stroke(pts, false, lw / 2, raster_visible(sh.stroke) ? sh.stroke : sh.fill);
      return;
  }
}

}  // namespace

RgbImage rasterize_scene(const Scene& scene, int width, int height) {
  constexpr int kMaxSide = 8192;
  if (width < 1 || width > kMaxSide || height < 1 || height > kMaxSide)
    throw ConfigError(fmt::format("render size: width and height must be in [1, {}], got {} x {}",
                                  kMaxSide, width, height));
  RgbImage img;
  img.width = width;
  img.height = height;
  img.pixels.resize(static_cast<size_t>(width) * height * 3);
  for (size_t i = 0; i < img.pixels.size(); i += 3) {  // the page's margin grey, #e9ecf0
    img.pixels[i] = 0xe9;
    img.pixels[i + 1] = 0xec;
    img.pixels[i + 2] = 0xf0;
  }
  RasterCanvas cv(scene, &img);
  if (cv.empty_view()) return img;
  cv.fill(0, 0, static_cast<float>(width), static_cast<float>(height), scene.background,
          [](RasterPoint) { return true; });
  for (const Shape& sh : scene.shapes) draw_raster_shape(cv, sh);
  return img;
}

}  // namespace gairl
