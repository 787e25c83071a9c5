#pragma once
/// @file
/// @brief Poisson-disk sampling of a triangle mesh surface by dart throwing (paper,
/// "Sensor Placement and Particle Tracking").

#include <cstdint>
#include <vector>

#include "il/core/mesh.h"

namespace il::landscape {

/// @brief Draws area-weighted candidates (core::AreaSampler, the paper's triangle formula)
/// and keeps each one farther than `minDistance` from every sample kept so far.
///
/// Neighbour tests go through a spatial hash with cells of edge ~minDistance (27 cells), so the
/// cost is O(candidates). Candidates tried: dartsPerSample * area / minDistance^2. Deterministic
/// for a seed. Samples at distance exactly c are rejected (kept ones are > c).
/// @throw ConfigError when minDistance or dartsPerSample is <= 0 or not finite, or when
///        more than 1e9 candidates would be needed; DataError when the mesh is unusable
///        (no triangles, zero area, bad index, non-finite vertex).
std::vector<Vec3f> poissonDiskSamples(const TriangleMesh& mesh, float minDistance,
                                      float dartsPerSample, std::uint64_t seed);

/// Same candidates, same acceptance, O(n^2) test against every kept sample. Reference only.
std::vector<Vec3f> poissonDiskSamplesBruteForce(const TriangleMesh& mesh, float minDistance,
                                                float dartsPerSample, std::uint64_t seed);

}  // namespace il::landscape
