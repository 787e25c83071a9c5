#pragma once
/// @file
/// @brief Exact closest surface point and normal queries on a triangle mesh.

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "il/core/mesh.h"

namespace il {

/// Result of a closest-point query.
struct SurfacePoint {
  Vec3f point = Vec3f::Zero();   ///< closest point on the surface
  Vec3f normal = Vec3f::Zero();  ///< unit normal there, see SurfaceQuery::closest
  float distance = 0.f;          ///< |query - point|, world units
  std::uint32_t triangle = 0;    ///< index of the triangle that holds `point`
};

/// @brief Bounding-volume hierarchy over a mesh's non-degenerate triangles.
///
/// Thread safety: after construction every const member may be called concurrently.
/// The mesh is copied; the query does not refer to the caller's mesh afterwards.
class SurfaceQuery {
 public:
  /// @throw DataError when the mesh has no non-degenerate triangle.
  explicit SurfaceQuery(const TriangleMesh& mesh);
  ~SurfaceQuery();
  SurfaceQuery(SurfaceQuery&&) noexcept;
  SurfaceQuery& operator=(SurfaceQuery&&) noexcept;

  /// @brief Closest point on the surface to `query`.
  ///
  /// The normal is the face normal of the closest triangle, flipped to point towards the
  /// query point, so that it is meaningful for triangle soups and open meshes whose winding
  /// is not consistent. For a query on the surface (distance 0, up to a few float ulps of
  /// the mesh's largest coordinate) it is the face normal. Does not throw; a non-finite
  /// query gives an unspecified point.
  SurfacePoint closest(const Vec3f& query) const;

  /// @brief The closest point if the surface comes within `maxDistance` of `query` (the
  /// same point as closest()), nothing otherwise. Subtrees farther than maxDistance are
  /// never visited, so a query far from the surface costs a few box tests.
  std::optional<SurfacePoint> closestWithin(const Vec3f& query, float maxDistance) const;

  /// @brief Every triangle that comes within `maxDistance` of `query`, each with its own
  /// closest point and normal (as closest() gives them), in `out` (cleared first). The
  /// order is the hierarchy's (deterministic for a mesh, not sorted).
  void within(const Vec3f& query, float maxDistance, std::vector<SurfacePoint>& out) const;

  /// Number of triangles in the hierarchy (degenerate ones are left out).
  std::size_t triangleCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  /// Branch and bound from an initial bound on the squared distance; nullopt if no
  /// triangle is within it.
  std::optional<SurfacePoint> search(const Vec3f& query, float bound2) const;
};

/// @brief Brute-force reference: closest point by testing every triangle. O(n) per query;
/// for tests and benchmarks only.
SurfacePoint closestPointBruteForce(const TriangleMesh& mesh, const Vec3f& query);

/// Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3f closestPointOnTriangle(const Vec3f& p, const Vec3f& a, const Vec3f& b, const Vec3f& c);

}  // namespace il
