#pragma once
/// @file
/// @brief Internal: the file-format readers behind loadMesh (core/mesh_io.h).

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "il/core/error.h"
#include "il/core/mesh.h"

namespace il::detail {

/// Polygons as read from a file, before triangulation.
struct PolygonSoup {
  std::vector<Vec3f> vertices;
  std::vector<std::uint32_t> corners;     ///< all polygons' vertex indices, back to back
  std::vector<std::uint32_t> offsets{0};  ///< polygon k is corners[offsets[k], offsets[k+1])

  std::size_t polygonCount() const { return offsets.size() - 1; }
  void addPolygon(std::span<const std::uint32_t> indices) {
    corners.insert(corners.end(), indices.begin(), indices.end());
    offsets.push_back(static_cast<std::uint32_t>(corners.size()));
  }
};

/// Splits text into lines (without "\n" or "\r\n") and lines into blank-separated tokens.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}
  bool next(std::string_view& line) {
    if (text_.empty()) return false;
    ++number_;
    const std::size_t end = text_.find('\n');
    line = text_.substr(0, end);
    text_ = end == std::string_view::npos ? std::string_view{} : text_.substr(end + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return true;
  }
  std::size_t number() const { return number_; }
  std::string_view rest() const { return text_; }

 private:
  std::string_view text_;
  std::size_t number_ = 0;
};

/// Reads binary values of a given byte order, failing with the file name at the end.
class ByteReader {
 public:
  ByteReader(std::string_view bytes, bool bigEndian, const std::string& source)
      : bytes_(bytes),
        swap_((std::endian::native == std::endian::big) != bigEndian),
        source_(source) {}
  template <typename T>
  T read() {
    if (bytes_.size() - pos_ < sizeof(T)) throw IoError(source_ + ": file ends early (truncated)");
    std::array<char, sizeof(T)> b;
    std::memcpy(b.data(), bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    if (swap_) std::reverse(b.begin(), b.end());
    return std::bit_cast<T>(b);
  }
  std::string_view rest() const { return bytes_.substr(pos_); }

 private:
  std::string_view bytes_;
  std::size_t pos_ = 0;
  bool swap_;
  const std::string& source_;
};

/// Fan-triangulates every polygon. @throw IoError for a polygon with fewer than 3 corners.
TriangleMesh triangulate(PolygonSoup&& soup, const std::string& source);
std::string lowercase(std::string_view text);
/// A number token, whole; nan and inf are accepted, std::nullopt when it is no number.
std::optional<double> parseNumber(std::string_view token);
/// Splits a line into blank-separated tokens (views into `line`).
void splitTokens(std::string_view line, std::vector<std::string_view>& tokens);

/// Each reader throws IoError naming the file on anything it cannot parse whole.
PolygonSoup readObj(const std::filesystem::path& path);
PolygonSoup readPly(const std::filesystem::path& path);
PolygonSoup readOff(const std::filesystem::path& path);
PolygonSoup readStl(const std::filesystem::path& path);

}  // namespace il::detail
