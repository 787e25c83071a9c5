#pragma once
/// @file
/// @brief 8-bit RGB images, written as and read from PNG.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace il {

/// @brief An 8-bit RGB raster, rows top to bottom, 3 bytes per pixel.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;

  RgbImage() = default;
  RgbImage(int w, int h, std::uint8_t r, std::uint8_t g, std::uint8_t b);
  std::uint8_t* at(int x, int y) { return pixels.data() + 3 * (std::size_t(y) * width + x); }
  const std::uint8_t* at(int x, int y) const {
    return pixels.data() + 3 * (std::size_t(y) * width + x);
  }
};

/// @brief The PNG file of `image` (8-bit RGB, no interlace, filter 0 on every row).
std::string encodePng(const RgbImage& image);

/// @brief Writes `image` as PNG, atomically. @throw IoError naming the file.
void writePng(const std::filesystem::path& path, const RgbImage& image);

/// @brief The image of a PNG file's bytes: 8-bit grey, grey + alpha, RGB or RGBA, not
/// interlaced, any of the five row filters (what the project and most tools write). Alpha
/// is composited on white.
/// @throw DataError naming `source` for anything else: not a PNG, a truncated or corrupt
///        stream, another bit depth, a palette, interlacing.
RgbImage decodePng(const std::string& bytes, const std::string& source);

/// @brief `image` shrunk by the smallest whole factor that makes it at most `maxWidth`
/// wide, each pixel the mean of its block (a copy when it is narrow enough already).
RgbImage shrinkToWidth(const RgbImage& image, int maxWidth);

}  // namespace il
