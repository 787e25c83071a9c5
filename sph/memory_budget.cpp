#include "il/sph/memory_budget.h"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "il/core/error.h"
#include "il/core/system_memory.h"

namespace il::sph {
namespace {

/// Per fluid particle, whatever its neighbours: positions, velocities, accelerations (3 x
/// 12 B), density, pressure, mass, id (16 B), DFSPH's six floats and three Vec4f (72 B),
/// the solver's ratio, volume and old position (20 B), the fluid grid (24 B) and slack.
constexpr double kFluidFixedBytes = 176;
/// Per fluid-fluid or fluid-boundary pair: its index and gradient scale (PairData).
constexpr double kBytesPerNeighbour = 8;
/// Neighbours at rest are the support sphere's volume over a particle's (2r)^3; the lists'
/// capacity and the boundary neighbours of particles near a wall add about 15 % (measured on
/// the dam break: 627 B per fluid particle at h = 4 r).
constexpr double kNeighbourSlack = 1.15;
/// Positions and velocities (24 B), volume, object and triangle (12 B), the object's local
/// copy (16 B), the boundary grid (24 B) and its cells (measured: 117 B on the dam break).
constexpr double kBoundaryBytes = 120;
/// Peak resident memory of a run over the solver's steady state (memoryUsage()): the
/// periodic sort's copies, the neighbour search's temporaries, the boundary meshes' search
/// trees, the allocator's slack. Measured on the 59,319-particle dam break
/// (BM_DfsphDamBreakSteps/threads:2): peak RSS 86.7 MB above the bare process against a
/// solver state of 52.2 MB, 1.66; whole `landscape run` processes of the same scene peak at
/// about 2x (issue 13's 1.8-2.4 kB per fluid particle). 2 it is.
constexpr double kPeakFactor = 2.0;

constexpr double kGiB = 1024.0 * 1024.0 * 1024.0;

}  // namespace

double fluidBytesPerParticle(const SolverSettings& settings) {
  const double q = settings.support_factor / 2.0;  // support radius in lattice spacings
  const double neighbours = 4.0 / 3.0 * std::numbers::pi * q * q * q * kNeighbourSlack;
  return kFluidFixedBytes + kBytesPerNeighbour * neighbours;
}

double boundaryBytesPerParticle() {
  return kBoundaryBytes;
}

Vec3d latticeDimensions(const Aabb& box, double particleRadius) {
  if (box.isEmpty()) return Vec3d::Zero();
  // In float, as the fill places its sites; a box a hair short of a whole spacing keeps it.
  const float d = 2.f * float(particleRadius);
  return ((box.sizes().array() + 1e-4f * d) / d).floor().cast<double>();
}

double latticeSiteCount(const Aabb& box, double particleRadius) {
  return latticeDimensions(box, particleRadius).prod();
}

double boundaryParticleEstimate(const TriangleMesh& mesh, double particleRadius) {
  const double spacing = 1.5 * particleRadius;
  return mesh.area() / (spacing * spacing);
}

std::string formatCount(double count) {
  char text[32];
  std::snprintf(text, sizeof text, count < 1e7 ? "%.0f" : "%.3g", count);
  return text;
}

MemoryEstimate estimateMemory(const SolverSettings& settings, double fluidParticles,
                              double boundaryParticles) {
  MemoryEstimate e;
  e.fluid_particles = fluidParticles;
  e.boundary_particles = boundaryParticles;
  e.bytes = kPeakFactor * (fluidParticles * fluidBytesPerParticle(settings) +
                           boundaryParticles * boundaryBytesPerParticle());
  return e;
}

std::uint64_t memoryLimitBytes(const SolverSettings& settings) {
  if (settings.memory_limit_gib > 0) {
    return static_cast<std::uint64_t>(settings.memory_limit_gib * kGiB);
  }
  return availableMemoryBytes();
}

void requireMemory(const SolverSettings& settings, const MemoryEstimate& estimate,
                   const std::string& what, bool running) {
  const std::uint64_t limit = memoryLimitBytes(settings);
  if (limit == 0 || estimate.bytes <= double(limit)) return;
  char radius[32];
  std::snprintf(radius, sizeof radius, "%g", settings.particle_radius);
  const std::string counts = formatCount(estimate.fluid_particles) + " fluid and " +
                             formatCount(estimate.boundary_particles) +
                             " boundary particles at r = " + radius + " m";
  const std::string source = settings.memory_limit_gib > 0
                                 ? "the solver's memory_limit_gib"
                                 : "available on this machine (solver memory_limit_gib 0)";
  const std::string message = "SPH: " + what + " needs about " + formatBytes(estimate.bytes) +
                              " (" + counts + "), more than the " + formatBytes(double(limit)) +
                              " " + source +
                              "; use a larger particle_radius or a smaller fluid, or set "
                              "memory_limit_gib to allow more";
  if (running) throw RuntimeFailure(message);
  throw ConfigError(message);
}

}  // namespace il::sph
