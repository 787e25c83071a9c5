#include "il/core/png.h"

#include <zlib.h>

#include <algorithm>
#include <cstdlib>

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

std::uint32_t getBigEndian(const std::string& in, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(in[at + k]);
  return v;
}

/// Paeth predictor of the PNG specification (section 9.4).
int paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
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

RgbImage decodePng(const std::string& bytes, const std::string& source) {
  auto fail = [&](const std::string& why) { return DataError(source + ": " + why); };
  if (bytes.size() < 8 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0)
    throw fail("not a PNG file");
  std::uint32_t width = 0, height = 0;
  int channels = 0;
  std::string packed;
  bool ended = false;
  for (std::size_t at = 8; !ended;) {
    if (at + 12 > bytes.size()) throw fail("truncated (no IEND chunk)");
    const std::uint32_t length = getBigEndian(bytes, at);
    if (length > bytes.size() - at - 12) throw fail("truncated chunk");
    const std::string type = bytes.substr(at + 4, 4);
    const std::string data = bytes.substr(at + 8, length);
    const auto* typed = reinterpret_cast<const Bytef*>(bytes.data() + at + 4);
    if (crc32(0, typed, uInt(length + 4)) != getBigEndian(bytes, at + 8 + length))
      throw fail("CRC mismatch in chunk " + type);
    at += 12 + std::size_t(length);
    if (type == "IHDR") {
      if (length != 13) throw fail("IHDR of " + std::to_string(length) + " bytes");
      width = getBigEndian(data, 0);
      height = getBigEndian(data, 4);
      const int depth = static_cast<unsigned char>(data[8]),
                colour = static_cast<unsigned char>(data[9]);
      const int interlace = static_cast<unsigned char>(data[12]);
      channels = colour == 0 ? 1 : colour == 4 ? 2 : colour == 2 ? 3 : colour == 6 ? 4 : 0;
      if (depth != 8 || channels == 0)
        throw fail("bit depth " + std::to_string(depth) + ", colour type " +
                   std::to_string(colour) + " (only 8-bit grey, grey + alpha, RGB, RGBA)");
      if (interlace != 0) throw fail("interlaced PNG is not supported");
      // The cap (64 megapixels) keeps a hostile header from asking for gigabytes.
      if (width == 0 || height == 0 || std::uint64_t(width) * height > std::uint64_t(1) << 26)
        throw fail(std::to_string(width) + " x " + std::to_string(height) + " pixels");
    } else if (type == "IDAT") {
      packed += data;
    } else if (type == "IEND") {
      ended = true;
    } else if (type == "PLTE") {
      throw fail("palette images are not supported");
    }
  }
  if (channels == 0) throw fail("no IHDR chunk");
  const std::size_t stride = std::size_t(width) * channels;
  std::string raw((stride + 1) * height, '\0');
  uLongf rawSize = uLongf(raw.size());
  if (uncompress(reinterpret_cast<Bytef*>(raw.data()), &rawSize,
                 reinterpret_cast<const Bytef*>(packed.data()), uLong(packed.size())) != Z_OK ||
      rawSize != raw.size())
    throw fail("corrupt or truncated image data");
  // Undo the row filters in place (PNG specification, section 9.2); `up` is the row above.
  std::vector<std::uint8_t> previous(stride, 0);
  RgbImage image(int(width), int(height), 255, 255, 255);
  for (std::uint32_t y = 0; y < height; ++y) {
    auto* row = reinterpret_cast<std::uint8_t*>(raw.data()) + y * (stride + 1);
    const int filter = row[0];
    std::uint8_t* px = row + 1;
    for (std::size_t i = 0; i < stride; ++i) {
      const int left = i >= std::size_t(channels) ? px[i - channels] : 0, up = previous[i];
      const int upLeft = i >= std::size_t(channels) ? previous[i - channels] : 0;
      int predicted = 0;
      switch (filter) {
        case 0:
          break;
        case 1:
          predicted = left;
          break;
        case 2:
          predicted = up;
          break;
        case 3:
          predicted = (left + up) / 2;
          break;
        case 4:
          predicted = paeth(left, up, upLeft);
          break;
        default:
          throw fail("row " + std::to_string(y) + " has filter type " + std::to_string(filter));
      }
      px[i] = std::uint8_t(px[i] + predicted);
    }
    std::copy(px, px + stride, previous.begin());
    for (std::uint32_t x = 0; x < width; ++x) {
      const std::uint8_t* s = px + std::size_t(x) * channels;
      const bool grey = channels <= 2, alpha = channels == 2 || channels == 4;
      const int a = alpha ? s[channels - 1] : 255;
      std::uint8_t* d = image.at(int(x), int(y));
      for (int c = 0; c < 3; ++c) {
        const int v = grey ? s[0] : s[c];
        d[c] = std::uint8_t((v * a + 255 * (255 - a) + 127) / 255);  // over white
      }
    }
  }
  return image;
}

RgbImage shrinkToWidth(const RgbImage& image, int maxWidth) {
  if (maxWidth <= 0) throw ConfigError("shrinkToWidth: maxWidth must be positive");
  const int factor = (image.width + maxWidth - 1) / maxWidth;
  if (factor <= 1) return image;
  RgbImage out(image.width / factor, std::max(1, image.height / factor), 255, 255, 255);
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      int sum[3] = {0, 0, 0};
      for (int dy = 0; dy < factor; ++dy) {
        for (int dx = 0; dx < factor; ++dx) {
          const std::uint8_t* s =
              image.at(x * factor + dx, std::min(y * factor + dy, image.height - 1));
          for (int c = 0; c < 3; ++c) sum[c] += s[c];
        }
      }
      for (int c = 0; c < 3; ++c) out.at(x, y)[c] = std::uint8_t(sum[c] / (factor * factor));
    }
  }
  return out;
}

}  // namespace il
