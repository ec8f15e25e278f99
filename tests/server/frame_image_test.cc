// Tests for server/frame_image.h: a render() frame as the page's scene, fitted into the page's
// bound and sent as a base64 PNG.
#include "gairl/server/frame_image.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdint>
#include <string>
#include <vector>

#include "gairl/core/error.h"

namespace gairl {
namespace {

RgbImage solid_frame_image(int width, int height, uint8_t r, uint8_t g, uint8_t b) {
  RgbImage img;
  img.width = width;
  img.height = height;
  for (int i = 0; i < width * height; ++i) img.pixels.insert(img.pixels.end(), {r, g, b});
  return img;
}

uint32_t png_test_u32(const std::string& s, size_t at) {
  return (uint32_t{static_cast<uint8_t>(s[at])} << 24) |
         (uint32_t{static_cast<uint8_t>(s[at + 1])} << 16) |
         (uint32_t{static_cast<uint8_t>(s[at + 2])} << 8) | static_cast<uint8_t>(s[at + 3]);
}

TEST(FrameImageTest, Base64IsRfc4648) {
  EXPECT_EQ(base64_text(""), "");
  EXPECT_EQ(base64_text("f"), "Zg==");
  EXPECT_EQ(base64_text("fo"), "Zm8=");
  EXPECT_EQ(base64_text("foo"), "Zm9v");
  EXPECT_EQ(base64_text("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64_text(std::string("\xff\xfe", 2)), "//4=");
}

TEST(FrameImageTest, PngHoldsThePixelsRowByRow) {
  RgbImage img = solid_frame_image(3, 2, 10, 20, 30);
  img.pixels[3 * 4 + 1] = 200;  // row 1, column 1, green
  const std::string png = png_bytes(img);
  ASSERT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png_test_u32(png, 8), 13u);
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  EXPECT_EQ(png_test_u32(png, 16), 3u);  // width
  EXPECT_EQ(png_test_u32(png, 20), 2u);  // height
  EXPECT_EQ(png.substr(24, 5), std::string("\x08\x02\x00\x00\x00", 5));
  const uint32_t ihdr_crc =
      static_cast<uint32_t>(crc32(0L, reinterpret_cast<const Bytef*>(png.data() + 12), 17));
  EXPECT_EQ(png_test_u32(png, 29), ihdr_crc);
  const size_t idat = 33;
  ASSERT_EQ(png.substr(idat + 4, 4), "IDAT");
  const uint32_t n = png_test_u32(png, idat);
  std::vector<uint8_t> raw(2 * (1 + 9));
  uLongf raw_size = raw.size();
  ASSERT_EQ(
      uncompress(raw.data(), &raw_size, reinterpret_cast<const Bytef*>(png.data() + idat + 8), n),
      Z_OK);
  ASSERT_EQ(raw_size, raw.size());
  EXPECT_EQ(raw[0], 0);  // filter type 0
  EXPECT_EQ(raw[10], 0);
  EXPECT_EQ(std::vector<uint8_t>(raw.begin() + 1, raw.begin() + 4),
            (std::vector<uint8_t>{10, 20, 30}));
  EXPECT_EQ(raw[10 + 1 + 3 + 1], 200);
  EXPECT_EQ(png.substr(png.size() - 8, 4), "IEND");
}

TEST(FrameImageTest, LargeFramesShrinkByBlockMeans) {
  // 600 x 400 (Gymnasium's classic-control size): factor 3 → 200 x 134, the last row of blocks
  // one input row high.
  RgbImage img = solid_frame_image(600, 400, 100, 100, 100);
  for (int x = 0; x < 600; ++x) img.pixels[(399 * 600 + x) * 3] = 250;  // the bottom row's red
  img.pixels[0] = 109;                                                  // one pixel of block (0, 0)
  const RgbImage out = fit_frame_image(img);
  ASSERT_EQ(out.width, 200);
  ASSERT_EQ(out.height, 134);
  EXPECT_EQ(out.pixels[0], 101);                    // (109 + 8 * 100) / 9 rounded
  EXPECT_EQ(out.pixels[(133 * 200 + 5) * 3], 250);  // the one-row block: that row alone
  EXPECT_EQ(out.pixels[(132 * 200 + 5) * 3], 100);
  const RgbImage small = fit_frame_image(solid_frame_image(256, 10, 1, 2, 3));
  EXPECT_EQ(small.width, 256);  // fits: unchanged
}

TEST(FrameImageTest, ThePicturesSceneViewsItAndBadSizesAreRefused) {
  const nlohmann::json j =
      frame_image_scene_json(solid_frame_image(80, 40, 1, 2, 3), "E: render()");
  EXPECT_EQ(j["view"], nlohmann::json({0, 80, 0, 40}));
  EXPECT_TRUE(j["shapes"].empty());
  EXPECT_EQ(j["image"]["width"], 80);
  EXPECT_EQ(j["image"]["height"], 40);
  EXPECT_EQ(j["image"]["png"], base64_text(png_bytes(solid_frame_image(80, 40, 1, 2, 3))));
  // A large frame is sent fitted: 640 x 320 → 214 x 107.
  const nlohmann::json big = frame_image_scene_json(solid_frame_image(640, 320, 0, 0, 0), "E");
  EXPECT_EQ(big["view"], nlohmann::json({0, 214, 0, 107}));

  RgbImage tall;
  tall.width = 1;
  tall.height = 5000;
  try {
    (void)frame_image_scene_json(tall, "E: render()");
    FAIL() << "a 5000-pixel frame was taken";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("E: render(): a frame of 5000 x 1 pixels; expected 1 to "
                                         "4096 on each side"),
              std::string::npos)
        << e.what();
  }
  RgbImage short_pixels = solid_frame_image(4, 4, 0, 0, 0);
  short_pixels.pixels.pop_back();
  EXPECT_THROW((void)frame_image_scene_json(short_pixels, "E: render()"), ConfigError);
}

}  // namespace
}  // namespace gairl
