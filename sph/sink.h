#pragma once
/// @file
/// @brief Sinks that delete fluid particles: sink boxes, a domain kill box and lifetimes.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "il/core/particle_view.h"
#include "il/core/types.h"

namespace il::sph {

class Solver;

/// @brief An axis-aligned box in metres (scene keys `min`, `max`).
struct RegionBox {
  Vec3d min = Vec3d::Zero();
  Vec3d max = Vec3d::Zero();

  Aabb aabb() const { return Aabb(min.cast<float>(), max.cast<float>()); }
  /// @throw ConfigError naming `path`/min or /max when a corner is not finite or
  ///        min is not below max on every axis.
  void validate(const std::string& path) const;
};

/// Particles deleted so far, by cause.
struct DeletionCounts {
  std::uint64_t sink = 0;      ///< inside a sink box
  std::uint64_t killBox = 0;   ///< outside the domain kill box (wind-tunnel outlet included)
  std::uint64_t lifetime = 0;  ///< older than their emitter's lifetime
  std::uint64_t total() const { return sink + killBox + lifetime; }
};

/// @brief Deletes the fluid particles that are inside a sink box, outside the kill box or
/// past their death time, through Solver::removeParticles (the solver compacts its arrays).
///
/// Death times are stored per particle id (ids are dense counters that are never reused),
/// so they survive the solver's Morton sorting without a permutation callback.
class ParticleSinks {
 public:
  ParticleSinks() = default;
  /// @param sinks boxes whose contents are deleted every step.
  /// @param killBox when set, particles outside it are deleted.
  ParticleSinks(std::vector<RegionBox> sinks, std::optional<RegionBox> killBox);

  /// Narrows the kill box to its intersection with `box` (a wind tunnel adds its own).
  void restrictKillBox(const Aabb& box);
  const std::optional<Aabb>& killBox() const { return killBox_; }

  /// Particle `id` is deleted by the first apply() at or after `deathSeconds`.
  void setDeathTime(ParticleId id, double deathSeconds);

  /// @brief Deletes what is due at the solver's current time. @return particles deleted.
  std::size_t apply(Solver& solver);

  const DeletionCounts& deleted() const { return counts_; }

 private:
  std::vector<Aabb> sinks_;
  std::optional<Aabb> killBox_;
  std::vector<double> deathSeconds_;  // by id; +inf = immortal
  std::size_t mortal_ = 0;            // ids with a finite death time still alive
  std::vector<std::uint8_t> keep_;
  DeletionCounts counts_;
};

}  // namespace il::sph
