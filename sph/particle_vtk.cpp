#include "il/sph/particle_vtk.h"

#include "il/core/vtk.h"

namespace il::sph {

void writeParticlesVtk(const std::filesystem::path& path, const Solver& solver) {
  const std::size_t n = solver.particleCount();
  vtk::Field vel{"velocity", 3, {}}, rho{"density", 1, {}}, p{"pressure", 1, {}};
  vel.values.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3f v = solver.velocities()[i];
    vel.values.insert(vel.values.end(), {v.x(), v.y(), v.z()});
    rho.values.push_back(solver.densities()[i]);
    p.values.push_back(solver.pressures()[i]);
  }
  std::vector<vtk::Field> fields{std::move(vel), std::move(rho), std::move(p)};
  for (vtk::Field& f : vtk::idFields(solver.ids())) fields.push_back(std::move(f));
  vtk::writePoints(path, solver.positions(), fields);
}

void writeBoundaryVtk(const std::filesystem::path& path, const Solver& solver) {
  vtk::Field vol{"volume", 1, {}};
  vol.values.assign(solver.boundaryVolumes().begin(), solver.boundaryVolumes().end());
  vtk::writePoints(path, solver.boundaryPositions(), {vol});
}

}  // namespace il::sph
