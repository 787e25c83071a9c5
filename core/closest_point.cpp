#include "core/closest_point.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "core/error.h"

// Why not Eigen's unsupported KdBVH + BVMinimize: BVMinimize keeps its frontier in a
// std::priority_queue that allocates on every query and calls the user's minimizer through
// one more layer per node; measured on a 50k-triangle sphere it was several times slower
// than the flat hierarchy below (see tests/bench/closest_point_bench.cpp for the flat
// figure). The flat version is ~150 lines and keeps nodes and triangles contiguous.

namespace il {

namespace {

using Vec3dLocal = Eigen::Vector3d;

/// Closest point on segment [a, b] to p, in double.
Vec3dLocal closestOnSegment(const Vec3dLocal& p, const Vec3dLocal& a, const Vec3dLocal& b) {
  const Vec3dLocal ab = b - a;
  const double len2 = ab.squaredNorm();
  if (!(len2 > 0.0)) return a;
  const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return a + t * ab;
}

/// Ericson 5.1.5 in double. Inputs are floats, so differences and dot products in double
/// lose almost nothing; that is what keeps slivers (nearly parallel edges, where va+vb+vc
/// is a difference of nearly equal products) from throwing the point off the triangle.
/// Zero denominators, which only a degenerate triangle produces, fall back to its edges.
Vec3dLocal closestOnTriangle(const Vec3dLocal& p, const Vec3dLocal& a, const Vec3dLocal& b,
                             const Vec3dLocal& c) {
  const Vec3dLocal ab = b - a;
  const Vec3dLocal ac = c - a;
  const Vec3dLocal ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;

  const Vec3dLocal bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 && d1 - d3 > 0.0) return a + (d1 / (d1 - d3)) * ab;

  const Vec3dLocal cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 && d2 - d6 > 0.0) return a + (d2 / (d2 - d6)) * ac;

  const double va = d3 * d6 - d5 * d4;
  const double e = d4 - d3;
  const double f = d5 - d6;
  if (va <= 0.0 && e >= 0.0 && f >= 0.0 && e + f > 0.0) return b + (e / (e + f)) * (c - b);

  const double sum = va + vb + vc;
  if (sum > 0.0 && va >= 0.0 && vb >= 0.0 && vc >= 0.0) {
    return a + ab * (vb / sum) + ac * (vc / sum);
  }
  // Only reached for (near-)degenerate input where the region tests disagree by rounding:
  // the closest point then lies on the boundary.
  const Vec3dLocal q0 = closestOnSegment(p, a, b);
  const Vec3dLocal q1 = closestOnSegment(p, b, c);
  const Vec3dLocal q2 = closestOnSegment(p, c, a);
  const double e0 = (p - q0).squaredNorm();
  const double e1 = (p - q1).squaredNorm();
  const double e2 = (p - q2).squaredNorm();
  if (e0 <= e1 && e0 <= e2) return q0;
  return e1 <= e2 ? q1 : q2;
}

/// What a leaf visit reads for one triangle: its corners and its own box. The box is a
/// cheap lower bound on the distance that skips most exact tests (a leaf box is looser
/// than the boxes of the triangles in it).
struct LeafTriangle {
  Vec3f a, b, c;
  Vec3f lo, hi;
};

/// 32-byte node. Inner node: children are this + 1 and `right`; leaf: `count` triangles
/// from `first`.
struct Node {
  Vec3f lo = Vec3f::Zero();
  std::uint32_t firstOrRight = 0;
  Vec3f hi = Vec3f::Zero();
  std::uint32_t count = 0;  // 0 for an inner node
};

#ifndef IL_BVH_LEAF
constexpr std::uint32_t kLeafSize = 4;
#else
constexpr std::uint32_t kLeafSize = IL_BVH_LEAF;
#endif
constexpr int kMaxDepth = 64;  // median splits halve: depth <= log2(2^32) + 1

inline float boxDistance2(const Vec3f& lo, const Vec3f& hi, const Vec3f& p) {
  const Vec3f d = (lo - p).cwiseMax(p - hi).cwiseMax(0.f);
  return d.squaredNorm();
}

/// Face normal, flipped towards the query unless the query is on the surface.
Vec3f orientedNormal(const Vec3f& faceNormal, const Vec3f& query, const Vec3f& point,
                     float onSurface) {
  const Vec3f toQuery = query - point;
  if (toQuery.squaredNorm() <= onSurface * onSurface) return faceNormal;
  return toQuery.dot(faceNormal) < 0.f ? Vec3f(-faceNormal) : faceNormal;
}

/// Distance under which a query counts as on the surface: a few float ulps of the largest
/// coordinate, the rounding a point computed on a triangle carries.
float onSurfaceTolerance(const Aabb& box) {
  if (box.isEmpty()) return 0.f;
  const float scale = std::max(box.min().cwiseAbs().maxCoeff(), box.max().cwiseAbs().maxCoeff());
  return 8.f * std::numeric_limits<float>::epsilon() * scale;
}

}  // namespace

Vec3f closestPointOnTriangle(const Vec3f& p, const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  return closestOnTriangle(p.cast<double>(), a.cast<double>(), b.cast<double>(), c.cast<double>())
      .cast<float>();
}

struct SurfaceQuery::Impl {
  std::vector<Node> nodes;
  std::vector<LeafTriangle> triangles;  // in leaf order
  std::vector<Vec3f> normals;           // face normals, leaf order
  std::vector<std::uint32_t> source;    // index into the caller's mesh, leaf order
  float onSurface = 0.f;

  std::uint32_t build(std::vector<std::uint32_t>& order, const std::vector<Vec3f>& centroids,
                      std::uint32_t begin, std::uint32_t end, const TriangleMesh& mesh) {
    const auto index = static_cast<std::uint32_t>(nodes.size());
    nodes.push_back({});
    Aabb box;
    Aabb centroidBox;
    for (std::uint32_t i = begin; i < end; ++i) {
      const auto& tri = mesh.triangles[order[i]];
      for (const std::uint32_t v : tri) box.extend(mesh.vertices[v]);
      centroidBox.extend(centroids[order[i]]);
    }
    nodes[index].lo = box.min();
    nodes[index].hi = box.max();
    if (end - begin <= kLeafSize) {
      nodes[index].firstOrRight = begin;
      nodes[index].count = end - begin;
      return index;
    }
    // Median split along the widest centroid axis: always halves, so the depth is bounded
    // even when centroids coincide, and the build is O(n log n).
    int axis = 0;
    centroidBox.sizes().maxCoeff(&axis);
    const std::uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](std::uint32_t l, std::uint32_t r) {
                       return centroids[l][axis] < centroids[r][axis] ||
                              (centroids[l][axis] == centroids[r][axis] && l < r);
                     });
    build(order, centroids, begin, mid, mesh);
    const std::uint32_t right = build(order, centroids, mid, end, mesh);
    nodes[index].firstOrRight = right;
    nodes[index].count = 0;
    return index;
  }
};

SurfaceQuery::SurfaceQuery(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  mesh.validate("SurfaceQuery");
  std::vector<std::uint32_t> order;
  order.reserve(mesh.triangleCount());
  std::vector<Vec3f> centroids(mesh.triangleCount());
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    if (!(mesh.triangleArea(t) > 0.f)) continue;  // a degenerate triangle has no normal
    const auto& tri = mesh.triangles[t];
    centroids[t] = (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.f;
    order.push_back(static_cast<std::uint32_t>(t));
  }
  if (order.empty()) throw DataError("SurfaceQuery: mesh has no non-degenerate triangle");
  if (order.size() > std::numeric_limits<std::uint32_t>::max() / 2) {
    throw DataError("SurfaceQuery: mesh has too many triangles");
  }

  impl_->nodes.reserve(2 * order.size() / kLeafSize + 1);
  impl_->build(order, centroids, 0, static_cast<std::uint32_t>(order.size()), mesh);
  impl_->triangles.reserve(order.size());
  impl_->normals.reserve(order.size());
  impl_->source = order;
  for (const std::uint32_t t : order) {
    const auto& tri = mesh.triangles[t];
    const Vec3f& a = mesh.vertices[tri[0]];
    const Vec3f& b = mesh.vertices[tri[1]];
    const Vec3f& c = mesh.vertices[tri[2]];
    impl_->triangles.push_back({a, b, c, a.cwiseMin(b).cwiseMin(c), a.cwiseMax(b).cwiseMax(c)});
    impl_->normals.push_back(mesh.faceNormal(t));
  }
  impl_->onSurface = onSurfaceTolerance(mesh.bounds());
}

SurfaceQuery::~SurfaceQuery() = default;
SurfaceQuery::SurfaceQuery(SurfaceQuery&&) noexcept = default;
SurfaceQuery& SurfaceQuery::operator=(SurfaceQuery&&) noexcept = default;

std::size_t SurfaceQuery::triangleCount() const {
  return impl_->triangles.size();
}

SurfacePoint SurfaceQuery::closest(const Vec3f& query) const {
  const std::vector<Node>& nodes = impl_->nodes;
  const std::vector<LeafTriangle>& triangles = impl_->triangles;
  const Vec3dLocal p = query.cast<double>();

  double best2 = std::numeric_limits<double>::infinity();
  Vec3dLocal bestPoint = Vec3dLocal::Zero();
  std::uint32_t bestTriangle = 0;

  // Branch and bound, nearer child first; the farther one waits on a fixed stack with its
  // box distance so that it is dropped without a second box test once best2 shrinks.
  std::array<std::pair<std::uint32_t, float>, kMaxDepth> stack;
  int top = 0;
  std::uint32_t current = 0;
  while (true) {
    const Node& node = nodes[current];
    if (node.count > 0) {
      for (std::uint32_t i = node.firstOrRight; i < node.firstOrRight + node.count; ++i) {
        const LeafTriangle& tri = triangles[i];
        if (boxDistance2(tri.lo, tri.hi, query) > best2) continue;
        const Vec3dLocal q =
            closestOnTriangle(p, tri.a.cast<double>(), tri.b.cast<double>(), tri.c.cast<double>());
        const double d2 = (p - q).squaredNorm();
        if (d2 < best2) {
          best2 = d2;
          bestPoint = q;
          bestTriangle = i;
        }
      }
    } else {
      std::uint32_t nearChild = current + 1;
      std::uint32_t farChild = node.firstOrRight;
      float nearD2 = boxDistance2(nodes[nearChild].lo, nodes[nearChild].hi, query);
      float farD2 = boxDistance2(nodes[farChild].lo, nodes[farChild].hi, query);
      if (farD2 < nearD2) {
        std::swap(nearChild, farChild);
        std::swap(nearD2, farD2);
      }
      if (nearD2 <= best2) {
        if (farD2 <= best2) stack[top++] = {farChild, farD2};
        current = nearChild;
        continue;
      }
    }
    // Pop the next subtree that can still hold something closer.
    bool found = false;
    while (top > 0) {
      const auto [next, d2] = stack[--top];
      if (d2 <= best2) {
        current = next;
        found = true;
        break;
      }
    }
    if (!found) break;
  }

  SurfacePoint result;
  result.point = bestPoint.cast<float>();
  result.distance = static_cast<float>(std::sqrt(best2));
  result.triangle = impl_->source[bestTriangle];
  result.normal = orientedNormal(impl_->normals[bestTriangle], query, result.point, impl_->onSurface);
  return result;
}

SurfacePoint closestPointBruteForce(const TriangleMesh& mesh, const Vec3f& query) {
  const Vec3dLocal p = query.cast<double>();
  double best2 = std::numeric_limits<double>::infinity();
  Vec3dLocal bestPoint = Vec3dLocal::Zero();
  std::size_t bestTriangle = mesh.triangleCount();
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    if (!(mesh.triangleArea(t) > 0.f)) continue;  // same rule as SurfaceQuery
    const auto& tri = mesh.triangles[t];
    const Vec3dLocal q = closestOnTriangle(p, mesh.vertices[tri[0]].cast<double>(),
                                           mesh.vertices[tri[1]].cast<double>(),
                                           mesh.vertices[tri[2]].cast<double>());
    const double d2 = (p - q).squaredNorm();
    if (d2 < best2) {
      best2 = d2;
      bestPoint = q;
      bestTriangle = t;
    }
  }
  if (bestTriangle == mesh.triangleCount()) {
    throw DataError("closestPointBruteForce: mesh has no non-degenerate triangle");
  }
  SurfacePoint result;
  result.point = bestPoint.cast<float>();
  result.distance = static_cast<float>(std::sqrt(best2));
  result.triangle = static_cast<std::uint32_t>(bestTriangle);
  result.normal = orientedNormal(mesh.faceNormal(bestTriangle), query, result.point,
                                 onSurfaceTolerance(mesh.bounds()));
  return result;
}

}  // namespace il
