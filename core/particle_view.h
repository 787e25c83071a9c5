#pragma once
/// @file
/// @brief Zero-copy, read-only view of a driver's motion particles.

#include <cstddef>
#include <cstdint>
#include <span>

#include "il/core/types.h"

namespace il {

/// Stable identifier of a motion particle. Never reused while a run lasts: a respawned
/// particle gets a new id, so that a trajectory never jumps.
using ParticleId = std::uint64_t;

/// @brief Parallel arrays of the current motion particles (structure of arrays).
///
/// The three spans have the same length; element i of each belongs to the same particle.
/// Positions are world coordinates in metres (scene units), velocities in units per second.
/// A view is valid until the owning driver is advanced or destroyed.
struct ParticleView {
  std::span<const ParticleId> ids;
  std::span<const Vec3f> positions;
  std::span<const Vec3f> velocities;

  std::size_t size() const { return ids.size(); }
  bool empty() const { return ids.empty(); }
  /// True when all three arrays have the same length.
  bool consistent() const {
    return positions.size() == ids.size() && velocities.size() == ids.size();
  }
};

}  // namespace il
