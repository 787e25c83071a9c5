#pragma once
/// @file
/// @brief Divergence-free SPH (Bender & Koschier 2015, 2017).

#include <Eigen/Core>

#include "il/sph/pressure_solver.h"

namespace il::sph::detail {
struct DfsphPairArrays;
}

namespace il::sph {

/// @brief DFSPH of Bender & Koschier, "Divergence-free smoothed particle hydrodynamics",
/// SCA 2015, and "Divergence-free SPH for incompressible and viscous fluids", IEEE TVCG
/// 23(3), 2017: a divergence-free solve on the velocities at the start of the step and a
/// constant-density solve on the predicted velocities, both Jacobi-like with the
/// per-particle factor alpha_i = 1 / (|sum_j V_j gradW_ij|^2 + sum_j |V_j gradW_ij|^2).
///
/// Written in density ratios rho/rho0 and volumes V = m/rho0 as in SPlisHSPlasH. Boundary
/// particles (Akinci et al. 2012) enter the densities, the factors and the pressure
/// acceleration with the mirrored stiffness of the fluid particle. The divergence solve
/// ignores particles with fewer than 20 neighbours (free surface, splashes) and only
/// removes compression; the density solve only corrects predicted compression.
///
/// Warm start (optional): each solve first applies half of the previous step's total
/// stiffness to the particles that still compress (positive divergence or predicted
/// density error), as SPlisHSPlasH does.
///
/// Implementation: the iterations work on copies of the positions and velocities padded
/// to 4 floats (one SSE packet per neighbour), rebuild gradW_ij = gradScale_ij (x_i - x_j)
/// from them, sum each particle's pairs into two accumulators (a fixed split, so results
/// do not depend on the thread count; AVX2 builds do eight pairs' coefficients at once with
/// the same result, see sph/dfsph_pair_sums.h), and fold the per-particle update of the stiffness
/// (k_i = source_i alpha_i, total += k_i) into the pair passes: two passes per iteration.
///
/// The reported pressure is p_i = kappa_i rho0 (rho_i/rho0)^2 with kappa_i the total
/// stiffness of the step (constant-density kappa plus the divergence-free solve's
/// stiffness / dt, warm starts included), which makes the step's pressure acceleration
/// equal -grad p / rho.
class PressureSolverDFSPH final : public PressureSolver {
 public:
  explicit PressureSolverDFSPH(const SolverSettings& settings);
  std::string name() const override { return "dfsph"; }
  void beginStep(StepContext& ctx, double previousTimeStepSeconds) override;
  double maxTimeStepSeconds(const StepContext&) const override;
  void solve(StepContext& ctx, double timeStepSeconds) override;
  void remap(std::span<const std::uint32_t> oldIndexOfNew) override;
  std::size_t memoryBytes() const override;

 private:
  /// Positions and velocities padded to 4 floats, (x, y, z, 0): one SSE load and one
  /// packet operation per neighbour instead of three scalar ones. The iterations are
  /// bound by instructions and add latency, not memory (the pair data sit in cache).
  using Vec4f = Eigen::Vector4f;

  void resize(std::size_t n);
  /// Copies the step's positions and velocities into x4_ and v4_.
  void loadState(const StepContext& ctx);
  /// Writes v4_ back to ctx.velocities.
  void storeVelocities(StepContext& ctx) const;
  void computeFactors(const StepContext& ctx);
  detail::DfsphPairArrays pairArrays(const StepContext& ctx) const;
  /// Rate of change of the density ratio of particle i from v4_ (1/s).
  float densityRate(const StepContext& ctx, std::size_t i) const;
  /// source_i = max(0, sum_j V_j (v_i - v_j) . gradW_ij + boundary); mean returned.
  /// Also sets k_i = source_i alpha_i, the next iteration's stiffness.
  double computeDivergence(const StepContext& ctx, bool clampSparse);
  /// source_i = max(1, rho_i + dt * divergence) - 1; mean returned. Also sets k_ as above.
  double computeDensityError(const StepContext& ctx, double dt);
  /// v4_i -= scale (sum_j V_j (k_i + k_j) gradW_ij + sum_b V_b k_i gradW_ib); when `total`
  /// is not null, total_i += k_i in the same pass.
  void applyStiffness(const StepContext& ctx, std::span<const float> k, float scale, float* total);

  double densityTolerance_, divergenceTolerance_;
  int minIterations_, maxIterations_;
  bool divergenceSolve_, warmStart_;
  double divergenceDt_ = 0;               // the step the last divergence solve ran with (s)
  std::vector<float> alpha_;              // m^2
  std::vector<float> source_;             // density error (ratio) or divergence (ratio per s)
  std::vector<float> k_;                  // this iteration's stiffness, m^2 (density) or m^2/s
  std::vector<float> kDensity_;           // total kappa (1/s^2 scale) of the last density solve
  std::vector<float> kDivergence_;        // accumulated stiffness of the last divergence solve
  std::vector<Vec4f> boundaryGrad_;       // sum_b V_b gradW_ib of this step, 1/m (w = 0)
  std::vector<float> boundaryVel_;        // sum_b V_b v_b . gradW_ib of this step, 1/s
  std::vector<std::uint32_t> neighbors_;  // fluid and boundary neighbours (walls' share)
  std::vector<Vec4f> x4_, v4_;            // padded positions (m) and velocities (m/s), w = 0
};

}  // namespace il::sph
