#pragma once
/// @file
/// @brief The pressure-solver interface and the name -> factory registry.

#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "il/sph/step_context.h"

namespace il::sph {

/// @brief A method that makes the fluid (nearly) incompressible.
///
/// The solver calls, per step: `beginStep` (densities and neighbours are fresh; the
/// velocities are those at the start of the step), then `maxTimeStepSeconds`, then
/// `solve` with the velocities already advanced by the non-pressure accelerations. `solve`
/// changes the velocities so that x += dt v gives the corrected positions and writes
/// pressures (Pa). Per-particle state kept across steps must follow `remap`.
class PressureSolver {
 public:
  virtual ~PressureSolver() = default;
  virtual std::string name() const = 0;
  /// DFSPH computes its factors and runs the divergence-free solve here.
  virtual void beginStep(StepContext& ctx, double previousTimeStepSeconds) = 0;
  /// Extra bound on dt (e.g. the speed of sound of WCSPH); infinity when none.
  virtual double maxTimeStepSeconds(const StepContext& ctx) const = 0;
  virtual void solve(StepContext& ctx, double timeStepSeconds) = 0;
  /// Particles were reordered or removed: new particle i is former particle oldIndexOfNew[i].
  /// Added particles appear at the end with no history.
  virtual void remap(std::span<const std::uint32_t> oldIndexOfNew) = 0;
  /// Bytes of per-particle state, for memory reports.
  virtual std::size_t memoryBytes() const = 0;
};

/// @brief Name -> factory map of pressure solvers. No global instance: the solver gets
/// one (the built-ins by default), and users add their own methods to a copy.
class PressureSolverRegistry {
 public:
  using Factory = std::function<std::unique_ptr<PressureSolver>(const SolverSettings&)>;

  /// "dfsph" (PressureSolverDFSPH) and "wcsph" (PressureSolverWCSPH).
  static PressureSolverRegistry withBuiltins();

  /// Adds or replaces `name`.
  void add(const std::string& name, Factory factory);
  bool contains(const std::string& name) const { return factories_.count(name) != 0; }
  std::vector<std::string> names() const;
  std::string namesJoined() const;
  /// @throw ConfigError naming `path` when the name is unknown.
  std::unique_ptr<PressureSolver> create(const std::string& name, const SolverSettings& settings,
                                         const std::string& path = "/pressure_solver") const;

 private:
  std::map<std::string, Factory> factories_;
};

}  // namespace il::sph
