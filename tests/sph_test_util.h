#pragma once
// Shared by the SPH tests: a pressure solver that does nothing, to isolate the other parts
// of a step (the leak guard, the viscous forces) from the pressure coupling.

#include <memory>

#include "il/sph/pressure_solver.h"

namespace il::sph::test_util {

class NoPressure final : public PressureSolver {
 public:
  std::string name() const override { return "none"; }
  void beginStep(StepContext&, double) override {}
  double maxTimeStepSeconds(const StepContext&) const override { return 1e30; }
  void solve(StepContext&, double) override {}
  void remap(std::span<const std::uint32_t>) override {}
  std::size_t memoryBytes() const override { return 0; }
};

/// The built-in pressure solvers plus "none" (NoPressure).
inline PressureSolverRegistry registryWithNoPressure() {
  PressureSolverRegistry registry = PressureSolverRegistry::withBuiltins();
  registry.add("none", [](const SolverSettings&) { return std::make_unique<NoPressure>(); });
  return registry;
}

}  // namespace il::sph::test_util
