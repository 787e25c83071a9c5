#pragma once
/// @file
/// @brief Local feature size of an oriented point set by the shrinking-ball method
/// (Ma, Bae, Kim, "3D medial axis point approximation using nearest neighbors and the normal
/// field", The Visual Computer 2012).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "il/core/types.h"

namespace il::drivers {

/// Options of localFeatureSize().
struct LocalFeatureSizeOptions {
  /// Largest ball radius, world units: the value where no medial axis is found in a direction
  /// (a convex object's outside, an open sheet). <= 0: the diagonal of the points' bounding box.
  float max_radius = 0.f;
  /// Shrinking steps per ball before the current radius is accepted. Ma et al. report
  /// convergence in a handful of steps; the cap only bounds the work on noisy input.
  int max_iterations = 32;
  /// Denoising (Ma et al.'s "preserve" angle): a shrink towards point q is refused, and the
  /// current radius kept, when the angle p-c-q at the new centre c is below this, degrees.
  /// Such a q is a near neighbour of p off p's tangent plane only by facetting or noise
  /// (a facet point next to a vertex of a tessellated sphere), not a feature across the shape.
  float min_separation_degrees = 20.f;
  /// 0: every point's ball is shrunk against all points. N > 0 and more points than N: the
  /// balls of a seeded random subset of N points are shrunk against that subset, and every
  /// other point takes the lfs of its nearest subset point. lfs is 1-Lipschitz on the
  /// surface, so this costs an error of about the subset's spacing, sqrt(area / N), and
  /// saves most of the work (each ball takes several nearest queries whose centres, near the
  /// medial axis, are almost equidistant from many points: the kd-tree's worst case).
  std::size_t max_ball_points = 0;
  /// Seed of the subset (max_ball_points).
  std::uint64_t seed = 1;

  /// @throw ConfigError naming `path` and the value when max_radius is not finite,
  ///        max_iterations < 1 or min_separation_degrees is outside [0, 90).
  void validate(const std::string& path = "/lfs") const;
};

/// @brief Distance of each point to an approximate medial axis of the point set.
///
/// For point p with unit normal n a ball tangent at p with centre p - r n starts at
/// r = max_radius and shrinks: while the nearest other point q to the centre lies strictly
/// inside the ball, r becomes the radius of the ball tangent at p through q,
/// r = |p - q|^2 / (2 n.(p - q)). The medial axis has an inner and an outer sheet (Amenta et al.
/// 1998), so the ball is shrunk on both sides of the surface and the smaller radius is the lfs.
/// That also makes the result independent of the normal's sign, so triangle soups with
/// inconsistent winding work. Points that coincide with p (duplicated vertices) are never
/// "inside" its ball. A zero normal gives max_radius. Shrinks towards near neighbours that
/// only facetting puts inside the ball are refused (min_separation_degrees).
///
/// Deterministic and thread-count independent: each point is computed on its own against one
/// kd-tree (nanoflann, built serially).
/// @param points surface points, world units.
/// @param normals unit normal per point (sign irrelevant), same size as points.
/// @return lfs per point in (0, max_radius], world units (all 0 when every point coincides).
/// @throw ConfigError from options.validate(); DataError when the sizes differ.
std::vector<float> localFeatureSize(const std::vector<Vec3f>& points,
                                    const std::vector<Vec3f>& normals,
                                    const LocalFeatureSizeOptions& options = {});

}  // namespace il::drivers
