#pragma once
/// @file
/// @brief Motion particles on a driver's surface by bilateral farthest point sampling
/// (Pirk et al. 2017, "Motion Drivers"; bilateral distance after Chen et al. 2013).
///
/// The method, every decision taken where the paper is silent and measured figures are in
/// docs/motion_sampling.md. In short:
/// - candidates are the mesh vertices, topped up with seeded area-weighted random surface
///   points when the mesh is coarse (see MotionSamplingSettings::candidate_count);
/// - each candidate gets a local feature size (lfs, distance to an approximate medial axis by
///   the shrinking-ball method, drivers/local_feature_size.h) and a density rho = 1/lfs^2;
/// - farthest point sampling picks, from a seeded first candidate, the candidate whose
///   bilateral distance to the picked set is largest, where the bilateral distance between a
///   candidate s and a picked point p is d(s,p) * (rho(s) + rho(p)) / 2 with d Euclidean.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "il/core/mesh.h"
#include "il/core/surface_sampling.h"

namespace il::drivers {

/// Settings of sampleMotionParticles(); scene JSON keys are the field names.
struct MotionSamplingSettings {
  /// Number of motion particles to pick (the paper used up to 2,000).
  std::size_t particle_count = 2000;
  /// true: bilateral distance d * rho (rho = 1/lfs^2); false: plain Euclidean farthest point
  /// sampling (rho = 1).
  bool bilateral = true;
  /// Number of candidate points the particles are picked from; 0 = auto: every mesh vertex
  /// used by a non-degenerate triangle, topped up with area-weighted random surface points to
  /// at least 10 * particle_count. A non-zero value must be >= particle_count; it takes a
  /// seeded subset of the vertices when there are more vertices, else tops them up.
  std::size_t candidate_count = 0;
  /// Seed of the first pick and of the random candidates; same seed, same particles.
  std::uint64_t seed = 1;

  /// @brief Checks the settings.
  /// @param path JSON path of this object, named in the message.
  /// @throw ConfigError naming the field's path and its value when particle_count is 0 or
  ///        candidate_count is non-zero and smaller than particle_count.
  void validate(const std::string& path = "/sampling") const;
};

/// @brief Picks `settings.particle_count` motion particles on `mesh`.
///
/// Works on triangle soups and open meshes (see docs/motion_sampling.md). Deterministic: the
/// same mesh and settings give the same particles, in the same order, at any thread count.
/// @param mesh the driver's surface (rest/bind pose), world units.
/// @param settings see MotionSamplingSettings.
/// @return the particles in pick order, each bound to a triangle by barycentric weights so
///         that it moves with a deforming surface.
/// @throw ConfigError from settings.validate();
/// @throw DataError when the mesh is invalid (TriangleMesh::validate) or has fewer distinct
///        candidate points than particles requested.
std::vector<SurfaceSample> sampleMotionParticles(const TriangleMesh& mesh,
                                                 const MotionSamplingSettings& settings);

namespace detail {

/// Candidate points of sampleMotionParticles(), with a unit normal at each: angle-weighted
/// face normals at vertices; at random surface points the barycentric blend of their
/// triangle's corner normals, smoothed over faces within 45 degrees (creases stay sharp).
struct Candidates {
  std::vector<SurfaceSample> samples;
  std::vector<Vec3f> positions;
  std::vector<Vec3f> normals;
};

/// @brief The candidate set of sampleMotionParticles() (settings validated by the caller).
Candidates motionSamplingCandidates(const TriangleMesh& mesh,
                                    const MotionSamplingSettings& settings);

/// @brief Density rho per candidate for the bilateral distance: (L / lfs)^2 with lfs from
/// localFeatureSize() (shrinking balls on 4 * particle_count candidates, see
/// docs/motion_sampling.md) clamped to [0.5 sqrt(area / particle_count), L], L = the largest
/// lfs (the bounding-box diagonal where a ball found no medial axis). The paper's 1/lfs^2 up
/// to the constant L^2, which changes no comparison.
std::vector<float> bilateralDensity(const TriangleMesh& mesh, const Candidates& candidates,
                                    const MotionSamplingSettings& settings);

/// @brief Farthest point sampling with incremental min-distance updates: each pick lowers
/// the candidates' distances in one TBB pass, at most O(n), skipping blocks of candidates
/// that the pick cannot reach (Morton-ordered blocks with exact distance bounds).
///
/// Picks `first`, then repeatedly the candidate i maximising
/// D(i) = min over picked p of |x_i - x_p| * (rho_i + rho_p) / 2, ties to the lowest index.
/// Stops early when every remaining candidate has D = 0 (all coincide with picked points).
/// @param positions candidate positions.
/// @param rho density per candidate (> 0, finite); all ones gives plain Euclidean sampling.
/// @param count number of picks wanted.
/// @param first index of the first pick (< positions.size()).
/// @return picked indices in pick order.
std::vector<std::uint32_t> farthestPointSampling(const std::vector<Vec3f>& positions,
                                                 const std::vector<float>& rho, std::size_t count,
                                                 std::uint32_t first);

/// @brief Brute-force reference of farthestPointSampling(): every step recomputes every
/// candidate's distance to every picked point, O(count^2 * n). For tests and benchmarks.
std::vector<std::uint32_t> farthestPointSamplingBruteForce(const std::vector<Vec3f>& positions,
                                                           const std::vector<float>& rho,
                                                           std::size_t count, std::uint32_t first);

}  // namespace detail

}  // namespace il::drivers
