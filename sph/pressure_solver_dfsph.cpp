#include "il/sph/pressure_solver_dfsph.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "il/sph/dfsph_pair_sums.h"
#include "il/sph/particles.h"

namespace il::sph {

namespace {

using Range = tbb::blocked_range<std::size_t>;
using Vec4f = Eigen::Vector4f;

// Below this many neighbours a particle is at the free surface or in a splash, where
// the divergence estimate is unreliable (SPlisHSPlasH uses the same bound in 3D).
constexpr std::uint32_t kMinNeighborsForDivergence = 20;

// Deterministic (thread-count independent) mean, so that iteration counts are repeatable.
double mean(std::span<const float> values) {
  if (values.empty()) return 0;
  const double sum = tbb::parallel_deterministic_reduce(
      Range(0, values.size(), 4096), 0.0,
      [&](const Range& r, double acc) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) acc += values[i];
        return acc;
      },
      [](double a, double b) { return a + b; });
  return sum / double(values.size());
}

}  // namespace

// sum_j V_j (v_i - v_j) . gradW_ij + sum_b V_b (v_i - v_b) . gradW_ib: the rate of change of
// the density ratio (continuity equation), 1/s. The boundary part is
// v_i . boundaryGrad_i - boundaryVel_i with both sums cached per step (boundary particles
// do not move within a step), so iterations never walk the boundary lists.
inline float PressureSolverDFSPH::densityRate(const StepContext& c, std::size_t i) const {
  const NeighborLists& fl = *c.fluid.lists;
  const Vec4f xi = x4_[i], vi = v4_[i];
  const Vec4f sum = detail::densityRateSum(pairArrays(c), fl.offsets[i], fl.offsets[i + 1], xi, vi);
  return sum.sum() + (vi.dot(boundaryGrad_[i]) - boundaryVel_[i]);
}

detail::DfsphPairArrays PressureSolverDFSPH::pairArrays(const StepContext& c) const {
  return {c.fluid.lists->indices.data(), c.fluid.gradScale.data(), c.volumes.data(), x4_.data(),
          v4_.data()};
}

PressureSolverDFSPH::PressureSolverDFSPH(const SolverSettings& s)
    : densityTolerance_(s.density_error_percent * 0.01),
      divergenceTolerance_(s.divergence_error_percent * 0.01),
      minIterations_(s.min_iterations),
      maxIterations_(s.max_iterations),
      divergenceSolve_(s.divergence_solve),
      warmStart_(s.warm_start) {}

double PressureSolverDFSPH::maxTimeStepSeconds(const StepContext&) const {
  return std::numeric_limits<double>::infinity();
}

void PressureSolverDFSPH::resize(std::size_t n) {
  alpha_.resize(n);
  source_.resize(n);
  k_.resize(n);
  kDensity_.resize(n, 0.f);
  kDivergence_.resize(n, 0.f);
  boundaryGrad_.resize(n);
  boundaryVel_.resize(n);
  neighbors_.resize(n);
  x4_.resize(n);
  v4_.resize(n);
}

void PressureSolverDFSPH::loadState(const StepContext& c) {
  tbb::parallel_for(Range(0, c.size()), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Vec3f& x = c.positions[i];
      const Vec3f& v = c.velocities[i];
      x4_[i] = Vec4f(x.x(), x.y(), x.z(), 0.f);
      v4_[i] = Vec4f(v.x(), v.y(), v.z(), 0.f);
    }
  });
}

void PressureSolverDFSPH::storeVelocities(StepContext& c) const {
  tbb::parallel_for(Range(0, c.size()), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) c.velocities[i] = v4_[i].head<3>();
  });
}

void PressureSolverDFSPH::remap(std::span<const std::uint32_t> oldIndexOfNew) {
  // Only the warm-start history survives a step; the rest is recomputed. Particles added
  // since the last step have no history yet: grow first so that their indices exist.
  std::size_t need = 0;
  for (std::uint32_t o : oldIndexOfNew) need = std::max<std::size_t>(need, o + 1);
  if (kDensity_.size() < need) resize(need);
  permuteArray(kDensity_, oldIndexOfNew);
  permuteArray(kDivergence_, oldIndexOfNew);
}

std::size_t PressureSolverDFSPH::memoryBytes() const {
  return (alpha_.capacity() + source_.capacity() + k_.capacity() + kDensity_.capacity() +
          kDivergence_.capacity() + boundaryVel_.capacity() + neighbors_.capacity()) *
             sizeof(float) +
         (boundaryGrad_.capacity() + x4_.capacity() + v4_.capacity()) * sizeof(Vec4f);
}

void PressureSolverDFSPH::computeFactors(const StepContext& c) {
  tbb::parallel_for(Range(0, c.size()), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Vec3f xi = c.positions[i];
      Vec3f sum = Vec3f::Zero();
      float sq = 0.f;
      const NeighborLists& fl = *c.fluid.lists;
      for (std::uint32_t k = fl.offsets[i]; k < fl.offsets[i + 1]; ++k) {
        const Vec3f g = c.volumes[fl.indices[k]] * c.fluid.gradW(k, xi);
        sum += g;
        sq += g.squaredNorm();
      }
      // Boundary sums, kept for the iterations: sum_b V_b gradW_ib and
      // sum_b V_b v_b . gradW_ib.
      Vec3f bsum = Vec3f::Zero();
      float bvel = 0.f;
      const NeighborLists& bl = *c.boundary.lists;
      for (std::uint32_t k = bl.offsets[i]; k < bl.offsets[i + 1]; ++k) {
        const std::uint32_t b = bl.indices[k];
        const Vec3f g = c.boundaryVolumes[b] * c.boundary.gradW(k, xi);
        bsum += g;
        bvel += c.boundaryVelocities[b].dot(g);
      }
      float wallNeighbors = 0.f;
      for (const WallContact& w : c.wallsOf(i)) {
        bsum += w.gradient;
        bvel += w.velocity.dot(w.gradient);
        wallNeighbors += w.neighbors;
      }
      neighbors_[i] = fl.count(i) + bl.count(i) + std::uint32_t(std::lround(wallNeighbors));
      boundaryGrad_[i] = Vec4f(bsum.x(), bsum.y(), bsum.z(), 0.f);
      boundaryVel_[i] = bvel;
      sum += bsum;
      const float denom = sum.squaredNorm() + sq;
      alpha_[i] = denom > 1e-6f ? 1.f / denom : 0.f;
    }
  });
}

double PressureSolverDFSPH::computeDivergence(const StepContext& c, bool clampSparse) {
  tbb::parallel_for(Range(0, c.size()), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      source_[i] = (clampSparse && neighbors_[i] < kMinNeighborsForDivergence)
                       ? 0.f
                       : std::max(0.f, densityRate(c, i));
      k_[i] = source_[i] * alpha_[i];  // the next iteration's stiffness, if there is one
    }
  });
  return mean(source_);
}

double PressureSolverDFSPH::computeDensityError(const StepContext& c, double dt) {
  const float fdt = float(dt);
  tbb::parallel_for(Range(0, c.size()), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      source_[i] = std::max(0.f, c.densityRatios[i] + fdt * densityRate(c, i) - 1.f);
      k_[i] = source_[i] * alpha_[i];  // the next iteration's stiffness, if there is one
    }
  });
  return mean(source_);
}

void PressureSolverDFSPH::applyStiffness(const StepContext& c, std::span<const float> k,
                                         float scale, float* total) {
  const NeighborLists& fl = *c.fluid.lists;
  const detail::DfsphPairArrays pairs = pairArrays(c);
  tbb::parallel_for(Range(0, c.size()), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const float ki = k[i];
      Vec4f dv =
          detail::stiffnessSum(pairs, k.data(), fl.offsets[i], fl.offsets[i + 1], x4_[i], ki);
      if (ki != 0.f) dv += ki * boundaryGrad_[i];
      v4_[i] -= scale * dv;
      if (total) total[i] += ki;
    }
  });
}

void PressureSolverDFSPH::beginStep(StepContext& c, double previousDt) {
  const std::size_t n = c.size();
  resize(n);
  computeFactors(c);
  loadState(c);
  c.stats->divergenceIterations = 0;
  c.stats->divergenceErrorPercent = 0;
  divergenceDt_ = previousDt;
  if (!divergenceSolve_ || n == 0) return;
  if (warmStart_) {
    // Only where the fluid still compresses (as SPlisHSPlasH): last step's stiffness
    // applied to a particle that now separates would push it apart for nothing.
    computeDivergence(c, true);
    tbb::parallel_for(Range(0, n), [&](const Range& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        k_[i] = source_[i] > 0.f ? 0.5f * kDivergence_[i] : 0.f;
        kDivergence_[i] = k_[i];
      }
    });
    applyStiffness(c, k_, 1.f, nullptr);
  } else {
    std::fill(kDivergence_.begin(), kDivergence_.end(), 0.f);
  }
  // The tolerance is a density change per step, so per second it scales with 1/dt.
  const double eta = divergenceTolerance_ / previousDt;
  double err = computeDivergence(c, true);
  int iter = 0;
  while ((err > eta || iter < 1) && iter < maxIterations_) {
    // k_ = source alpha was set by computeDivergence; applyStiffness adds it to the total.
    applyStiffness(c, k_, 1.f, kDivergence_.data());
    err = computeDivergence(c, true);
    ++iter;
  }
  storeVelocities(c);
  c.stats->divergenceIterations = iter;
  c.stats->divergenceErrorPercent = err * previousDt * 100.0;
}

void PressureSolverDFSPH::solve(StepContext& c, double dt) {
  const std::size_t n = c.size();
  resize(n);
  const float invDt = float(1.0 / dt);
  const float dt2 = float(dt * dt);
  loadState(c);
  if (warmStart_ && n > 0) {
    // kDensity_ holds the previous step's kappa (1/s^2 units); k = kappa dt^2 for this dt.
    // Only particles predicted to be compressed get it (see the divergence solve).
    computeDensityError(c, dt);
    tbb::parallel_for(Range(0, n), [&](const Range& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        k_[i] = source_[i] > 0.f ? 0.5f * kDensity_[i] * dt2 : 0.f;
        kDensity_[i] = k_[i];
      }
    });
    applyStiffness(c, k_, invDt, nullptr);
  } else {
    std::fill(kDensity_.begin(), kDensity_.end(), 0.f);
  }
  double err = computeDensityError(c, dt);
  int iter = 0;
  while ((err > densityTolerance_ || iter < minIterations_) && iter < maxIterations_ && n > 0) {
    applyStiffness(c, k_, invDt, kDensity_.data());
    err = computeDensityError(c, dt);
    ++iter;
  }
  storeVelocities(c);
  const float rho0 = c.restDensity;
  const float invDt2 = invDt * invDt;
  // Both solves push with the same operator: over this step the divergence solve's
  // impulse (stiffness k_v, m^2/s) is the pressure kappa_v = k_v / dt. At rest it carries
  // part of the weight of the fluid (its warm start is applied first), so leaving it out
  // under-reports the hydrostatic pressure by about 10 %. The impulse was computed for the
  // step the divergence solve assumed (the previous one), not for this dt: after a
  // shortened step the two differ and k_v / dt would misreport the pressure.
  const bool withDivergence = divergenceSolve_ && kDivergence_.size() == n && divergenceDt_ > 0;
  const float invDivergenceDt = withDivergence ? float(1.0 / divergenceDt_) : 0.f;
  tbb::parallel_for(Range(0, n), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const float ratio = c.densityRatios[i];
      kDensity_[i] *= invDt2;
      const float kappa = kDensity_[i] + (withDivergence ? kDivergence_[i] * invDivergenceDt : 0.f);
      c.pressures[i] = kappa * rho0 * ratio * ratio;
    }
  });
  c.stats->pressureIterations = iter;
  c.stats->densityErrorPercent = err * 100.0;
}

}  // namespace il::sph
