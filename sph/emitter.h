#pragma once
/// @file
/// @brief Emitters that add fluid particles while the solver runs: a box emitter and a
/// circular nozzle.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "il/core/particle_view.h"
#include "il/core/types.h"

namespace il::sph {

class Solver;

/// @brief When an emitter runs and how long its particles live.
struct EmissionTiming {
  double start_seconds = 0.0;
  /// Emission stops here; infinity (the default, or no key in a scene) = never.
  double stop_seconds = std::numeric_limits<double>::infinity();
  /// Particles are deleted this long after their emission; 0 = they live forever.
  double lifetime_seconds = 0.0;

  /// @throw ConfigError naming `path`/field.
  void validate(const std::string& path) const;
};

/// @brief Emits particles on the lattice sites of a box that no particle occupies.
///
/// The sites are those of Solver::addFluidBlock (spacing 2r, the first r inside `min`). A
/// site is free when no fluid particle is closer than 1.8 r, so emitted particles never
/// overlap each other or the fluid already there. Rate: `rate_per_second` particles/s, or
/// `volume_flow_m3_per_second` / (2r)^3; with both 0 the box is refilled completely at every
/// step. Free sites are taken in a fixed shuffled order (seeded), so a slow rate spreads
/// over the box instead of growing from one corner. A budget that finds no free site is not
/// saved up beyond one particle: a full box does not burst when it drains.
struct BoxEmitterSettings {
  Vec3d min = Vec3d::Zero();
  Vec3d max = Vec3d::Zero();
  Vec3d velocity = Vec3d::Zero();  ///< of the emitted particles (m/s)
  double rate_per_second = 0.0;
  double volume_flow_m3_per_second = 0.0;
  std::uint64_t seed = 1;
  EmissionTiming timing;

  /// @throw ConfigError naming `path`/field (e.g. "/drivers/0/emitters/1/rate_per_second").
  void validate(const std::string& path) const;
};

/// @brief A circular nozzle: a jet of particles leaving a disc along its normal.
///
/// Each layer is the disc's sites on a square lattice of spacing 2r in the disc plane (sites
/// within radius - r of the centre; the centre always). Layer k leaves at
/// t_k = start + k 2r / speed and, when the solver reaches time t, is placed at
/// centre + direction speed (t - t_k): layers are exactly 2r apart along the jet however long
/// the solver's steps are, which is lattice-consistent spacing with no overlap between
/// freshly emitted particles. `volume_flow_m3_per_second`, when > 0, sets the speed:
/// speed = flow / (sites per layer (2r)^2), the flow the lattice really carries.
struct NozzleEmitterSettings {
  Vec3d centre = Vec3d::Zero();
  Vec3d direction = Vec3d(0, 0, -1);  ///< jet direction (normalised on use)
  double radius_metres = 0.02;
  double speed_metres_per_second = 1.0;
  double volume_flow_m3_per_second = 0.0;
  EmissionTiming timing;

  /// @throw ConfigError naming `path`/field.
  void validate(const std::string& path) const;
};

/// @brief Base of the emitters (public non-virtual emit(), protected virtual onEmit()).
class Emitter {
 public:
  virtual ~Emitter() = default;

  /// @brief Emits what is due between the previous call and the solver's current time.
  /// Appends the new ids to `born`. @return particles emitted.
  std::size_t emit(Solver& solver, std::vector<ParticleId>& born);

  const EmissionTiming& timing() const { return timing_; }
  std::uint64_t emittedCount() const { return emitted_; }
  /// Nominal emission rate in particles per second while active (after construction).
  virtual double particlesPerSecond() const = 0;

 protected:
  explicit Emitter(const EmissionTiming& timing) : timing_(timing) {}
  /// Emits for the active time window (fromSeconds, toSeconds] (fromSeconds may equal
  /// toSeconds at the start time); `nowSeconds` is the solver's time.
  virtual void onEmit(Solver& solver, double fromSeconds, double toSeconds, double nowSeconds,
                      std::vector<ParticleId>& born) = 0;

 private:
  EmissionTiming timing_;
  double doneUntil_ = -std::numeric_limits<double>::infinity();
  std::uint64_t emitted_ = 0;
};

class BoxEmitter : public Emitter {
 public:
  /// @param particleRadiusMetres the solver's r (sets the lattice).
  BoxEmitter(const BoxEmitterSettings& settings, double particleRadiusMetres);
  double particlesPerSecond() const override { return rate_; }
  std::size_t siteCount() const { return sites_.size(); }

 protected:
  void onEmit(Solver& solver, double fromSeconds, double toSeconds, double nowSeconds,
              std::vector<ParticleId>& born) override;

 private:
  BoxEmitterSettings settings_;
  float radius_;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<Vec3f> sites_;           // in shuffled order
  std::vector<std::uint32_t> rankOf_;  // lattice index -> position in sites_
  double rate_ = 0.0;                  // 0 = refill everything
  double budget_ = 0.0;
  std::vector<std::uint8_t> occupied_;
};

class NozzleEmitter : public Emitter {
 public:
  NozzleEmitter(const NozzleEmitterSettings& settings, double particleRadiusMetres);
  double particlesPerSecond() const override;
  double speedMetresPerSecond() const { return speed_; }
  /// Sites of one layer, relative to the centre (world frame).
  const std::vector<Vec3f>& layerOffsets() const { return layer_; }

 protected:
  void onEmit(Solver& solver, double fromSeconds, double toSeconds, double nowSeconds,
              std::vector<ParticleId>& born) override;

 private:
  NozzleEmitterSettings settings_;
  Vec3f direction_;
  double spacing_, speed_;
  std::vector<Vec3f> layer_;
  std::uint64_t nextLayer_ = 0;
};

/// @brief Sites of a disc of `radiusMetres` on a square lattice of `spacingMetres` in the
/// plane normal to `normal` (unit), relative to the centre: those within radius - spacing/2,
/// and the centre always.
std::vector<Vec3f> discLattice(const Vec3f& normal, float radiusMetres, float spacingMetres);

}  // namespace il::sph
