#pragma once
/// @file
/// @brief Parameters of the SPH solver (scene-file keys are the field names).

#include <string>

#include "il/core/types.h"

namespace il::sph {

class PressureSolverRegistry;

/// @brief Every parameter of il::sph::Solver, with SPlisHSPlasH-like defaults.
///
/// Lengths in metres, times in seconds, densities in kg/m^3. `validate` reports the first
/// bad field; nothing is clamped silently.
struct SolverSettings {
  /// Particle radius r; fluid blocks are sampled at spacing 2r.
  double particle_radius = 0.025;
  /// Rest density rho0 (kg/m^3).
  double rest_density = 1000;
  /// Volume (and so mass) of a fluid particle as a fraction of V0, the volume that gives a
  /// particle inside a lattice of spacing 2r exactly the rest density. 1: fluid blocks
  /// start at rest density and hold the water they are drawn as. SPlisHSPlasH gives its
  /// particles 0.8 (2r)^3 (FluidModel::initMasses), 0.8 V0 for the cubic spline, so its
  /// blocks start 20 % under-dense and compact under gravity; 0.8 reproduces its mass per
  /// particle, for side-by-side runs of its scenes (docs/sph.md). Fills and emitters keep
  /// their 2r spacing, so the water they deliver scales with the factor.
  double particle_volume_factor = 1;
  /// "cubic_spline" or "wendland_c2".
  std::string kernel = "cubic_spline";
  /// Support radius h = support_factor * particle_radius.
  double support_factor = 4;
  /// Name in the PressureSolverRegistry: "dfsph" (default) or "wcsph".
  std::string pressure_solver = "dfsph";

  /// DFSPH: mean density error tolerance of the constant-density solve, percent of rho0.
  double density_error_percent = 0.05;
  /// DFSPH: mean divergence error tolerance, percent of rho0 per time step.
  double divergence_error_percent = 0.1;
  /// DFSPH: iteration bounds of the constant-density solve (the divergence solve does
  /// at least one iteration and at most max_iterations).
  int min_iterations = 2;
  int max_iterations = 100;
  /// DFSPH: run the divergence-free solve (Bender & Koschier 2017, section 4.2).
  bool divergence_solve = true;
  /// DFSPH: start each solve from half of the previous step's stiffness.
  bool warm_start = true;

  /// WCSPH: Tait stiffness B in Pa (p = B ((rho/rho0)^gamma - 1)).
  double wcsph_stiffness = 50000;
  /// WCSPH: Tait exponent gamma.
  double wcsph_exponent = 7;

  /// Viscosity model, and what `viscosity` means:
  /// - "xsph": XSPH smoothing, `viscosity` is its dimensionless coefficient c in [0, 1)
  ///   (ViscosityXSPH; SPlisHSPlasH's method 2). Fluid-fluid only, walls are free-slip.
  /// - "standard": a physical viscosity, `viscosity` is the kinematic viscosity nu in
  ///   m^2/s (ViscosityStandard; SPlisHSPlasH's method 1, the one of its DamBreakModel,
  ///   which uses nu = 0.01), with wall friction from `boundary_viscosity`.
  std::string viscosity_model = "xsph";
  double viscosity = 0.01;
  /// "standard" only: kinematic viscosity between fluid and boundaries (m^2/s); 0 = walls
  /// without friction, as SPlisHSPlasH's default.
  double boundary_viscosity = 0;
  /// Gravity in m/s^2; z is up.
  Vec3d gravity = Vec3d(0, 0, -9.81);

  /// CFL factor: dt = cfl_factor * 0.4 * 2r / vmax (SPlisHSPlasH convention).
  double cfl_factor = 1.0;
  /// Below this CFL step the run is considered blown up and stops with RuntimeFailure.
  double min_time_step_seconds = 1e-6;
  double max_time_step_seconds = 0.005;
  /// Morton-sort the particles every this many steps (>= 1).
  int sort_interval = 16;

  /// How boundary meshes act on the fluid:
  /// - "particles" (default): Akinci et al. 2012 boundary particles sampled on the mesh at
  ///   1.5 r. Exact for any shape the sampling resolves, including thin shells and sharp
  ///   corners; costs ~117 B per boundary particle and a fluid-boundary neighbour search.
  /// - "distance": no boundary particles; each fluid particle within h of a mesh takes
  ///   the kernel integrals of the half-spaces beyond its wall planes there
  ///   (sph/wall_integrals.h), from one range query on the mesh per step. No memory per
  ///   wall area; flat walls exact, concave corners combined from their walls, convex
  ///   edges and features thinner than the support over-counted as solid.
  /// In both the first fluid layer rests at boundary_rest_distance_factor r from the mesh:
  /// the distance model's solid begins at the mesh, packed more densely than the fluid
  /// (WallIntegrals::packingForRestDistance: 10.4 times for the cubic spline at 4 r and
  /// 2.25 r), so that scenes fill and hold the same water under either.
  std::string boundary_model = "particles";
  /// Last-resort position correction against the boundary meshes (see Solver).
  bool boundary_correction = true;
  /// Minimum distance of fluid particles to a boundary surface, in particle radii: the
  /// leak guard acts on particles that come closer (or cross the surface).
  double boundary_min_distance_factor = 0.5;
  /// Rest distance between a boundary surface and the first fluid layer, in particle radii.
  /// A single Akinci layer (sampled at 1.5 r) gives the first fluid layer the rest density at
  /// about 2.0-2.25 r; fluid placed closer starts over-dense (+55 % at r), and the first
  /// pressure solve turns that into speeds of metres per second. Initial fluid is placed at
  /// least this far from every boundary, and the leak guard puts particles back at it.
  /// The distance model packs its solid for it, and needs it at most 0.75 support_factor.
  double boundary_rest_distance_factor = 2.25;
  /// Cap on the velocity change one pressure solve may give a particle, as a displacement
  /// over the step in lattice spacings (2r). The solvers linearise the density about the
  /// step's positions, which holds for displacements well below a spacing; a larger
  /// correction is a breakdown (a particle deep in a wall, a near-collision), not physics.
  double max_pressure_displacement_factor = 1.0;
  /// First step: the CFL step of the free-fall speed sqrt(2 |g| H) from the fluid's
  /// height H (not max_time_step_seconds); afterwards the step may grow by at most this
  /// factor per step (>= 1).
  double max_time_step_growth = 2.0;

  /// Memory the solver's particles may take, in GiB; 0 = what the machine has available
  /// when particles are added (il::availableMemoryBytes). Fluid blocks, boundary meshes and
  /// emitted fluid are checked against it before they are allocated (sph/memory_budget.h).
  double memory_limit_gib = 0;

  double supportRadius() const { return support_factor * particle_radius; }

  /// @brief Checks every field.
  /// @param path JSON pointer of this struct in the scene file, e.g. "/sph".
  /// @param registry names of known pressure solvers; null means the built-in ones.
  /// @throw ConfigError naming `path` + "/field" and the bad value.
  void validate(const std::string& path = "",
                const PressureSolverRegistry* registry = nullptr) const;
};

}  // namespace il::sph
