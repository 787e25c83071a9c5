#include "sph/non_pressure_force.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace il::sph {

void ViscosityXSPH::addAccelerations(const StepContext& c, double dt, std::span<Vec3f> acc) {
  if (c_ == 0.0 || !(dt > 0.0)) return;
  const float scale = float(c_ / dt);
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, c.size()), [&](const tbb::blocked_range<std::size_t>& r) {
        const NeighborLists& fl = *c.fluid.lists;
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          const Vec3f vi = c.velocities[i];
          Vec3f sum = Vec3f::Zero();
          for (std::uint32_t k = fl.offsets[i]; k < fl.offsets[i + 1]; ++k) {
            const std::uint32_t j = fl.indices[k];
            sum += (c.volumes[j] / c.densityRatios[j] * c.fluid.W[k]) * (c.velocities[j] - vi);
          }
          acc[i] += scale * sum;
        }
      });
}

}  // namespace il::sph
