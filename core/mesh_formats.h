#pragma once
/// @file
/// @brief Internal: the file-format readers behind loadMesh (core/mesh_io.h).

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/mesh.h"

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

/// Fan-triangulates every polygon. @throw IoError for a polygon with fewer than 3 corners.
TriangleMesh triangulate(PolygonSoup&& soup, const std::string& source);
std::string lowercase(std::string_view text);

/// Each reader throws IoError naming the file on anything it cannot parse whole.
PolygonSoup readObj(const std::filesystem::path& path);
PolygonSoup readPly(const std::filesystem::path& path);
PolygonSoup readOff(const std::filesystem::path& path);
PolygonSoup readStl(const std::filesystem::path& path);

}  // namespace il::detail
