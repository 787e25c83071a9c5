#include "il/core/png.h"

#include <zlib.h>

#include "il/core/atomic_file.h"
#include "il/core/error.h"

// The PNG container is a few dozen lines around zlib (deflate and CRC-32), which the
// project already links: that is why this is not libpng, whose API (setjmp error handling,
// row callbacks) would take as many lines to drive for one RGB image a run.
namespace il {

namespace {

void putBigEndian(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(char((v >> shift) & 0xff));
}

void putChunk(std::string& out, const char type[4], const std::string& data) {
  putBigEndian(out, std::uint32_t(data.size()));
  const std::string typed = std::string(type, 4) + data;
  out += typed;
  putBigEndian(out, std::uint32_t(crc32(0, reinterpret_cast<const Bytef*>(typed.data()),
                                        uInt(typed.size()))));
}

}  // namespace

RgbImage::RgbImage(int w, int h, std::uint8_t r, std::uint8_t g, std::uint8_t b)
    : width(w), height(h), pixels(std::size_t(w) * std::size_t(h) * 3) {
  for (std::size_t i = 0; i < pixels.size(); i += 3) {
    pixels[i] = r;
    pixels[i + 1] = g;
    pixels[i + 2] = b;
  }
}

std::string encodePng(const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != std::size_t(image.width) * std::size_t(image.height) * 3)
    throw ConfigError("encodePng: the image is empty or its pixel buffer has the wrong size");
  // Each row: filter type 0 (none), then the row's bytes.
  const std::size_t rowBytes = std::size_t(image.width) * 3;
  std::string raw;
  raw.reserve((rowBytes + 1) * std::size_t(image.height));
  for (int y = 0; y < image.height; ++y) {
    raw.push_back('\0');
    raw.append(reinterpret_cast<const char*>(image.at(0, y)), rowBytes);
  }
  uLongf packedSize = compressBound(uLong(raw.size()));
  std::string packed(packedSize, '\0');
  if (compress2(reinterpret_cast<Bytef*>(packed.data()), &packedSize,
                reinterpret_cast<const Bytef*>(raw.data()), uLong(raw.size()), 6) != Z_OK)
    throw RuntimeFailure("encodePng: zlib could not compress the image");
  packed.resize(packedSize);

  std::string out = "\x89PNG\r\n\x1a\n";
  std::string header;
  putBigEndian(header, std::uint32_t(image.width));
  putBigEndian(header, std::uint32_t(image.height));
  header += std::string("\x08\x02\x00\x00\x00", 5);  // 8 bits, RGB, deflate, filter 0, no interlace
  putChunk(out, "IHDR", header);
  putChunk(out, "IDAT", packed);
  putChunk(out, "IEND", "");
  return out;
}

void writePng(const std::filesystem::path& path, const RgbImage& image) {
  writeTextAtomically(path, encodePng(image));
}

}  // namespace il
