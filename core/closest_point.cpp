#include "il/core/closest_point.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "il/core/error.h"
#include "il/core/surface_hierarchy.h"

// Why not Eigen's unsupported KdBVH + BVMinimize: it is a binary tree of per-triangle
// boxes whose frontier lives in a std::priority_queue (allocated per query) and it tests
// one triangle per callback. On a 50k-triangle sphere, queries 0 to 0.5 radii outside,
// it took 4.5 to 25 us per query against 1.2 to 4 us for the 4-wide hierarchy below,
// which tests four boxes or four triangles per step with SIMD and keeps everything in
// two flat arrays. The build (binned SAH, then collapsed to 4-wide) is O(n log n).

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

using detail::F4;
using detail::Hierarchy;
using detail::kStackSize;
using detail::Packet;
using detail::WideNode;

/// Squared distances from p to the packet's four triangles, in float and without branches.
///
/// The traversal only needs to rank triangles; Ericson's region tests are branches that
/// random queries mispredict, and they would serialise the four lanes. Here p is over the
/// triangle when it lies on the inner side of the three edge planes, (n x e)·(p - v) >= 0;
/// then the distance is its height over the plane; otherwise the closest point is on the
/// boundary, and the least of the three segment distances is exact.
/// Errors are a few ulps of |p - corner|, unlike Ericson's float form, whose differences
/// of products lose (|p - a| / edge)^2 ulps for a query far from a small triangle.
inline F4 distance2(const Packet& t, float px, float py, float pz) {
  const F4 pax = px - t.ax, pay = py - t.ay, paz = pz - t.az;
  const F4 pbx = px - t.bx, pby = py - t.by, pbz = pz - t.bz;
  const F4 pcx = px - t.cx, pcy = py - t.cy, pcz = pz - t.cz;
  const F4 e0x = t.bx - t.ax, e0y = t.by - t.ay, e0z = t.bz - t.az;
  const F4 e1x = t.cx - t.bx, e1y = t.cy - t.by, e1z = t.cz - t.bz;
  const F4 e2x = t.ax - t.cx, e2y = t.ay - t.cy, e2z = t.az - t.cz;

  // (n x e)·(p - v). The lambdas return F4, not `auto`: an Eigen expression returned by
  // value would still refer to the lambda's locals.
  const auto inner = [&t](const F4& ex, const F4& ey, const F4& ez, const F4& vx, const F4& vy,
                          const F4& vz) -> F4 {
    return (t.ny * ez - t.nz * ey) * vx + (t.nz * ex - t.nx * ez) * vy +
           (t.nx * ey - t.ny * ex) * vz;
  };
  const F4 inside = inner(e0x, e0y, e0z, pax, pay, paz)
                        .min(inner(e1x, e1y, e1z, pbx, pby, pbz))
                        .min(inner(e2x, e2y, e2z, pcx, pcy, pcz));

  const auto segment2 = [](const F4& vx, const F4& vy, const F4& vz, const F4& ex, const F4& ey,
                           const F4& ez) -> F4 {
    const F4 s = ((vx * ex + vy * ey + vz * ez) / (ex * ex + ey * ey + ez * ez)).max(0.f).min(1.f);
    const F4 dx = vx - s * ex, dy = vy - s * ey, dz = vz - s * ez;
    return dx * dx + dy * dy + dz * dz;
  };
  const F4 edges = segment2(pax, pay, paz, e0x, e0y, e0z)
                       .min(segment2(pbx, pby, pbz, e1x, e1y, e1z))
                       .min(segment2(pcx, pcy, pcz, e2x, e2y, e2z));
  const F4 h = t.nx * pax + t.ny * pay + t.nz * paz;
  return (inside >= 0.f).select(h * h, edges);
}

/// The exact (double precision) closest point to p on one lane's triangle.
inline Vec3dLocal exactClosest(const Packet& packet, std::uint32_t lane, const Vec3dLocal& p) {
  return closestOnTriangle(p, Vec3dLocal(packet.ax[lane], packet.ay[lane], packet.az[lane]),
                           Vec3dLocal(packet.bx[lane], packet.by[lane], packet.bz[lane]),
                           Vec3dLocal(packet.cx[lane], packet.cy[lane], packet.cz[lane]));
}

/// Squared distances from p to the four child boxes.
inline F4 boxDistance2(const WideNode& n, float px, float py, float pz) {
  const F4 dx = (n.loX - px).max(px - n.hiX).max(0.f);
  const F4 dy = (n.loY - py).max(py - n.hiY).max(0.f);
  const F4 dz = (n.loZ - pz).max(pz - n.hiZ).max(0.f);
  return dx * dx + dy * dy + dz * dz;
}

/// Asks for a child's memory as soon as it is pushed: traversal is a chain of dependent
/// loads, and by the time a farther child is popped its cache lines have arrived.
inline void prefetch(std::int32_t child, const std::vector<WideNode>& nodes,
                     const std::vector<Packet>& packets) {
#if defined(__GNUC__) || defined(__clang__)
  const char* at = child >= 0
                       ? reinterpret_cast<const char*>(&nodes[static_cast<std::size_t>(child)])
                       : reinterpret_cast<const char*>(&packets[static_cast<std::size_t>(~child)]);
  const std::size_t size = child >= 0 ? sizeof(WideNode) : sizeof(Packet);
  for (std::size_t offset = 0; offset < size; offset += 64) __builtin_prefetch(at + offset);
#else
  (void)child, (void)nodes, (void)packets;
#endif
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
  Hierarchy tree;
  std::size_t triangleCount = 0;
  float onSurface = 0.f;
  float scale = 0.f;  // largest absolute vertex coordinate
  // Rounding of the float distance test, per unit of coordinate magnitude: a generous
  // multiple of the ~10 roundings along its longest chain, counted twice because both the
  // best triangle's and a rival's distance may be off.
  float slackPerUnit = 64.f * std::numeric_limits<float>::epsilon();

  /// Bound on the float distance test's rounding for a query at `q`.
  float slack(const Vec3f& q) const { return slackPerUnit * (q.cwiseAbs().maxCoeff() + scale); }
};

SurfaceQuery::SurfaceQuery(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  mesh.validate("SurfaceQuery");
  std::vector<std::uint32_t> order;
  order.reserve(mesh.triangleCount());
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    // A degenerate triangle has no normal, and its points lie on its neighbours' edges.
    if (mesh.triangleArea(t) > 0.f) order.push_back(static_cast<std::uint32_t>(t));
  }
  if (order.empty()) throw DataError("SurfaceQuery: mesh has no non-degenerate triangle");
  if (order.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    throw DataError("SurfaceQuery: mesh has too many triangles");
  }
  impl_->triangleCount = order.size();
  impl_->tree = detail::buildSurfaceHierarchy(mesh, order);
  const Aabb bounds = mesh.bounds();
  impl_->onSurface = onSurfaceTolerance(bounds);
  impl_->scale = std::max(bounds.min().cwiseAbs().maxCoeff(), bounds.max().cwiseAbs().maxCoeff());
}

SurfaceQuery::~SurfaceQuery() = default;
SurfaceQuery::SurfaceQuery(SurfaceQuery&&) noexcept = default;
SurfaceQuery& SurfaceQuery::operator=(SurfaceQuery&&) noexcept = default;

std::size_t SurfaceQuery::triangleCount() const {
  return impl_->triangleCount;
}

SurfacePoint SurfaceQuery::closest(const Vec3f& query) const {
  // An infinite bound always finds a triangle (the mesh has one, see the constructor).
  return *search(query, std::numeric_limits<float>::infinity());
}

std::optional<SurfacePoint> SurfaceQuery::closestWithin(const Vec3f& query,
                                                        float maxDistance) const {
  if (!(maxDistance >= 0.f)) return std::nullopt;
  const float slack = impl_->slack(query);
  const float reach = maxDistance + slack;
  std::optional<SurfacePoint> found = search(query, reach * reach);
  if (found && !(found->distance <= maxDistance)) found.reset();
  return found;
}

void SurfaceQuery::within(const Vec3f& query, float maxDistance,
                          std::vector<SurfacePoint>& out) const {
  out.clear();
  if (!(maxDistance >= 0.f)) return;
  const std::vector<WideNode>& nodes = impl_->tree.nodes;
  const std::vector<Packet>& packets = impl_->tree.packets;
  const float px = query.x(), py = query.y(), pz = query.z();
  const Vec3dLocal p = query.cast<double>();
  // Boxes and float distances within slack of the bound are kept (see search), the exact
  // double distance decides.
  const float slack = impl_->slack(query);
  const float keep = maxDistance + slack, keep2 = keep * keep;
  const double max2 = double(maxDistance) * maxDistance;
  std::array<std::int32_t, kStackSize> stack;
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const std::int32_t child = stack[--top];
    if (child < 0) {
      const Packet& packet = packets[static_cast<std::size_t>(~child)];
      const F4 d = distance2(packet, px, py, pz);
      for (std::uint32_t lane = 0; lane < packet.count; ++lane) {
        if (!(d[lane] <= keep2)) continue;
        const Vec3dLocal q = exactClosest(packet, lane, p);
        const double e2 = (p - q).squaredNorm();
        if (!(e2 <= max2)) continue;
        SurfacePoint hit;
        hit.point = q.cast<float>();
        hit.distance = static_cast<float>(std::sqrt(e2));
        hit.triangle = packet.source[lane];
        hit.normal = orientedNormal(Vec3f(packet.nx[lane], packet.ny[lane], packet.nz[lane]), query,
                                    hit.point, impl_->onSurface);
        out.push_back(hit);
      }
      continue;
    }
    const WideNode& node = nodes[static_cast<std::size_t>(child)];
    const F4 boxes = boxDistance2(node, px, py, pz);
    for (int k = 0; k < 4; ++k)
      if (boxes[k] <= keep2) stack[top++] = node.child[k];
  }
}

std::optional<SurfacePoint> SurfaceQuery::search(const Vec3f& query, float bound2) const {
  const std::vector<WideNode>& nodes = impl_->tree.nodes;
  const std::vector<Packet>& packets = impl_->tree.packets;
  const float px = query.x(), py = query.y(), pz = query.z();
  const Vec3dLocal p = query.cast<double>();

  // The float distances rank triangles only up to their rounding, `slack` (a bound on it,
  // from the magnitudes involved). Every triangle whose float distance is within slack of
  // the best one is settled by the exact double routine, and subtrees are kept while their
  // box is within slack too. The answer is therefore the exact closest triangle (lowest
  // index among exact ties), the same one the brute-force reference finds, whatever the
  // shape of the tree.
  const float slack = impl_->slack(query);
  float bestFast2 = std::numeric_limits<float>::infinity();
  float keep2 = bound2;  // (sqrt(bestFast2) + slack)^2 once a triangle was seen
  double bestExact2 = std::numeric_limits<double>::infinity();
  Vec3dLocal bestPoint = Vec3dLocal::Zero();
  std::uint32_t bestPacket = 0;
  std::uint32_t bestLane = 0;

  // Branch and bound over a fixed stack of (child, box distance), nearest on top, so that a
  // subtree is dropped without touching its memory once the bound has shrunk below its box.
  std::array<std::pair<std::int32_t, float>, kStackSize> stack;
  int top = 0;
  stack[top++] = {0, 0.f};
  while (top > 0) {
    const auto [child, d2] = stack[--top];
    if (!(d2 <= keep2)) continue;
    if (child < 0) {
      const auto index = static_cast<std::uint32_t>(~child);
      const Packet& packet = packets[index];
      const F4 d = distance2(packet, px, py, pz);
      const float m = d.minCoeff();
      if (m < bestFast2 && m <= bound2) {
        bestFast2 = m;
        const float reach = std::sqrt(m) + slack;
        keep2 = std::min(bound2, std::max(reach * reach, m));  // the best lane is settled
      }
      for (std::uint32_t lane = 0; lane < packet.count; ++lane) {
        if (!(d[lane] <= keep2)) continue;
        const Vec3dLocal q = exactClosest(packet, lane, p);
        const double e2 = (p - q).squaredNorm();
        if (e2 < bestExact2 ||
            (e2 == bestExact2 && packet.source[lane] < packets[bestPacket].source[bestLane])) {
          bestExact2 = e2;
          bestPoint = q;
          bestPacket = index;
          bestLane = lane;
        }
      }
      continue;
    }
    const WideNode& node = nodes[static_cast<std::size_t>(child)];
    const F4 boxes = boxDistance2(node, px, py, pz);
    // Push the hits farthest first (insertion into a run sorted by decreasing distance).
    const int base = top;
    for (int k = 0; k < 4; ++k) {
      const float bk = boxes[k];
      if (!(bk <= keep2)) continue;
      int i = top++;
      while (i > base && stack[i - 1].second < bk) {
        stack[i] = stack[i - 1];
        --i;
      }
      stack[i] = {node.child[k], bk};
      prefetch(node.child[k], nodes, packets);
    }
  }

  if (bestExact2 == std::numeric_limits<double>::infinity()) return std::nullopt;
  const Packet& packet = packets[bestPacket];
  SurfacePoint result;
  result.point = bestPoint.cast<float>();
  result.distance = static_cast<float>(std::sqrt(bestExact2));
  result.triangle = packet.source[bestLane];
  result.normal =
      orientedNormal(Vec3f(packet.nx[bestLane], packet.ny[bestLane], packet.nz[bestLane]), query,
                     result.point, impl_->onSurface);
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
