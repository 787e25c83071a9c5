#include "il/sph/non_pressure_force.h"

#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace il::sph {

void ViscosityXSPH::addAccelerations(const StepContext& c, double dt, std::span<Vec3f> acc) {
  if (c_ == 0.0 || !(dt > 0.0)) return;
  const float scale = float(c_ / dt);
  using Range = tbb::blocked_range<std::size_t>;
  // m_j / rho_j = V_j / (rho_j / rho0) once per particle instead of a division per pair
  // (the same bits: the pair term below multiplies the same quotient by W). A local, not
  // a member: one force object may serve solvers running side by side.
  std::vector<float> volumeOverRatio(c.size());
  tbb::parallel_for(Range(0, c.size()), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i)
      volumeOverRatio[i] = c.volumes[i] / c.densityRatios[i];
  });
  tbb::parallel_for(Range(0, c.size()), [&](const Range& r) {
    const NeighborLists& fl = *c.fluid.lists;
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Vec3f vi = c.velocities[i];
      Vec3f sum = Vec3f::Zero();
      for (std::uint32_t k = fl.offsets[i]; k < fl.offsets[i + 1]; ++k) {
        const std::uint32_t j = fl.indices[k];
        sum += (volumeOverRatio[j] * c.fluid.W[k]) * (c.velocities[j] - vi);
      }
      acc[i] += scale * sum;
    }
  });
}

}  // namespace il::sph
