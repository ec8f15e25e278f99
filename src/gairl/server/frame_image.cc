// Pictures on the live page: fitting a frame into the page's bound, PNG and base64 encoding.
#include "gairl/server/frame_image.h"

#include <fmt/format.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <utility>

#include "gairl/core/error.h"

namespace gairl {

namespace {

void png_put_u32(std::string& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8)
    out.push_back(static_cast<char>((v >> shift) & 0xff));
}

void png_put_chunk(std::string& out, const char* type, const std::string& data) {
  png_put_u32(out, static_cast<uint32_t>(data.size()));
  const size_t start = out.size();
  out.append(type, 4);
  out += data;
  const auto* p = reinterpret_cast<const Bytef*>(out.data() + start);
  png_put_u32(out, static_cast<uint32_t>(crc32(0L, p, static_cast<uInt>(out.size() - start))));
}

}  // namespace

RgbImage fit_frame_image(RgbImage img) {
  const int side = std::max(img.width, img.height);
  if (side <= kFrameImageMaxSide) return img;
  const int k = (side + kFrameImageMaxSide - 1) / kFrameImageMaxSide;
  RgbImage out;
  out.width = (img.width + k - 1) / k;
  out.height = (img.height + k - 1) / k;
  out.pixels.resize(static_cast<size_t>(out.width) * out.height * 3);
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      std::array<uint32_t, 3> sum{};
      uint32_t n = 0;
      for (int yy = y * k; yy < std::min(img.height, (y + 1) * k); ++yy)
        for (int xx = x * k; xx < std::min(img.width, (x + 1) * k); ++xx, ++n)
          for (int c = 0; c < 3; ++c)
            sum[c] += img.pixels[(static_cast<size_t>(yy) * img.width + xx) * 3 + c];
      for (int c = 0; c < 3; ++c)
        out.pixels[(static_cast<size_t>(y) * out.width + x) * 3 + c] =
            static_cast<uint8_t>((sum[c] + n / 2) / n);
    }
  }
  return out;
}

nlohmann::json frame_scene_json(const Env& env) {
  if (const auto* p = dynamic_cast<const FramePicture*>(&env))
    if (std::optional<RgbImage> img = p->frame_picture())
      return frame_image_scene_json(std::move(*img), env.id() + ": render()");
  return env.scene().to_json();
}

nlohmann::json frame_image_scene_json(RgbImage img, const std::string& what) {
  if (img.width < 1 || img.height < 1 || img.width > kFrameImageLimit ||
      img.height > kFrameImageLimit)
    throw ConfigError(
        fmt::format("{}: a frame of {} x {} pixels; expected 1 to {} on each side "
                    "(frames above {} px are downscaled for the page)",
                    what, img.height, img.width, kFrameImageLimit, kFrameImageMaxSide));
  if (img.pixels.size() != static_cast<size_t>(img.width) * img.height * 3)
    throw ConfigError(fmt::format("{}: {} bytes for a {} x {} RGB frame (expected {})", what,
                                  img.pixels.size(), img.height, img.width,
                                  static_cast<size_t>(img.width) * img.height * 3));
  const RgbImage fitted = fit_frame_image(std::move(img));
  return {{"view", {0, fitted.width, 0, fitted.height}},
          {"background", {1, 1, 1, 1}},
          {"shapes", nlohmann::json::array()},
          {"image",
           {{"width", fitted.width},
            {"height", fitted.height},
            {"png", base64_text(png_bytes(fitted))}}}};
}

std::string png_bytes(const RgbImage& img) {
  const size_t row = static_cast<size_t>(img.width) * 3;
  std::string raw;
  raw.reserve((row + 1) * img.height);
  for (int y = 0; y < img.height; ++y) {
    raw.push_back('\0');  // filter type 0: the row as it is
    raw.append(reinterpret_cast<const char*>(img.pixels.data()) + y * row, row);
  }
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::string packed(packed_size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(packed.data()), &packed_size,
                reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size()),
                6) != Z_OK)
    throw InvalidState(
        fmt::format("PNG: zlib could not compress a {} x {} frame", img.height, img.width));
  packed.resize(packed_size);
  std::string header;
  png_put_u32(header, static_cast<uint32_t>(img.width));
  png_put_u32(header, static_cast<uint32_t>(img.height));
  header += std::string("\x08\x02\x00\x00\x00", 5);  // 8 bits, RGB, deflate, filter 0, no interlace
  std::string out = "\x89PNG\r\n\x1a\n";
  png_put_chunk(out, "IHDR", header);
  png_put_chunk(out, "IDAT", packed);
  png_put_chunk(out, "IEND", "");
  return out;
}

std::string base64_text(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t v = static_cast<uint8_t>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<uint8_t>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= static_cast<uint8_t>(bytes[i + 2]);
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back(i + 2 < bytes.size() ? kAlphabet[v & 63] : '=');
  }
  return out;
}

}  // namespace gairl
