/// @file
/// @brief Embedding the SPH solver directly: settings, a fluid block, a box tank, a nozzle,
/// half a second of stepping, and the state read back as spans (no copies).
///
/// Usage: example_embed_solver
///
/// What embedding il::sph::Solver asks of you (sph/solver.h):
///  1. fill a SolverSettings struct (the scene-file keys are its field names); the
///     constructor validates it and throws ConfigError naming the bad field;
///  2. add boundaries before fluid blocks: a block leaves out the lattice sites closer than
///     the rest distance (2.25 r) to the boundaries already there;
///  3. emitters run through a FlowControl attached to the solver (a step callback), which
///     must outlive the stepping;
///  4. positions(), velocities(), densities() and pressures() are spans into the solver's
///     arrays: read them between steps, and take them again after particles were added.

#include <algorithm>
#include <cstdio>
#include <exception>
#include <memory>
#include <span>

#include "il/sph/boundary.h"
#include "il/sph/emitter.h"
#include "il/sph/flow_control.h"
#include "il/sph/solver.h"

namespace {

int run() {
  il::sph::SolverSettings settings;
  settings.particle_radius = 0.01;     // fluid lattice spacing 2 cm
  settings.pressure_solver = "dfsph";  // or "wcsph"
  settings.density_error_percent = 0.05;
  settings.viscosity = 0.01;
  il::sph::Solver solver(settings);

  // A 0.4 x 0.3 x 0.4 m box tank (the fluid is inside the closed box).
  const il::Aabb tank(il::Vec3f(0, 0, 0), il::Vec3f(0.4f, 0.3f, 0.4f));
  solver.addBoundary(il::sph::makeBoxMesh(tank), "tank");
  // A column of water against the -x wall.
  const std::size_t block = solver.addFluidBlock(
      il::Aabb(il::Vec3f(0, 0, 0), il::Vec3f(0.12f, 0.3f, 0.2f)), il::Vec3f::Zero());

  // A nozzle pouring down into the far end of the tank for the first 0.3 s.
  il::sph::NozzleEmitterSettings nozzle;
  nozzle.centre = il::Vec3d(0.3, 0.15, 0.3);
  nozzle.direction = il::Vec3d(0, 0, -1);
  nozzle.radius_metres = 0.04;
  nozzle.speed_metres_per_second = 1.0;
  nozzle.timing.stop_seconds = 0.3;
  il::sph::FlowControl flow;
  flow.addEmitter(std::make_unique<il::sph::NozzleEmitter>(nozzle, settings.particle_radius));
  flow.attach(solver);

  const std::size_t steps = solver.advance(0.5);

  const std::span<const il::Vec3f> x = solver.positions();
  const std::span<const il::Vec3f> v = solver.velocities();
  double meanSpeed = 0, maxSpeed = 0;
  std::size_t inTank = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double speed = v[i].norm();
    meanSpeed += speed / double(std::max<std::size_t>(v.size(), 1));
    maxSpeed = std::max(maxSpeed, speed);
    if (tank.contains(x[i])) ++inTank;
  }
  const il::sph::StepStats& st = solver.lastStats();
  std::printf("t = %.3f s after %zu steps\n", solver.timeSeconds(), steps);
  std::printf("particles: %zu (block %zu + emitted %llu), %zu inside the tank\n",
              solver.particleCount(), block, static_cast<unsigned long long>(flow.emittedCount()),
              inTank);
  std::printf("speed: mean %.4f m/s, max %.4f m/s\n", meanSpeed, maxSpeed);
  std::printf(
      "last step #%llu: dt %.3g s, density solve %d iterations (mean error %.4f %%), "
      "divergence solve %d iterations (%.4f %%), boundary-corrected %zu, capped %zu\n",
      static_cast<unsigned long long>(st.step), st.timeStepSeconds, st.pressureIterations,
      st.densityErrorPercent, st.divergenceIterations, st.divergenceErrorPercent,
      st.correctedParticles, st.cappedParticles);
  return 0;
}

}  // namespace

int main() {
  try {
    return run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "example_embed_solver: %s\n", e.what());
    return 1;
  }
}
