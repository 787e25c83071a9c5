#pragma once
/// @file
/// @brief A wind tunnel of fluid particles: inlet with buffer layers, slip walls, outlet.

#include <cstdint>
#include <string>
#include <vector>

#include "il/core/mesh.h"
#include "il/core/particle_view.h"
#include "il/core/types.h"

namespace il::sph {

class Solver;

/// @brief Settings of a WindTunnel; the flow runs along +x.
///
/// Rotate the observed object, not the tunnel: a tunnel along another axis is not supported.
struct WindTunnelSettings {
  Vec3d min = Vec3d::Zero();  ///< interior corner at the inlet (m); inlet plane x = min.x
  Vec3d max = Vec3d::Zero();  ///< interior corner at the outlet (m); outlet plane x = max.x
  double speed_metres_per_second = 1.0;
  /// Buffer thickness in lattice layers (2r each) behind the inlet plane.
  int buffer_layers = 4;
  /// Start with the whole tunnel full of fluid at the inlet speed (sites inside boundary
  /// objects are left out); false fills only the buffer and the flow enters an empty tunnel.
  bool fill = true;
  /// "slip": four boundary planes at the y and z sides (the solver's boundary coupling has
  /// no wall friction, so they are free-slip); "none": open sides (the kill box deletes what
  /// leaves). Periodic sides are not supported: the solver's neighbour search has no
  /// periodic images, and faking them would cost a ghost layer per step.
  std::string walls = "slip";

  /// @throw ConfigError naming `path`/field.
  void validate(const std::string& path) const;
};

/// @brief Inlet, buffer and outlet of a wind tunnel (the tunnel's walls are boundaries).
///
/// The buffer is the slab min.x <= x < min.x + buffer_layers 2r; after every solver step
/// every particle in it (or upstream of the inlet) has its velocity set to the inlet
/// velocity, which damps the pressure waves that would otherwise leave through the inlet.
/// New lattice layers enter at x = min.x + r as the buffer advances, exactly 2r behind the
/// previous one (the same time-based schedule as the nozzle emitter). The outlet deletes:
/// domain() is the kill box, the interior extended by one layer upstream.
/// Gravity must be zero (checked by the driver, not silently changed).
class WindTunnel {
 public:
  /// @brief Adds the wall boundary to `solver` (walls "slip").
  WindTunnel(const WindTunnelSettings& settings, Solver& solver);

  /// @brief Puts the initial fluid in; call after every boundary has been added.
  /// @return particles added.
  std::size_t fill(Solver& solver);
  /// @brief Drives the buffer and emits the due inlet layers. Appends new ids to `born`.
  /// @return particles emitted.
  std::size_t apply(Solver& solver, std::vector<ParticleId>& born);

  /// Kill box of the tunnel (particles outside are deleted).
  Aabb domain() const;
  /// Sites of one inlet layer (y, z lattice of the cross-section).
  std::size_t layerSize() const { return layer_.size(); }
  double particlesPerSecond() const;
  const WindTunnelSettings& settings() const { return settings_; }
  /// Solver boundary index of the walls; size_t(-1) without walls.
  std::size_t wallBoundaryIndex() const { return wallIndex_; }

 private:
  WindTunnelSettings settings_;
  float radius_;
  double spacing_;
  std::vector<Vec3f> layer_;  // at x = min.x + r
  std::uint64_t nextLayer_ = 1;
  std::size_t wallIndex_ = std::size_t(-1);  // boundary index of the walls, if any
};

/// @brief The tunnel's four side walls as a triangle soup (two triangles per wall),
/// extending `overhangMetres` beyond the inlet and the outlet.
TriangleMesh makeTunnelWalls(const Aabb& interior, float overhangMetres);

}  // namespace il::sph
