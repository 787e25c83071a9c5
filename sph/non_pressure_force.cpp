#include "il/sph/non_pressure_force.h"

#include <algorithm>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace il::sph {

namespace {

using Range = tbb::blocked_range<std::size_t>;

// m_j / rho_j = V_j / (rho_j / rho0) once per particle instead of a division per pair
// (the same bits: the pair terms multiply the same quotient). A local of each call, not a
// member: one force object may serve solvers running side by side.
std::vector<float> massOverDensity(const StepContext& c) {
  std::vector<float> out(c.size());
  tbb::parallel_for(Range(0, c.size()), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) out[i] = c.volumes[i] / c.densityRatios[i];
  });
  return out;
}

}  // namespace

void ViscosityXSPH::addAccelerations(const StepContext& c, double dt, std::span<Vec3f> acc) {
  if (c_ == 0.0 || !(dt > 0.0)) return;
  const float scale = float(c_ / dt);
  const std::vector<float> volumeOverRatio = massOverDensity(c);
  tbb::parallel_for(Range(0, c.size()), [&](const Range& r) {
    const NeighborLists& fl = *c.fluid.lists;
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Vec3f vi = c.velocities[i];
      Vec3f sum = Vec3f::Zero();
      for (std::uint32_t k = fl.offsets[i]; k < fl.offsets[i + 1]; ++k) {
        const std::uint32_t j = fl.indices[k];
        const float w = c.kernel->W((c.positions[i] - c.positions[j]).norm());
        sum += (volumeOverRatio[j] * w) * (c.velocities[j] - vi);
      }
      acc[i] += scale * sum;
    }
  });
}

void ViscosityStandard::addAccelerations(const StepContext& c, double, std::span<Vec3f> acc) {
  if (nu_ == 0.0 && boundaryNu_ == 0.0) return;
  const float h = float(c.settings->supportRadius());
  const float eps = 0.01f * h * h;
  constexpr float kDimensionFactor = 10.f;  // 2 (dim + 2)
  const float fluidScale = kDimensionFactor * float(nu_);
  const float boundaryScale = kDimensionFactor * float(boundaryNu_);
  const std::vector<float> volumeOverRatio = massOverDensity(c);
  tbb::parallel_for(Range(0, c.size()), [&](const Range& r) {
    const NeighborLists& fl = *c.fluid.lists;
    const NeighborLists& bl = *c.boundary.lists;
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Vec3f xi = c.positions[i], vi = c.velocities[i];
      Vec3f sum = Vec3f::Zero();
      for (std::uint32_t k = fl.offsets[i]; k < fl.offsets[i + 1]; ++k) {
        const std::uint32_t j = fl.indices[k];
        const Vec3f xij = xi - c.positions[j];
        const float s = (vi - c.velocities[j]).dot(xij) / (xij.squaredNorm() + eps);
        sum += (volumeOverRatio[j] * s * c.fluid.gradScale[k]) * xij;
      }
      Vec3f wall = Vec3f::Zero();
      if (boundaryScale > 0.f) {
        // rho0 V_b / rho_i: the boundary particle's mass over the fluid particle's density.
        const float overRatio = 1.f / c.densityRatios[i];
        for (std::uint32_t k = bl.offsets[i]; k < bl.offsets[i + 1]; ++k) {
          const std::uint32_t b = bl.indices[k];
          const Vec3f xib = xi - c.boundary.points[b];
          const float s = (vi - c.boundaryVelocities[b]).dot(xib) / (xib.squaredNorm() + eps);
          wall += (c.boundaryVolumes[b] * overRatio * s * c.boundary.gradScale[k]) * xib;
        }
        // Distance-model walls: the same sum integrated over the wall's half-space, a
        // tensor with a normal and a tangential part (WallIntegrals::frictionNormal).
        for (const WallContact& w : c.wallsOf(i)) {
          const Vec3f rel = vi - w.velocity;
          const float vn = rel.dot(w.normal);
          wall += overRatio *
                  (w.frictionNormal * vn * w.normal + w.frictionTangential * (rel - vn * w.normal));
        }
      }
      acc[i] += fluidScale * sum + boundaryScale * wall;
    }
  });
}

double ViscosityStandard::maxTimeStepSeconds(const StepContext& c) const {
  const double nu = std::max(nu_, boundaryNu_), r = c.settings->particle_radius;
  if (!(nu > 0)) return std::numeric_limits<double>::infinity();
  return 0.6 * r * r / nu;
}

}  // namespace il::sph
