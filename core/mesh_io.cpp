#include "il/core/mesh_io.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cstring>
#include <limits>
#include <string>

#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/mesh_formats.h"

namespace il {
namespace {

using detail::lowercase;

template <typename T>
void writeLittleEndian(std::ostream& out, T value) {
  std::array<char, sizeof(T)> bytes;
  std::memcpy(bytes.data(), &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes.begin(), bytes.end());
  out.write(bytes.data(), bytes.size());
}

}  // namespace

bool isMeshFile(const std::filesystem::path& path) {
  const std::string extension = lowercase(path.extension().string());
  return extension == ".obj" || extension == ".ply" || extension == ".off" || extension == ".stl";
}

TriangleMesh loadMesh(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) throw IoError(source + ": no such file");
  if (!std::filesystem::is_regular_file(status)) throw IoError(source + ": not a regular file");

  const std::string extension = lowercase(path.extension().string());
  if (!isMeshFile(path)) {
    throw IoError(source + ": unknown mesh extension '" + path.extension().string() +
                  "' (supported: .obj, .ply, .off, .stl)");
  }
  // Formats disagree on an empty file (OBJ: no geometry, PLY: no header); it is one case.
  if (std::filesystem::file_size(path, ec) == 0 && !ec) {
    throw DataError(source + ": file is empty, mesh has no triangles");
  }

  detail::PolygonSoup soup = extension == ".obj"   ? detail::readObj(path)
                             : extension == ".ply" ? detail::readPly(path)
                             : extension == ".off" ? detail::readOff(path)
                                                   : detail::readStl(path);
  TriangleMesh mesh = detail::triangulate(std::move(soup), source);
  mesh.validate(source);
  return mesh;
}

void savePly(const std::filesystem::path& path, const TriangleMesh& mesh,
             std::span<const float> scalars, std::span<const std::array<std::uint8_t, 3>> colors,
             std::string_view scalarName) {
  const std::string target = path.string();
  const std::size_t n = mesh.vertexCount();
  // A space or newline would corrupt the header; a repeated name makes readers pick one.
  const bool nameIsWord =
      !scalarName.empty() && std::all_of(scalarName.begin(), scalarName.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
      });
  constexpr std::array<std::string_view, 6> kTaken = {"x", "y", "z", "red", "green", "blue"};
  if (!nameIsWord || std::find(kTaken.begin(), kTaken.end(), scalarName) != kTaken.end()) {
    throw DataError(target + ": savePly got invalid scalar property name '" +
                    std::string(scalarName) + "'");
  }
  if (!scalars.empty() && scalars.size() != n) {
    throw DataError(target + ": savePly got " + std::to_string(scalars.size()) + " scalars for " +
                    std::to_string(n) + " vertices");
  }
  if (!colors.empty() && colors.size() != n) {
    throw DataError(target + ": savePly got " + std::to_string(colors.size()) + " colours for " +
                    std::to_string(n) + " vertices");
  }
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    for (const std::uint32_t index : mesh.triangles[t]) {
      if (index >= n) {
        throw DataError(target + ": triangle " + std::to_string(t) + " refers to vertex " +
                        std::to_string(index) + " of " + std::to_string(n));
      }
    }
  }
  constexpr auto kMaxIndex = static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max());
  if (n > kMaxIndex || mesh.triangleCount() > kMaxIndex) {
    throw DataError(target + ": mesh too large for PLY int indices");
  }

  writeFileAtomically(path, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\ncomment written by interaction landscapes\n";
    out << "element vertex " << n << "\nproperty float x\nproperty float y\nproperty float z\n";
    if (!scalars.empty()) out << "property float " << scalarName << "\n";
    if (!colors.empty()) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    out << "element face " << mesh.triangleCount() << "\n";
    out << "property list uchar int vertex_indices\nend_header\n";
    for (std::size_t i = 0; i < n; ++i) {
      for (int axis = 0; axis < 3; ++axis) writeLittleEndian(out, mesh.vertices[i][axis]);
      if (!scalars.empty()) writeLittleEndian(out, scalars[i]);
      if (!colors.empty()) out.write(reinterpret_cast<const char*>(colors[i].data()), 3);
    }
    for (const auto& tri : mesh.triangles) {
      writeLittleEndian(out, std::uint8_t{3});
      for (const std::uint32_t index : tri)
        writeLittleEndian(out, static_cast<std::int32_t>(index));
    }
  });
}

}  // namespace il
