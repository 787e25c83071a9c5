// Time to solution on SPlisHSPlasH's DamBreakModel, as a user feels it: one process per
// run, from nothing to a fixed simulated time, with the whole process's peak RSS.
//
//   sph_time_to_solution --radius 0.0125 --time 0.25 [--threads 2] [--frames 20]
//
// Prints one JSON line (fluid and boundary particles, steps, wall seconds of set-up and of
// stepping, particle-steps/s, pressure and divergence iterations, the largest density error,
// peak RSS in bytes and per fluid particle); scripts/bench_vs_peer.py runs it beside the peer.
// --frames F also prints, every 1/F s, the front (largest x of the fluid), the highest fluid
// z and where it is, and the mean fluid z, the figures docs/sph.md compares with the peer's
// VTK frames.
// --trace prints every step's dt and its fastest particle (what the CFL step follows).
// One run per process because ru_maxrss only grows: runs in one process would share a peak.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

#include <tbb/global_control.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "il/core/error.h"
#include "il/sph/solver.h"
#include "peer_dam_break.h"

namespace {

using il::Vec3f;
using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// What limits the step: the fastest particle (CFL) and the solvers' work.
void traceStep(const il::sph::Solver& solver) {
  std::size_t fastest = 0;
  float top = -1.f;
  for (std::size_t i = 0; i < solver.particleCount(); ++i) {
    const float speed = solver.velocities()[i].norm();
    if (speed > top) {
      top = speed;
      fastest = i;
    }
  }
  const il::sph::StepStats& st = solver.lastStats();
  const Vec3f x = solver.positions()[fastest], v = solver.velocities()[fastest];
  std::fprintf(stderr,
               "t %.5f dt %.5f vmax %.3f id %u x %.3f %.3f %.3f v %.3f %.3f %.3f "
               "rho/rho0 %.3f iterations %d divergence %d capped %zu corrected %zu\n",
               solver.timeSeconds(), st.timeStepSeconds, top, unsigned(solver.ids()[fastest]),
               x.x(), x.y(), x.z(), v.x(), v.y(), v.z(), solver.densities()[fastest] / 1000.0,
               st.pressureIterations, st.divergenceIterations, st.cappedParticles,
               st.correctedParticles);
}

nlohmann::json frameFigures(const il::sph::Solver& solver) {
  float front = -1e30f;
  Vec3f top = Vec3f::Constant(-1e30f);
  double zSum = 0;
  for (const Vec3f& x : solver.positions()) {
    front = std::max(front, x.x());
    if (x.z() > top.z()) top = x;
    zSum += x.z();
  }
  return {{"t", solver.timeSeconds()},
          {"front", front},
          {"max_height", top.z()},
          {"highest_at", {top.x(), top.y()}},
          {"mean_height", zSum / double(solver.particleCount())}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("DFSPH time to solution on SPlisHSPlasH's DamBreakModel");
  il::sph::SolverSettings s = il::bench::peerDamBreakSettings(0.0125);
  double simulated = 0.25, fps = 0;
  int threads = 2;
  bool trace = false;
  app.add_option("--radius", s.particle_radius, "particle radius (m)")->capture_default_str();
  app.add_option("--time", simulated, "simulated seconds")->capture_default_str();
  app.add_option("--threads", threads, "TBB threads")->capture_default_str();
  app.add_option("--frames", fps, "print the front and heights this many times a second");
  app.add_option("--viscosity-model", s.viscosity_model, "xsph or standard")->capture_default_str();
  app.add_option("--viscosity", s.viscosity, "the model's coefficient")->capture_default_str();
  app.add_option("--boundary-viscosity", s.boundary_viscosity, "standard model, m^2/s")
      ->capture_default_str();
  app.add_flag("!--no-divergence-solve", s.divergence_solve, "DFSPH without its divergence solve");
  app.add_flag("!--no-warm-start", s.warm_start, "DFSPH solves start from zero");
  app.add_option("--density-error", s.density_error_percent, "percent")->capture_default_str();
  app.add_option("--divergence-error", s.divergence_error_percent, "percent")
      ->capture_default_str();
  app.add_option("--min-iterations", s.min_iterations, "DFSPH density solve")
      ->capture_default_str();
  app.add_option("--cfl", s.cfl_factor)->capture_default_str();
  app.add_option("--volume-factor", s.particle_volume_factor,
                 "particle volume / lattice volume (SPlisHSPlasH: 0.8)")
      ->capture_default_str();
  app.add_option("--boundary-model", s.boundary_model, "particles (Akinci) or distance")
      ->capture_default_str();
  app.add_option("--rest-distance", s.boundary_rest_distance_factor,
                 "where the first layer rests, in radii from the mesh")
      ->capture_default_str();
  app.add_flag("--trace", trace, "print every step's dt and fastest particle to stderr");
  CLI11_PARSE(app, argc, argv);
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                  std::size_t(threads));
  try {
    s.validate("--");
    const Clock::time_point start = Clock::now();
    il::sph::Solver solver(s);
    il::bench::addPeerDamBreak(solver);
    const double setup = seconds(start);
    std::int64_t steps = 0;
    double iterations = 0, divergenceIterations = 0, maxError = 0;
    solver.addStepCallback([&](const il::sph::Solver& sv) {
      ++steps;
      iterations += sv.lastStats().pressureIterations;
      divergenceIterations += sv.lastStats().divergenceIterations;
      maxError = std::max(maxError, sv.lastStats().densityErrorPercent);
      if (trace) traceStep(sv);
    });
    const Clock::time_point stepping = Clock::now();
    if (fps > 0) {
      std::cout << frameFigures(solver).dump() << '\n';
      const int frames = int(std::lround(simulated * fps));
      for (int f = 1; f <= frames; ++f) {
        solver.advance(double(f) / fps - solver.timeSeconds());
        std::cout << frameFigures(solver).dump() << '\n';
      }
    } else {
      solver.advance(simulated);
    }
    const double wall = seconds(stepping);
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const double peak = double(usage.ru_maxrss) * 1024.0;
    const double n = double(solver.particleCount());
    nlohmann::json out = {{"radius", s.particle_radius},
                          {"simulated_seconds", solver.timeSeconds()},
                          {"threads", threads},
                          {"viscosity_model", s.viscosity_model},
                          {"viscosity", s.viscosity},
                          {"particle_volume_factor", s.particle_volume_factor},
                          {"boundary_model", s.boundary_model},
                          {"fluid_particles", solver.particleCount()},
                          {"boundary_particles", solver.boundaryPositions().size()},
                          {"steps", steps},
                          {"setup_s", setup},
                          {"wall_s", wall},
                          {"particle_steps_per_s", double(steps) * n / wall},
                          {"mean_pressure_iterations", iterations / double(steps)},
                          {"mean_divergence_iterations", divergenceIterations / double(steps)},
                          {"max_density_error_percent", maxError},
                          {"solver_fluid_bytes", solver.memoryUsage().fluidBytes},
                          {"solver_neighbor_bytes", solver.memoryUsage().neighborBytes},
                          {"solver_boundary_bytes", solver.memoryUsage().boundaryBytes},
                          {"peak_rss_bytes", peak},
                          {"peak_rss_bytes_per_fluid_particle", peak / n}};
    std::cout << out.dump() << '\n';
  } catch (const il::Error& e) {
    std::cerr << "sph_time_to_solution: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
