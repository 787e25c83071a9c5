#pragma once
/// @file
/// @brief The SPH fluid solver: particles, boundaries, CFL stepping, pluggable pressure.

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "il/core/mesh.h"
#include "il/core/particle_view.h"
#include "il/sph/boundary.h"
#include "il/sph/kernels.h"
#include "il/sph/neighbor_grid.h"
#include "il/sph/non_pressure_force.h"
#include "il/sph/particles.h"
#include "il/sph/pressure_solver.h"
#include "il/sph/solver_settings.h"
#include "il/sph/step_context.h"
#include "il/sph/wall_integrals.h"

namespace il::sph {

/// @brief An embeddable SPH solver (no global state; several may run side by side).
///
/// One `step()` is: Morton sort every `sort_interval` steps; neighbour search (fluid-fluid
/// and fluid-boundary CSR lists); in one pass over the pairs, kernel gradients cached per pair
/// (the gradient's scalar factor, see PairData) and the summation density with
/// Akinci boundary contributions; pressure solver `beginStep` (DFSPH: factors and
/// divergence-free solve); gravity and non-pressure forces (XSPH or standard viscosity,
/// user hooks); CFL time step dt = cfl * 0.4 * 2r / max|v + a dt_prev|, bounded by
/// max_time_step, by max_time_step_growth * dt_prev, by the pressure solver and by the
/// forces (explicit viscosity); v += dt a; pressure `solve`;
/// x += dt v; boundary correction; kinematic boundaries advance by their velocities;
/// callbacks.
///
/// Neighbour lists are rebuilt every step, on purpose: a Verlet skin s (lists of radius
/// h + s, rebuilt when a particle moved s/2) cannot pay off under CFL stepping, because
/// dt = cfl 0.4 2r / vmax moves the fastest particle 0.8 r (cfl 1) every step. Lasting k
/// steps needs s >= 1.6 k r, i.e. ((h + s) / h)^3 = 1.4^3 = 2.7 times the pairs for k = 1
/// with h = 4r, in every one of the ~18 pair passes of a step, to save one search. What is
/// done instead: boundary lookups skip fluid far from every wall (NeighborGrid markReach),
/// the search hands its squared distances to the kernel pass, and the kernel values and
/// the density are computed in one pass.
///
/// Robustness:
/// - The first step is the CFL step of the free-fall speed sqrt(2 |g| H) over the fluid's
///   height H, not max_time_step_seconds; later steps grow by at most max_time_step_growth.
/// - Each pressure solve (divergence and density) may change a particle's velocity by at
///   most max_pressure_displacement_factor * 2r / dt (a displacement of one lattice spacing
///   over the step); StepStats::cappedParticles counts the particles it held back.
/// - A non-finite position, velocity or pressure, or a CFL step below
///   `min_time_step_seconds`, stops the run with RuntimeFailure naming the time, the step
///   and a particle id; the state is then left as it was found by the check.
///
/// Leak guard (last resort, `boundary_correction`; sph/solver_leak_guard.cpp): after
/// x += dt v, a particle whose path x_old -> x_new passed through one of the triangles its
/// boundary neighbours were sampled from (those of the step's start; for a particle that
/// had none but moved further than h - 2r - min distance, those found along its path), or
/// that came closer than `boundary_min_distance_factor r` to the mesh, is put back on the
/// side it came from at boundary_rest_distance_factor r (or where it started the step, if
/// that was closer; never closer than the minimum distance), and only its velocity
/// component into the wall is removed. Up to three passes handle corners. Pressure
/// coupling alone cannot stop isolated particles: their density stays below rho0, so the
/// pressure solvers produce no push.
class Solver {
 public:
  using StepCallback = std::function<void(const Solver&)>;

  /// @throw ConfigError when `settings` or the pressure solver name are invalid.
  explicit Solver(SolverSettings settings,
                  const PressureSolverRegistry& registry = PressureSolverRegistry::withBuiltins());
  ~Solver();
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  const SolverSettings& settings() const { return settings_; }
  const Kernel& kernel() const { return kernel_; }
  /// Mass of a fluid particle (kg): rho0 times the volume that gives a particle inside a
  /// lattice of spacing 2r exactly the rest density with this kernel, times
  /// particle_volume_factor.
  float particleMassKg() const { return mass_; }

  /// @brief Fills `box` with particles on a cubic lattice of spacing 2r, the first one r
  /// inside the box's min corner, leaving out the sites closer than
  /// boundary_rest_distance_factor r (2.25 r by default) to a boundary already added.
  ///
  /// A single Akinci boundary layer gives the first fluid layer the rest density at about
  /// 2.0-2.25 r; a lattice site r from a wall would start 55 % over-dense and the first
  /// pressure solve would blow it apart. Boundaries are treated as hollow (sites inside a
  /// solid are kept): use addFluidBlockAvoidingBoundaries (sph/fluid_fill.h) around solids.
  /// @return number of particles added.
  std::size_t addFluidBlock(const Aabb& box, const Vec3f& velocityMetresPerSecond);
  /// Adds one particle (for emitters); @return its new id.
  ParticleId addParticle(const Vec3f& positionMetres, const Vec3f& velocityMetresPerSecond);
  /// Removes the particles with keep[i] == 0 (sinks); ids of the others are unchanged.
  void removeParticles(std::span<const std::uint8_t> keep);

  /// @brief Samples `meshInObject` into boundary particles at spacing 1.5r (Akinci 2012).
  /// @return the boundary's index. @throw DataError for an unusable mesh.
  std::size_t addBoundary(const TriangleMesh& meshInObject, const std::string& name);
  /// @brief Sets a boundary's pose and its velocities (m/s and rad/s; rotation about the
  /// pose's translation). Between calls the solver moves it on with these velocities.
  /// @throw ConfigError for a bad index.
  void setBoundaryTransform(std::size_t index, const Affine3f& worldFromObject,
                            const Vec3f& linearVelocityMetresPerSecond,
                            const Vec3f& angularVelocityRadiansPerSecond);
  std::size_t boundaryCount() const { return boundaries_.size(); }
  const BoundaryObject& boundary(std::size_t index) const { return *boundaries_.at(index); }
  /// World positions of all boundary particles (objects in the order added; none under the
  /// distance boundary model), from the moment
  /// a boundary is added: at the pose of the last setBoundaryTransform or, after a step, at
  /// the pose that step started from.
  std::span<const Vec3f> boundaryPositions() const { return bx_; }
  std::span<const float> boundaryVolumes() const { return bvol_; }

  /// Adds a non-pressure force (surface tension, user forces) evaluated every step.
  void addForce(std::shared_ptr<NonPressureForce> force);
  /// Adds a callback run after every step (also inside `advance`).
  void addStepCallback(StepCallback callback);

  /// @brief One CFL-adaptive step. @return dt in seconds.
  /// @throw RuntimeFailure on NaN/Inf or a CFL step below min_time_step_seconds.
  double step();
  /// @brief Steps until exactly `seconds` more have passed; the last steps are shortened
  /// (the remainder is split in two when it is less than two CFL steps). @return steps taken.
  std::size_t advance(double seconds);

  std::size_t particleCount() const { return fluid_.size(); }
  std::span<const Vec3f> positions() const { return fluid_.positions(); }
  std::span<const Vec3f> velocities() const { return fluid_.velocities(); }
  /// Densities in kg/m^3 and pressures in Pa of the last step.
  std::span<const float> densities() const { return fluid_.densities(); }
  std::span<const float> pressures() const { return fluid_.pressures(); }
  std::span<const ParticleId> ids() const { return fluid_.ids(); }
  /// Writable state for emitters and tests; spans stay valid until particles change.
  std::span<Vec3f> mutablePositions() { return fluid_.positions(); }
  std::span<Vec3f> mutableVelocities() { return fluid_.velocities(); }
  ParticleView view() const { return {ids(), positions(), velocities()}; }
  const FluidParticles& particles() const { return fluid_; }

  double timeSeconds() const { return time_; }
  std::uint64_t stepCount() const { return steps_; }
  /// Convergence report of the last step.
  const StepStats& lastStats() const { return stats_; }
  /// Fluid-fluid neighbour lists of the last step (for hooks and analysis).
  const NeighborLists& fluidNeighbors() const { return ff_; }
  /// Distance-model walls of each fluid particle at the last step's start (StepContext).
  std::span<const std::uint32_t> wallOffsets() const { return wallOffsets_; }
  std::span<const WallContact> walls() const { return walls_; }
  const PressureSolver& pressureSolver() const { return *pressure_; }

  struct MemoryUsage {
    std::size_t fluidBytes = 0;     ///< particle arrays and per-particle solver state
    std::size_t boundaryBytes = 0;  ///< boundary arrays and grid
    std::size_t neighborBytes = 0;  ///< CSR lists and cached kernel values
  };
  MemoryUsage memoryUsage() const;

 private:
  /// `remainingSeconds`: time left to advance()'s target (infinity for step()).
  double stepLimited(double maxTimeStepSeconds, double remainingSeconds);
  /// Places the boundary particles (if moved since they were placed) and rebuilds their
  /// grid (if they changed): once per step.
  void updateBoundaryParticles();
  /// World positions, velocities and attributes of every boundary particle; marks the grid
  /// for the next step.
  void placeBoundaryParticles();
  void findNeighbors();
  /// The distance-model walls within reach of every fluid particle (wallOffsets_, walls_).
  void findWalls();
  void computeDensities();
  StepContext context();
  double chooseTimeStep(double limit, double remaining);
  double initialTimeStep() const;
  void capPressureVelocityChange(std::span<const Vec3f> before, double dt);
  void correctBoundaryPenetration();
  /// A mesh triangle the leak guard tests a particle against.
  struct GuardCandidate {
    std::uint32_t object, triangle;
  };
  /// Particles without boundary neighbours or walls at the step's start that moved far
  /// enough to reach a wall (ascending indices), with the triangles found along their path.
  struct FarMovers {
    std::vector<std::uint32_t> particles;
    std::vector<std::uint32_t> offsets;  // row f (particles[f]) is [offsets[f], offsets[f+1])
    std::vector<GuardCandidate> candidates;
  };
  FarMovers findFarMovers(float minDistanceMetres) const;
  void advanceKinematicBoundaries(double dt);
  void checkFinite(const char* when) const;
  [[noreturn]] void fail(const std::string& what, std::size_t particle) const;

  SolverSettings settings_;
  Kernel kernel_;
  float radius_, support_, mass_, volume_;
  std::unique_ptr<PressureSolver> pressure_;
  std::vector<std::shared_ptr<NonPressureForce>> forces_;
  std::vector<StepCallback> callbacks_;

  FluidParticles fluid_;
  std::vector<float> ratio_, vol_;  // rho/rho0 and m/rho0 per fluid particle
  std::vector<Vec3f> xOld_;         // positions before x += dt v (leak guard)
  NeighborGrid fluidGrid_, boundaryGrid_;
  NeighborLists ff_, fb_;
  std::vector<float> ffGradScale_, fbGradScale_;  // gradW = scale (x_i - x_j), see PairData

  std::vector<std::unique_ptr<BoundaryObject>> boundaries_;
  std::vector<Vec3f> bx_, bv_;
  std::vector<float> bvol_;
  std::vector<std::uint32_t> bObject_;            // owning object of each boundary particle
  std::vector<std::uint32_t> bTriangle_;          // its closest triangle in that object's mesh
  std::unique_ptr<WallIntegrals> wallIntegrals_;  // set under the distance boundary model
  float wallPacking_ = 1.f;  // distance model: the solid's density over the fluid lattice's
  std::vector<std::uint32_t> wallOffsets_;
  std::vector<WallContact> walls_;
  bool boundaryPlaced_ = true;  // bx_, bv_ match the boundaries' poses
  bool boundaryDirty_ = true;   // boundaryGrid_ does not match bx_

  double time_ = 0, lastDt_ = 0;
  /// addParticle checks the memory budget when the fluid reaches this size.
  std::size_t memoryCheckAt_ = 0;
  // The last step's size before it was cut to land on an advance() target: the growth
  // limit starts from it, so a sliver step at a frame end does not throttle the next frame.
  double lastFreeDt_ = 0;
  std::uint64_t steps_ = 0;
  StepStats stats_;
};

}  // namespace il::sph
