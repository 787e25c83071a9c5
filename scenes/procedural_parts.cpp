#include "il/scenes/procedural_parts.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace il::scenes::detail {
namespace {

Vec3f toFloat(const Vec3d& p) {
  return p.cast<float>();
}

void addQuad(TriangleMesh& m, std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
  m.triangles.push_back({a, b, c});
  m.triangles.push_back({a, c, d});
}

/// Left unit normal of the segment a → b in the (r, z) plane.
Vec2d leftNormal(const Vec2d& a, const Vec2d& b) {
  const Vec2d d = (b - a).normalized();
  return Vec2d(-d.y(), d.x());
}

/// Two unit vectors completing `d` to a right-handed frame (u, v, d).
std::pair<Vec3d, Vec3d> frameAround(const Vec3d& d) {
  // The helper axis least aligned with d keeps the cross product well conditioned.
  Vec3d helper = Vec3d::UnitX();
  if (std::abs(d.y()) < std::abs(d.x()) && std::abs(d.y()) <= std::abs(d.z())) {
    helper = Vec3d::UnitY();
  } else if (std::abs(d.z()) < std::abs(d.x()) && std::abs(d.z()) < std::abs(d.y())) {
    helper = Vec3d::UnitZ();
  }
  const Vec3d u = d.cross(helper).normalized();
  return {u, d.cross(u)};
}

}  // namespace

double Params::value(std::string_view name) const {
  return values_[index(name)];
}

const std::string& Params::choice(std::string_view name) const {
  const std::size_t i = index(name);
  return family_.parameters[i].choices.at(static_cast<std::size_t>(values_[i]));
}

std::size_t Params::index(std::string_view name) const {
  for (std::size_t i = 0; i < family_.parameters.size(); ++i) {
    if (family_.parameters[i].name == name) return i;
  }
  // A builder asking for a parameter its table lacks is a programming error, not input.
  throw std::logic_error("builtin family '" + family_.name + "' has no parameter '" +
                         std::string(name) + "'");
}

BuiltinParameter number(std::string name, std::string doc, double min, double max,
                        double defaultValue) {
  BuiltinParameter p;
  p.name = std::move(name);
  p.doc = std::move(doc);
  p.min = min;
  p.max = max;
  p.default_value = defaultValue;
  return p;
}

BuiltinParameter choice(std::string name, std::string doc, std::vector<std::string> choices,
                        int defaultIndex) {
  BuiltinParameter p = number(std::move(name), std::move(doc), 0,
                              static_cast<double>(choices.size()) - 1, defaultIndex);
  p.integer = true;
  p.choices = std::move(choices);
  return p;
}

std::vector<Vec2d> unitCircle(int segments) {
  std::vector<Vec2d> c(static_cast<std::size_t>(segments));
  for (int s = 0; s < segments; ++s) {
    const double phi = 2.0 * std::numbers::pi * s / segments;
    c[static_cast<std::size_t>(s)] = Vec2d(std::cos(phi), std::sin(phi));
  }
  return c;
}

TriangleMesh lathe(std::span<const Vec2d> profile, int segments) {
  TriangleMesh m;
  const auto circle = unitCircle(segments);
  const auto n = static_cast<std::uint32_t>(segments);
  // first[i]: index of profile point i's first vertex; poles have one vertex.
  std::vector<std::uint32_t> first(profile.size());
  for (std::size_t i = 0; i < profile.size(); ++i) {
    first[i] = static_cast<std::uint32_t>(m.vertices.size());
    const Vec2d& p = profile[i];
    if (p.x() == 0.0) {
      m.vertices.push_back(toFloat(Vec3d(0, 0, p.y())));
      continue;
    }
    for (const Vec2d& c : circle)
      m.vertices.push_back(toFloat(Vec3d(p.x() * c.x(), p.x() * c.y(), p.y())));
  }
  for (std::size_t i = 0; i < profile.size(); ++i) {
    const std::size_t j = (i + 1) % profile.size();
    const bool poleI = profile[i].x() == 0.0, poleJ = profile[j].x() == 0.0;
    if (poleI && poleJ) continue;  // a segment along the axis sweeps no surface
    for (std::uint32_t s = 0; s < n; ++s) {
      const std::uint32_t t = (s + 1) % n;
      if (poleI) {
        m.triangles.push_back({first[i], first[j] + t, first[j] + s});
      } else if (poleJ) {
        m.triangles.push_back({first[i] + s, first[i] + t, first[j]});
      } else {
        addQuad(m, first[i] + s, first[i] + t, first[j] + t, first[j] + s);
      }
    }
  }
  return m;
}

std::vector<Vec2d> shellProfile(std::span<const Vec2d> outer, double thickness) {
  const std::size_t n = outer.size();
  std::vector<Vec2d> inner(n);
  for (std::size_t k = 0; k < n; ++k) {
    Vec2d offset;
    if (k == 0) {
      offset = thickness * leftNormal(outer[0], outer[1]);
    } else if (k + 1 == n) {
      offset = thickness * leftNormal(outer[n - 2], outer[n - 1]);
    } else {
      // Mitre: the point at distance `thickness` from both neighbouring segments' lines.
      const Vec2d a = leftNormal(outer[k - 1], outer[k]), b = leftNormal(outer[k], outer[k + 1]);
      const Vec2d m = (a + b).normalized();
      offset = (thickness / m.dot(a)) * m;
    }
    inner[k] = outer[k] + offset;
    if (std::abs(inner[k].x()) < 1e-12) inner[k].x() = 0.0;  // stays a pole
  }
  std::vector<Vec2d> closed(outer.begin(), outer.end());
  closed.insert(closed.end(), inner.rbegin(), inner.rend());
  return closed;
}

TriangleMesh tube(const Vec3d& a, const Vec3d& b, double radius, int segments) {
  TriangleMesh m;
  const auto [u, v] = frameAround((b - a).normalized());
  for (const Vec2d& c : unitCircle(segments)) {
    const Vec3d offset = radius * (c.x() * u + c.y() * v);
    m.vertices.push_back(toFloat(a + offset));
    m.vertices.push_back(toFloat(b + offset));
  }
  const auto centre = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.push_back(toFloat(a));
  m.vertices.push_back(toFloat(b));
  const auto n = static_cast<std::uint32_t>(segments);
  for (std::uint32_t s = 0; s < n; ++s) {
    const std::uint32_t p = 2 * s, q = 2 * ((s + 1) % n);
    addQuad(m, p, q, q + 1, p + 1);
    m.triangles.push_back({centre, q, p});
    m.triangles.push_back({centre + 1, p + 1, q + 1});
  }
  return m;
}

TriangleMesh torusArc(const Vec3d& centre, const Vec3d& axis, const Vec3d& start, double major,
                      double minor, double angle, int pathSegments, int tubeSegments) {
  TriangleMesh m;
  const bool full = angle >= 2.0 * std::numbers::pi - 1e-9;
  const Vec3d e0 = start.normalized(), e1 = axis.cross(e0);
  const int rings = full ? pathSegments : pathSegments + 1;
  const auto cross = unitCircle(tubeSegments);
  std::vector<Vec3d> pathPoints;
  for (int i = 0; i < rings; ++i) {
    const double theta = angle * i / pathSegments;
    const Vec3d radial = std::cos(theta) * e0 + std::sin(theta) * e1;
    const Vec3d c = centre + major * radial;
    pathPoints.push_back(c);
    // (axis, radial, tangent) is right-handed, so this winding faces outwards (as tube()).
    for (const Vec2d& q : cross)
      m.vertices.push_back(toFloat(c + minor * (q.x() * axis + q.y() * radial)));
  }
  const auto n = static_cast<std::uint32_t>(tubeSegments);
  const auto ringCount = static_cast<std::uint32_t>(rings);
  const std::uint32_t links = full ? ringCount : ringCount - 1;
  for (std::uint32_t i = 0; i < links; ++i) {
    const std::uint32_t a = i * n, b = ((i + 1) % ringCount) * n;
    for (std::uint32_t s = 0; s < n; ++s) {
      const std::uint32_t t = (s + 1) % n;
      addQuad(m, a + s, a + t, b + t, b + s);
    }
  }
  if (!full) {
    const auto c0 = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.push_back(toFloat(pathPoints.front()));
    m.vertices.push_back(toFloat(pathPoints.back()));
    const std::uint32_t last = (ringCount - 1) * n;
    for (std::uint32_t s = 0; s < n; ++s) {
      const std::uint32_t t = (s + 1) % n;
      m.triangles.push_back({c0, t, s});
      m.triangles.push_back({c0 + 1, last + s, last + t});
    }
  }
  return m;
}

TriangleMesh hexahedron(const std::array<Vec3d, 8>& corners) {
  TriangleMesh m;
  for (const Vec3d& c : corners) m.vertices.push_back(toFloat(c));
  // The faces of makeBox, outward for a right-handed corner order.
  const std::uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                     {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) addQuad(m, q[0], q[1], q[2], q[3]);
  return m;
}

void placeCanonically(TriangleMesh& mesh) {
  const Aabb box = mesh.bounds();
  const Vec3f shift(-0.5f * (box.min().x() + box.max().x()),
                    -0.5f * (box.min().y() + box.max().y()), -box.min().z());
  for (Vec3f& v : mesh.vertices) v += shift;
}

}  // namespace il::scenes::detail
