#include "il/core/mesh.h"

#include <cmath>
#include <string>

#include "il/core/error.h"

namespace il {

Aabb TriangleMesh::bounds() const {
  Aabb box;
  for (const Vec3f& v : vertices) box.extend(v);
  return box;
}

float TriangleMesh::triangleArea(std::size_t t) const {
  const auto& tri = triangles[t];
  const Vec3f& a = vertices[tri[0]];
  return 0.5f * (vertices[tri[1]] - a).cross(vertices[tri[2]] - a).norm();
}

double TriangleMesh::area() const {
  double sum = 0.0;
  for (std::size_t t = 0; t < triangles.size(); ++t) sum += triangleArea(t);
  return sum;
}

double TriangleMesh::signedVolume() const {
  double v = 0.0;
  for (const auto& t : triangles) {
    const Vec3d a = vertices[t[0]].cast<double>(), b = vertices[t[1]].cast<double>(),
                c = vertices[t[2]].cast<double>();
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

Vec3f TriangleMesh::faceNormal(std::size_t t) const {
  const auto& tri = triangles[t];
  const Vec3f& a = vertices[tri[0]];
  const Vec3f n = (vertices[tri[1]] - a).cross(vertices[tri[2]] - a);
  const float len = n.norm();
  return len > 0.f ? Vec3f(n / len) : Vec3f::Zero();
}

void TriangleMesh::transform(const Affine3f& worldFromObject) {
  for (Vec3f& v : vertices) v = worldFromObject * v;
}

void TriangleMesh::append(const TriangleMesh& other) {
  const auto offset = static_cast<std::uint32_t>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const auto& t : other.triangles) {
    triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  }
}

void TriangleMesh::validate(const std::string& source) const {
  if (triangles.empty()) throw DataError(source + ": mesh has no triangles");
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (!vertices[i].allFinite()) {
      throw DataError(source + ": vertex " + std::to_string(i) + " has a non-finite coordinate");
    }
  }
  bool anyArea = false;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (std::uint32_t index : triangles[t]) {
      if (index >= vertices.size()) {
        throw DataError(source + ": triangle " + std::to_string(t) + " refers to vertex " +
                        std::to_string(index) + " of " + std::to_string(vertices.size()));
      }
    }
    anyArea = anyArea || triangleArea(t) > 0.f;
  }
  if (!anyArea) throw DataError(source + ": every triangle of the mesh has zero area");
}

}  // namespace il
