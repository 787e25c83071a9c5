#include "core/mesh_io.h"

#include <tiny_obj_loader.h>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"

namespace il {

namespace {

constexpr std::uint32_t kInvalidIndex = std::numeric_limits<std::uint32_t>::max();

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

/// Fan-triangulates every polygon; a polygon with fewer than 3 corners is an error rather
/// than a silently skipped face.
TriangleMesh triangulate(PolygonSoup&& soup, const std::string& source) {
  TriangleMesh mesh;
  mesh.vertices = std::move(soup.vertices);
  std::size_t triangleCount = 0;
  for (std::size_t k = 0; k < soup.polygonCount(); ++k) {
    const std::size_t n = soup.offsets[k + 1] - soup.offsets[k];
    if (n < 3) {
      throw DataError(source + ": face " + std::to_string(k) + " has " + std::to_string(n) +
                      " vertices, a face needs at least 3");
    }
    triangleCount += n - 2;
  }
  mesh.triangles.reserve(triangleCount);
  for (std::size_t k = 0; k < soup.polygonCount(); ++k) {
    const std::uint32_t* c = soup.corners.data() + soup.offsets[k];
    const std::size_t n = soup.offsets[k + 1] - soup.offsets[k];
    for (std::size_t i = 1; i + 1 < n; ++i) mesh.triangles.push_back({c[0], c[i], c[i + 1]});
  }
  return mesh;
}

std::string lowercase(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return text;
}

// ---------------------------------------------------------------------------------------
// OBJ

std::string_view firstLine(std::string_view text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.remove_suffix(1);
  const std::size_t end = text.find_first_of("\r\n");
  return end == std::string_view::npos ? text : text.substr(0, end);
}

/// tinyobjloader turns a coordinate it cannot parse ("nan", "1,5", "inf") into 0 without a
/// word, which would hide exactly the corrupt input validate() exists to catch. So the
/// vertex lines are checked here first with std::from_chars, which accepts nan/inf and
/// reports every other malformed token.
void checkObjVertexLines(std::string_view text, const std::string& source) {
  std::size_t lineNumber = 0;
  std::size_t vertex = 0;
  while (!text.empty()) {
    ++lineNumber;
    const std::size_t end = text.find('\n');
    std::string_view line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view{} : text.substr(end + 1);

    const std::size_t start = line.find_first_not_of(" \t");
    if (start == std::string_view::npos) continue;
    line.remove_prefix(start);
    if (line.size() < 2 || line[0] != 'v' || (line[1] != ' ' && line[1] != '\t')) continue;
    line.remove_prefix(2);
    for (int axis = 0; axis < 3; ++axis) {
      const std::size_t from = line.find_first_not_of(" \t\r");
      const std::size_t to =
          from == std::string_view::npos ? from : line.find_first_of(" \t\r", from);
      const std::string_view token =
          from == std::string_view::npos ? std::string_view{} : line.substr(from, to - from);
      float value = 0.f;
      const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
      const std::string where = source + ":" + std::to_string(lineNumber);
      if (token.empty()) throw IoError(where + ": vertex has fewer than 3 coordinates");
      if (ec == std::errc::result_out_of_range) {
        throw DataError(where + ": vertex " + std::to_string(vertex) + " has a coordinate ('" +
                        std::string(token) + "') out of float range");
      }
      if (ec != std::errc{} || ptr != token.data() + token.size()) {
        throw IoError(where + ": cannot parse vertex coordinate '" + std::string(token) + "'");
      }
      if (!std::isfinite(value)) {
        throw DataError(source + ": vertex " + std::to_string(vertex) +
                        " has a non-finite coordinate (line " + std::to_string(lineNumber) + ")");
      }
      line = to == std::string_view::npos ? std::string_view{} : line.substr(to);
    }
    ++vertex;
  }
}

PolygonSoup readObj(const std::filesystem::path& path) {
  const std::string source = path.string();
  const std::string text = readFile(path);
  checkObjVertexLines(text, source);

  // triangulate = false: tinyobjloader's own triangulation skips quads with an invalid index
  // and its ear clipper can give up on degenerate polygons, both silently. We fan-triangulate
  // ourselves, as for the other formats, so every polygon of n corners gives n - 2 triangles.
  // Materials do not matter for geometry; parsing from a string avoids opening .mtl files.
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromString(text, std::string{}, config)) {
    throw IoError(source + ": cannot parse OBJ: " + std::string(firstLine(reader.Error())));
  }

  PolygonSoup soup;
  const std::vector<tinyobj::real_t>& v = reader.GetAttrib().vertices;
  soup.vertices.reserve(v.size() / 3);
  for (std::size_t i = 0; i + 2 < v.size(); i += 3) {
    soup.vertices.emplace_back(static_cast<float>(v[i]), static_cast<float>(v[i + 1]),
                               static_cast<float>(v[i + 2]));
  }
  std::vector<std::uint32_t> polygon;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    std::size_t next = 0;
    for (const unsigned int n : shape.mesh.num_face_vertices) {
      polygon.clear();
      for (unsigned int i = 0; i < n; ++i) {
        const int index = shape.mesh.indices[next + i].vertex_index;
        // A relative index reaching before the first vertex comes out negative; keep it
        // invalid so that validate() reports it instead of wrapping to a real vertex.
        polygon.push_back(index < 0 ? kInvalidIndex : static_cast<std::uint32_t>(index));
      }
      next += n;
      soup.addPolygon(polygon);
    }
  }
  // tinyobjloader drops faces with fewer than 3 corners and only warns about it.
  if (reader.Warning().find("Degenerated face") != std::string::npos) {
    throw DataError(source + ": a face has fewer than 3 vertices");
  }
  return soup;
}

// ---------------------------------------------------------------------------------------
// PLY, OFF, STL through OpenMesh

/// OpenMesh importer that records vertices and faces exactly as the reader delivers them.
///
/// Why not read into an OpenMesh TriMesh/PolyMesh: their ImporterT (OpenMesh 9) rebuilds
/// half-edge connectivity while reading. A face on a "complex edge" (three triangles on one
/// edge, or two neighbours with opposite winding) is re-added on fresh copies of its
/// vertices, which changes the vertex list, and a face with a repeated vertex index
/// ("Face has equal vertices") is dropped with only a message on stderr. Our meshes are
/// soups, so connectivity is neither needed nor wanted: keeping the reader's raw output
/// preserves every face and the file's vertex order.
class SoupImporter final : public OpenMesh::IO::BaseImporter {
 public:
  explicit SoupImporter(PolygonSoup& soup) : soup_(soup) {}

  OpenMesh::VertexHandle add_vertex(const OpenMesh::Vec3f& p) override {
    soup_.vertices.emplace_back(p[0], p[1], p[2]);
    return OpenMesh::VertexHandle(static_cast<int>(soup_.vertices.size() - 1));
  }
  OpenMesh::VertexHandle add_vertex(const OpenMesh::Vec3d& p) override {
    soup_.vertices.emplace_back(static_cast<float>(p[0]), static_cast<float>(p[1]),
                                static_cast<float>(p[2]));
    return OpenMesh::VertexHandle(static_cast<int>(soup_.vertices.size() - 1));
  }
  OpenMesh::VertexHandle add_vertex() override { return add_vertex(OpenMesh::Vec3f(0, 0, 0)); }
  void set_point(OpenMesh::VertexHandle vh, const OpenMesh::Vec3f& p) override {
    if (vh.is_valid() && static_cast<std::size_t>(vh.idx()) < soup_.vertices.size()) {
      soup_.vertices[static_cast<std::size_t>(vh.idx())] = Vec3f(p[0], p[1], p[2]);
    }
  }

  OpenMesh::FaceHandle add_face(const VHandles& indices) override {
    polygon_.clear();
    for (const OpenMesh::VertexHandle& vh : indices) {
      polygon_.push_back(vh.idx() < 0 ? kInvalidIndex : static_cast<std::uint32_t>(vh.idx()));
    }
    soup_.addPolygon(polygon_);
    return OpenMesh::FaceHandle(static_cast<int>(soup_.polygonCount() - 1));
  }

  std::size_t n_vertices() const override { return soup_.vertices.size(); }
  std::size_t n_faces() const override { return soup_.polygonCount(); }
  std::size_t n_edges() const override { return 0; }
  void reserve(unsigned int vertices, unsigned int /*edges*/, unsigned int faces) override {
    soup_.vertices.reserve(vertices);
    soup_.offsets.reserve(faces + 1);
  }

  // Connectivity and attributes are not kept: a soup has no half-edges, and normals,
  // colours and texture coordinates are not part of TriangleMesh.
  OpenMesh::HalfedgeHandle add_edge(OpenMesh::VertexHandle, OpenMesh::VertexHandle) override {
    return OpenMesh::HalfedgeHandle();
  }
  OpenMesh::FaceHandle add_face(OpenMesh::HalfedgeHandle) override {
    return OpenMesh::FaceHandle();
  }
  void add_face_texcoords(OpenMesh::FaceHandle, OpenMesh::VertexHandle,
                          const std::vector<OpenMesh::Vec2f>&) override {}
  void add_face_texcoords(OpenMesh::FaceHandle, OpenMesh::VertexHandle,
                          const std::vector<OpenMesh::Vec3f>&) override {}
  void set_face_texindex(OpenMesh::FaceHandle, int) override {}
  void set_halfedge(OpenMesh::VertexHandle, OpenMesh::HalfedgeHandle) override {}
  void set_normal(OpenMesh::VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_normal(OpenMesh::VertexHandle, const OpenMesh::Vec3d&) override {}
  void set_color(OpenMesh::VertexHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(OpenMesh::VertexHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(OpenMesh::VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_color(OpenMesh::VertexHandle, const OpenMesh::Vec4f&) override {}
  void set_texcoord(OpenMesh::VertexHandle, const OpenMesh::Vec2f&) override {}
  void set_status(OpenMesh::VertexHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_next(OpenMesh::HalfedgeHandle, OpenMesh::HalfedgeHandle) override {}
  void set_face(OpenMesh::HalfedgeHandle, OpenMesh::FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(OpenMesh::HalfedgeHandle, const OpenMesh::Vec2f&) override {}
  void set_texcoord(OpenMesh::VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_texcoord(OpenMesh::HalfedgeHandle, const OpenMesh::Vec3f&) override {}
  void set_status(OpenMesh::HalfedgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3f&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4f&) override {}
  void set_status(OpenMesh::EdgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_normal(OpenMesh::FaceHandle, const OpenMesh::Vec3f&) override {}
  void set_normal(OpenMesh::FaceHandle, const OpenMesh::Vec3d&) override {}
  void set_color(OpenMesh::FaceHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(OpenMesh::FaceHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(OpenMesh::FaceHandle, const OpenMesh::Vec3f&) override {}
  void set_color(OpenMesh::FaceHandle, const OpenMesh::Vec4f&) override {}
  void set_status(OpenMesh::FaceHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}

 private:
  PolygonSoup& soup_;
  std::vector<std::uint32_t> polygon_;
};

PolygonSoup readWithOpenMesh(const std::filesystem::path& path, const std::string& format) {
  PolygonSoup soup;
  SoupImporter importer(soup);
  OpenMesh::IO::Options options;
  if (!OpenMesh::IO::IOManager().read(path.string(), importer, options)) {
    throw IoError(path.string() + ": cannot parse " + format + " file");
  }
  return soup;
}

// ---------------------------------------------------------------------------------------
// STL, read here rather than by OpenMesh

/// Joins bit-identical corner positions so that an STL soup gets shared vertices (as
/// OpenMesh would give) without touching the faces. -0 and +0 are one position.
class VertexWelder {
 public:
  explicit VertexWelder(PolygonSoup& soup) : soup_(soup) {}
  std::uint32_t add(const Vec3f& p) {
    std::array<std::uint32_t, 3> key;
    for (int axis = 0; axis < 3; ++axis) key[axis] = std::bit_cast<std::uint32_t>(p[axis] + 0.f);
    const auto [it, inserted] =
        index_.try_emplace(key, static_cast<std::uint32_t>(soup_.vertices.size()));
    if (inserted) soup_.vertices.push_back(p);
    return it->second;
  }

 private:
  struct KeyHash {
    std::size_t operator()(const std::array<std::uint32_t, 3>& k) const {
      std::uint64_t h = 0xcbf29ce484222325ull;
      for (const std::uint32_t v : k) h = (h ^ v) * 0x100000001b3ull;
      return static_cast<std::size_t>(h ^ (h >> 29));
    }
  };
  PolygonSoup& soup_;
  std::unordered_map<std::array<std::uint32_t, 3>, std::uint32_t, KeyHash> index_;
};

template <typename T>
T readLittleEndian(const char* bytes) {
  std::array<char, sizeof(T)> b;
  std::memcpy(b.data(), bytes, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(b.begin(), b.end());
  return std::bit_cast<T>(b);
}

/// OpenMesh's STL reader welds corners by position and then skips every facet with two equal
/// corners before the importer sees it, so a degenerate facet would vanish from a soup. STL
/// is simple enough to read here whole: binary when the size matches the facet count in the
/// header (even if the header starts with "solid", as some exporters write), ASCII otherwise.
PolygonSoup readStl(const std::filesystem::path& path) {
  const std::string source = path.string();
  const std::string data = readFile(path);
  PolygonSoup soup;
  VertexWelder welder(soup);

  if (data.size() >= 84) {
    const auto count = readLittleEndian<std::uint32_t>(data.data() + 80);
    if (84 + 50 * static_cast<std::uint64_t>(count) == data.size()) {
      soup.vertices.reserve(count);
      std::array<std::uint32_t, 3> facet;
      for (std::uint32_t f = 0; f < count; ++f) {
        const char* rec = data.data() + 84 + 50 * static_cast<std::size_t>(f) + 12;
        for (int c = 0; c < 3; ++c) {
          facet[c] = welder.add(Vec3f(readLittleEndian<float>(rec + 12 * c),
                                      readLittleEndian<float>(rec + 12 * c + 4),
                                      readLittleEndian<float>(rec + 12 * c + 8)));
        }
        soup.addPolygon(facet);
      }
      return soup;
    }
  }

  std::string_view text = data;
  const std::size_t start = text.find_first_not_of(" \t\r\n");
  if (start == std::string_view::npos || lowercase(std::string(text.substr(start, 5))) != "solid") {
    throw IoError(source + ": not an STL file (neither a binary size match nor 'solid')");
  }
  std::vector<std::uint32_t> loop;
  bool inLoop = false;
  std::size_t lineNumber = 0;
  while (!text.empty()) {
    ++lineNumber;
    const std::size_t end = text.find('\n');
    std::string_view line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view{} : text.substr(end + 1);
    const auto nextToken = [&line]() {
      const std::size_t from = line.find_first_not_of(" \t\r");
      if (from == std::string_view::npos) return std::string_view{};
      const std::size_t to = line.find_first_of(" \t\r", from);
      const std::string_view token = line.substr(from, to - from);
      line = to == std::string_view::npos ? std::string_view{} : line.substr(to);
      return token;
    };
    const std::string keyword = lowercase(std::string(nextToken()));
    const std::string where = source + ":" + std::to_string(lineNumber);
    if (keyword == "outer") {
      if (inLoop) throw IoError(where + ": 'outer loop' inside a loop");
      inLoop = true;
      loop.clear();
    } else if (keyword == "vertex") {
      if (!inLoop) throw IoError(where + ": 'vertex' outside 'outer loop'");
      Vec3f p;
      for (int axis = 0; axis < 3; ++axis) {
        const std::string_view token = nextToken();
        const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), p[axis]);
        if (token.empty() || ec == std::errc::invalid_argument ||
            ptr != token.data() + token.size()) {
          throw IoError(where + ": cannot parse vertex coordinate '" + std::string(token) + "'");
        }
        if (ec == std::errc::result_out_of_range) p[axis] = std::numeric_limits<float>::infinity();
      }
      loop.push_back(welder.add(p));
    } else if (keyword == "endloop") {
      if (!inLoop) throw IoError(where + ": 'endloop' without 'outer loop'");
      inLoop = false;
      soup.addPolygon(loop);  // a loop of n > 3 corners is fan-triangulated like a polygon
    }
    // solid, facet normal, endfacet, endsolid carry nothing we keep.
  }
  if (inLoop) throw IoError(source + ": file ends inside an 'outer loop'");
  return soup;
}

}  // namespace

TriangleMesh loadMesh(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) throw IoError(source + ": no such file");
  if (!std::filesystem::is_regular_file(status)) throw IoError(source + ": not a regular file");

  const std::string extension = lowercase(path.extension().string());
  const bool known =
      extension == ".obj" || extension == ".ply" || extension == ".off" || extension == ".stl";
  if (!known) {
    throw IoError(source + ": unknown mesh extension '" + path.extension().string() +
                  "' (supported: .obj, .ply, .off, .stl)");
  }
  // Readers disagree on an empty file (OBJ: no geometry, PLY: bad header); it is one case.
  if (std::filesystem::file_size(path, ec) == 0 && !ec) {
    throw DataError(source + ": file is empty, mesh has no triangles");
  }

  PolygonSoup soup;
  if (extension == ".obj") {
    soup = readObj(path);
  } else if (extension == ".stl") {
    soup = readStl(path);
  } else {
    soup = readWithOpenMesh(path, lowercase(extension.substr(1)));
  }
  TriangleMesh mesh = triangulate(std::move(soup), source);
  mesh.validate(source);
  return mesh;
}

// ---------------------------------------------------------------------------------------
// PLY output

namespace {

template <typename T>
void writeLittleEndian(std::ostream& out, T value) {
  static_assert(std::is_arithmetic_v<T>);
  std::array<char, sizeof(T)> bytes;
  std::memcpy(bytes.data(), &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(bytes.begin(), bytes.end());
  out.write(bytes.data(), bytes.size());
}

}  // namespace

void savePly(const std::filesystem::path& path, const TriangleMesh& mesh,
             std::span<const float> scalars, std::span<const std::array<std::uint8_t, 3>> colors) {
  const std::string target = path.string();
  const std::size_t n = mesh.vertexCount();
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
  if (mesh.triangleCount() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()) ||
      n > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    throw DataError(target + ": mesh too large for PLY int indices");
  }

  writeFileAtomically(path, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\ncomment written by interaction landscapes\n";
    out << "element vertex " << n << "\nproperty float x\nproperty float y\nproperty float z\n";
    if (!scalars.empty()) out << "property float scalar\n";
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
