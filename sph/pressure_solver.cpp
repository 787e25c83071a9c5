#include "il/sph/pressure_solver.h"

#include "il/core/error.h"
#include "il/sph/pressure_solver_dfsph.h"
#include "il/sph/pressure_solver_wcsph.h"

namespace il::sph {

PressureSolverRegistry PressureSolverRegistry::withBuiltins() {
  PressureSolverRegistry r;
  r.add("dfsph", [](const SolverSettings& s) { return std::make_unique<PressureSolverDFSPH>(s); });
  r.add("wcsph", [](const SolverSettings& s) { return std::make_unique<PressureSolverWCSPH>(s); });
  return r;
}

void PressureSolverRegistry::add(const std::string& name, Factory factory) {
  factories_[name] = std::move(factory);
}

std::vector<std::string> PressureSolverRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& [name, f] : factories_) out.push_back(name);
  return out;
}

std::string PressureSolverRegistry::namesJoined() const {
  std::string out;
  for (const auto& [name, f] : factories_) out += (out.empty() ? "" : ", ") + name;
  return out;
}

std::unique_ptr<PressureSolver> PressureSolverRegistry::create(const std::string& name,
                                                               const SolverSettings& settings,
                                                               const std::string& path) const {
  const auto it = factories_.find(name);
  if (it == factories_.end())
    throw ConfigError(path + ": unknown pressure solver '" + name + "' (known: " + namesJoined() +
                      ")");
  return it->second(settings);
}

}  // namespace il::sph
