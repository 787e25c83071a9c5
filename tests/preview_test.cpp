// preview.png: the PNG container against zlib's own inflate and CRC (every chunk and every
// pixel read back), and the renderer against a scene whose picture is known: a cube in
// the middle, a path in front of it that shows and one behind it that the cube hides.
#include <gtest/gtest.h>

#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "il/analysis/preview.h"
#include "il/core/error.h"
#include "il/core/png.h"

namespace il {
namespace {

std::uint32_t bigEndian(const std::string& s, std::size_t at) {
  return std::uint32_t(std::uint8_t(s[at])) << 24 | std::uint32_t(std::uint8_t(s[at + 1])) << 16 |
         std::uint32_t(std::uint8_t(s[at + 2])) << 8 | std::uint32_t(std::uint8_t(s[at + 3]));
}

// Decodes what encodePng writes (8-bit RGB, filter 0 rows), checking every chunk's CRC.
RgbImage decode(const std::string& png) {
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n"));
  RgbImage out;
  std::string idat;
  for (std::size_t at = 8; at + 12 <= png.size();) {
    const std::uint32_t length = bigEndian(png, at);
    const std::string type = png.substr(at + 4, 4), data = png.substr(at + 8, length);
    const std::string typed = png.substr(at + 4, 4 + length);
    EXPECT_EQ(bigEndian(png, at + 8 + length),
              crc32(0, reinterpret_cast<const Bytef*>(typed.data()), uInt(typed.size())))
        << type;
    if (type == "IHDR") {
      out.width = int(bigEndian(data, 0));
      out.height = int(bigEndian(data, 4));
      EXPECT_EQ(data.substr(8), std::string("\x08\x02\x00\x00\x00", 5));
    } else if (type == "IDAT") {
      idat += data;
    }
    at += 12 + length;
  }
  const std::size_t row = std::size_t(out.width) * 3 + 1;
  std::string raw(row * std::size_t(out.height), '\0');
  uLongf size = uLongf(raw.size());
  EXPECT_EQ(uncompress(reinterpret_cast<Bytef*>(raw.data()), &size,
                       reinterpret_cast<const Bytef*>(idat.data()), uLong(idat.size())),
            Z_OK);
  EXPECT_EQ(size, raw.size());
  for (int y = 0; y < out.height; ++y) {
    EXPECT_EQ(raw[y * row], '\0') << "filter of row " << y;
    out.pixels.insert(out.pixels.end(), raw.begin() + std::ptrdiff_t(y * row + 1),
                      raw.begin() + std::ptrdiff_t((y + 1) * row));
  }
  return out;
}

TEST(Png, RoundTripsThroughZlib) {
  RgbImage image(37, 11, 0, 0, 0);  // odd sizes: no row padding assumed
  for (std::size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = std::uint8_t(i * 7);
  const RgbImage back = decode(encodePng(image));
  EXPECT_EQ(back.width, 37);
  EXPECT_EQ(back.height, 11);
  EXPECT_EQ(back.pixels, image.pixels);
  EXPECT_THROW(encodePng(RgbImage()), ConfigError);
}

std::string fixture(const std::string& name) {
  std::ifstream in(std::filesystem::path(IL_SOURCE_DIR) / "tests/data/png" / name,
                   std::ios::binary);
  EXPECT_TRUE(in) << name;
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Fixtures from tests/data/png/make_fixtures.py: rows filtered with each of the five filter
// types, the image data split over two IDAT chunks, and Pillow's reading as the truth.
TEST(PngDecode, ReadsEveryFilterAndColourType) {
  struct Case {
    const char* name;
    int width, height, channels;
  };
  for (const Case c : {Case{"rgb_filters", 13, 10, 3}, Case{"rgba_filters", 9, 7, 4},
                       Case{"grey_filters", 6, 5, 1}, Case{"grey_alpha_filters", 5, 5, 2}}) {
    SCOPED_TRACE(c.name);
    const RgbImage image = decodePng(fixture(std::string(c.name) + ".png"), c.name);
    const std::string raw = fixture(std::string(c.name) + ".raw");
    ASSERT_EQ(image.width, c.width);
    ASSERT_EQ(image.height, c.height);
    for (int p = 0; p < c.width * c.height; ++p) {
      const auto* s = reinterpret_cast<const std::uint8_t*>(raw.data()) + p * c.channels;
      const int alpha = c.channels % 2 == 0 ? s[c.channels - 1] : 255;
      for (int k = 0; k < 3; ++k) {
        const int v = c.channels <= 2 ? s[0] : s[k];
        // Over white: v where opaque, 255 where transparent, in between by alpha.
        const double expected = (v * alpha + 255.0 * (255 - alpha)) / 255.0;
        EXPECT_NEAR(image.pixels[3 * p + k], expected, 0.51) << "pixel " << p << " channel " << k;
      }
    }
  }
}

TEST(PngDecode, RoundTripsWhatEncodePngWrites) {
  RgbImage image(21, 8, 0, 0, 0);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = std::uint8_t(i * 13);
  EXPECT_EQ(decodePng(encodePng(image), "x").pixels, image.pixels);
}

TEST(PngDecode, RejectsWhatItCannotRead) {
  const std::string good = fixture("rgb_filters.png");
  EXPECT_THROW(decodePng("GIF89a", "a.gif"), DataError);
  EXPECT_THROW(decodePng(good.substr(0, good.size() - 20), "cut.png"), DataError);
  EXPECT_THROW(decodePng(fixture("palette.png"), "palette.png"), DataError);
  std::string badCrc = good;
  badCrc[20] ^= 1;  // inside IHDR's data
  EXPECT_THROW(decodePng(badCrc, "crc.png"), DataError);
  // Interlaced: the IHDR flag set and its CRC made right again.
  std::string interlaced = good;
  interlaced[28] = 1;
  const std::uint32_t crc = crc32(0, reinterpret_cast<const Bytef*>(interlaced.data() + 12), 17);
  for (int k = 0; k < 4; ++k) interlaced[29 + k] = char((crc >> (24 - 8 * k)) & 0xff);
  try {
    decodePng(interlaced, "interlaced.png");
    ADD_FAILURE() << "interlaced image accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("interlaced.png: interlaced"), std::string::npos)
        << e.what();
  }
}

TEST(PngDecode, ShrinksByWholeFactorsAveragingBlocks) {
  RgbImage image(8, 5, 0, 0, 0);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 8; ++x) image.at(x, y)[0] = std::uint8_t(x % 2 ? 200 : 100);
  const RgbImage small = shrinkToWidth(image, 4);
  ASSERT_EQ(small.width, 4);
  ASSERT_EQ(small.height, 2);
  EXPECT_EQ(small.at(1, 1)[0], 150);
  EXPECT_EQ(shrinkToWidth(image, 8).pixels, image.pixels);
  EXPECT_EQ(shrinkToWidth(image, 3).width, 2);  // factor 3
}

TriangleMesh cube(float half) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back(Vec3f(i & 1 ? half : -half, i & 2 ? half : -half, i & 4 ? half : -half));
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

bool isBackground(const std::uint8_t* p) {
  return p[0] == 250 && p[1] == 250 && p[2] == 250;
}
bool isGrey(const std::uint8_t* p) {
  return !isBackground(p) && std::abs(int(p[0]) - int(p[2])) < 12 && p[0] == p[1];
}
bool isRed(const std::uint8_t* p) {
  return p[0] > 200 && p[1] < 40 && p[2] < 80;
}
bool isBlue(const std::uint8_t* p) {
  return p[2] > 180 && p[0] < 80;
}

TEST(Preview, ShowsTheObjectAndHidesWhatIsBehindIt) {
  const TriangleMesh object = cube(0.5f);
  analysis::PreviewInput in;
  in.object = &object;
  // The camera looks along (-1, 1.6, -0.9): "in front" is towards +x, -y, +z.
  const Vec3f forward = Vec3f(-1.f, 1.6f, -0.9f).normalized();
  const Vec3f across = forward.cross(Vec3f::UnitZ()).normalized();
  const Vec3f up = across.cross(forward);
  // A fast path 1.5 m in front of the cube and a slow one 1.5 m behind it, a little above
  // and below its centre on the screen, both crossing its silhouette.
  in.paths = {
      {-1.5f * forward + 0.2f * up - 0.9f * across, -1.5f * forward + 0.2f * up + 0.9f * across},
      {1.5f * forward - 0.2f * up - 0.9f * across, 1.5f * forward - 0.2f * up + 0.9f * across}};
  in.speeds = {{4.f, 4.f}, {0.1f, 0.1f}};
  const RgbImage image = analysis::renderPreview(in, 200, 160);
  ASSERT_EQ(image.width, 200);
  int grey = 0, red = 0, background = 0, redInMiddle = 0, blueInMiddle = 0, blueAtSides = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* p = image.at(x, y);
      grey += isGrey(p), red += isRed(p), background += isBackground(p);
      const bool middle = x > 80 && x < 120;
      redInMiddle += middle && isRed(p);
      blueInMiddle += middle && isBlue(p);
      blueAtSides += (x < 30 || x > 170) && isBlue(p);
    }
  EXPECT_GT(grey, 2000) << "the cube covers a good part of the picture";
  EXPECT_GT(background, 5000) << "with a margin around it";
  EXPECT_GT(red, 100) << "the path in front is drawn across the picture";
  EXPECT_GT(redInMiddle, 30) << "over the cube";
  EXPECT_GT(blueAtSides, 20) << "the path behind shows beside the cube";
  EXPECT_EQ(blueInMiddle, 0) << "and is hidden behind it";
  // The same input gives the same picture.
  EXPECT_EQ(analysis::renderPreview(in, 200, 160).pixels, image.pixels);
  in.speeds[0].pop_back();
  EXPECT_THROW(analysis::renderPreview(in, 200, 160), ConfigError);
}

}  // namespace
}  // namespace il
