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
  if (solver.settings().boundary_model == "particles") {
    vtk::Field vol{"volume", 1, {}};
    vol.values.assign(solver.boundaryVolumes().begin(), solver.boundaryVolumes().end());
    vtk::writePoints(path, solver.boundaryPositions(), {vol});
    return;
  }
  // No boundary particles: the meshes the walls are taken from, posed, with the index of
  // the boundary each vertex belongs to.
  TriangleMesh all;
  vtk::Field object{"boundary", 1, {}};
  for (std::size_t b = 0; b < solver.boundaryCount(); ++b) {
    const BoundaryObject& obj = solver.boundary(b);
    const auto base = std::uint32_t(all.vertices.size());
    for (const Vec3f& v : obj.mesh().vertices) {
      all.vertices.push_back(obj.worldFromObject() * v);
      object.values.push_back(float(b));
    }
    for (const auto& t : obj.mesh().triangles)
      all.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  vtk::writeMesh(path, all, {object});
}

}  // namespace il::sph
