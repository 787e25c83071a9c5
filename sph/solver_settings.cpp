#include "il/sph/solver_settings.h"

#include <cmath>
#include <sstream>

#include "il/core/error.h"
#include "il/sph/kernels.h"
#include "il/sph/pressure_solver.h"

namespace il::sph {

namespace {

template <class T>
void require(bool ok, const std::string& path, const char* field, T value, const char* rule) {
  if (ok) return;
  std::ostringstream os;
  os << path << '/' << field << ": " << rule << ", got " << value;
  throw ConfigError(os.str());
}

}  // namespace

void SolverSettings::validate(const std::string& path,
                              const PressureSolverRegistry* registry) const {
  auto positive = [&](double v, const char* field) {
    require(std::isfinite(v) && v > 0, path, field, v, "must be positive and finite");
  };
  positive(particle_radius, "particle_radius");
  // The solver computes in float: kernel gradients scale as 1/r^5 and volumes as r^3,
  // which leave float's range outside about these bounds.
  require(particle_radius >= 1e-6 && particle_radius <= 1e3, path, "particle_radius",
          particle_radius, "must be in [1e-6, 1000] m (the solver computes in single precision)");
  positive(rest_density, "rest_density");
  if (!Kernel::isKnown(kernel))
    throw ConfigError(path + "/kernel: unknown kernel '" + kernel +
                      "' (known: cubic_spline, wendland_c2)");
  require(std::isfinite(support_factor) && support_factor >= 2 && support_factor <= 8, path,
          "support_factor", support_factor, "must be in [2, 8] particle radii");
  const PressureSolverRegistry builtins = PressureSolverRegistry::withBuiltins();
  const PressureSolverRegistry& reg = registry ? *registry : builtins;
  if (!reg.contains(pressure_solver))
    throw ConfigError(path + "/pressure_solver: unknown pressure solver '" + pressure_solver +
                      "' (known: " + reg.namesJoined() + ")");
  require(std::isfinite(particle_volume_factor) && particle_volume_factor >= 0.5 &&
              particle_volume_factor <= 1,
          path, "particle_volume_factor", particle_volume_factor, "must be in [0.5, 1]");
  positive(density_error_percent, "density_error_percent");
  positive(divergence_error_percent, "divergence_error_percent");
  require(min_iterations >= 0, path, "min_iterations", min_iterations, "must be >= 0");
  require(max_iterations >= 1 && max_iterations >= min_iterations, path, "max_iterations",
          max_iterations, "must be >= 1 and >= min_iterations");
  positive(wcsph_stiffness, "wcsph_stiffness");
  require(std::isfinite(wcsph_exponent) && wcsph_exponent >= 1, path, "wcsph_exponent",
          wcsph_exponent, "must be >= 1");
  require(viscosity_model == "xsph" || viscosity_model == "standard", path, "viscosity_model",
          viscosity_model, "must be \"xsph\" or \"standard\"");
  if (viscosity_model == "xsph")
    require(std::isfinite(viscosity) && viscosity >= 0 && viscosity < 1, path, "viscosity",
            viscosity, "must be in [0, 1) (the XSPH coefficient)");
  else
    require(std::isfinite(viscosity) && viscosity >= 0, path, "viscosity", viscosity,
            "must be >= 0 (kinematic viscosity in m^2/s)");
  require(std::isfinite(boundary_viscosity) && boundary_viscosity >= 0, path, "boundary_viscosity",
          boundary_viscosity, "must be >= 0 (m^2/s)");
  require(boundary_viscosity == 0 || viscosity_model == "standard", path, "boundary_viscosity",
          boundary_viscosity, "acts only with viscosity_model \"standard\"");
  require(gravity.allFinite(), path, "gravity", gravity.transpose(), "must be finite");
  require(std::isfinite(cfl_factor) && cfl_factor > 0 && cfl_factor <= 2, path, "cfl_factor",
          cfl_factor, "must be in (0, 2]");
  positive(min_time_step_seconds, "min_time_step_seconds");
  positive(max_time_step_seconds, "max_time_step_seconds");
  require(max_time_step_seconds >= min_time_step_seconds, path, "max_time_step_seconds",
          max_time_step_seconds, "must be >= min_time_step_seconds");
  require(boundary_model == "particles" || boundary_model == "distance", path, "boundary_model",
          boundary_model, "must be \"particles\" or \"distance\"");
  require(sort_interval >= 1, path, "sort_interval", sort_interval, "must be >= 1");
  require(std::isfinite(boundary_min_distance_factor) && boundary_min_distance_factor >= 0 &&
              boundary_min_distance_factor <= 2,
          path, "boundary_min_distance_factor", boundary_min_distance_factor,
          "must be in [0, 2] particle radii");
  require(std::isfinite(boundary_rest_distance_factor) &&
              boundary_rest_distance_factor >= boundary_min_distance_factor &&
              boundary_rest_distance_factor <= 4,
          path, "boundary_rest_distance_factor", boundary_rest_distance_factor,
          "must be in [boundary_min_distance_factor, 4] particle radii");
  // The distance model packs its solid to hold the first layer at the rest distance
  // (WallIntegrals::packingForRestDistance): the solid must reach it, and beyond 3/4 of
  // the support it would have to be more than ~100 times as dense as the fluid.
  require(boundary_model != "distance" || boundary_rest_distance_factor <= 0.75 * support_factor,
          path, "boundary_rest_distance_factor", boundary_rest_distance_factor,
          "must be at most 0.75 support_factor under boundary_model \"distance\"");
  positive(max_pressure_displacement_factor, "max_pressure_displacement_factor");
  require(std::isfinite(max_time_step_growth) && max_time_step_growth >= 1, path,
          "max_time_step_growth", max_time_step_growth, "must be >= 1");
  require(std::isfinite(memory_limit_gib) && memory_limit_gib >= 0, path, "memory_limit_gib",
          memory_limit_gib, "must be >= 0 (0 = the memory available)");
}

}  // namespace il::sph
