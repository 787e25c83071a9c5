#include "il/sph/particles.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include "il/core/error.h"

namespace il::sph {

namespace {

std::uint64_t spreadBits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffull;
  v = (v | v << 16) & 0x1f0000ff0000ffull;
  v = (v | v << 8) & 0x100f00f00f00f00full;
  v = (v | v << 4) & 0x10c30c30c30c30c3ull;
  v = (v | v << 2) & 0x1249249249249249ull;
  return v;
}

template <class T>
void permuteParallel(std::vector<T>& data, std::span<const std::uint32_t> oldIndexOfNew) {
  std::vector<T> out(oldIndexOfNew.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, oldIndexOfNew.size()),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i)
                        out[i] = data[oldIndexOfNew[i]];
                    });
  data.swap(out);
}

}  // namespace

std::uint64_t mortonCode(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  return spreadBits(x) | spreadBits(y) << 1 | spreadBits(z) << 2;
}

void FluidParticles::reserve(std::size_t n) {
  x_.reserve(n);
  v_.reserve(n);
  a_.reserve(n);
  rho_.reserve(n);
  p_.reserve(n);
  m_.reserve(n);
  id_.reserve(n);
}

ParticleId FluidParticles::add(const Vec3f& positionMetres, const Vec3f& velocityMetresPerSecond,
                               float massKg) {
  x_.push_back(positionMetres);
  v_.push_back(velocityMetresPerSecond);
  a_.push_back(Vec3f::Zero());
  rho_.push_back(0.f);
  p_.push_back(0.f);
  m_.push_back(massKg);
  id_.push_back(nextId_);
  return nextId_++;
}

void FluidParticles::permute(std::span<const std::uint32_t> oldIndexOfNew) {
  permuteParallel(x_, oldIndexOfNew);
  permuteParallel(v_, oldIndexOfNew);
  permuteParallel(a_, oldIndexOfNew);
  permuteParallel(rho_, oldIndexOfNew);
  permuteParallel(p_, oldIndexOfNew);
  permuteParallel(m_, oldIndexOfNew);
  permuteParallel(id_, oldIndexOfNew);
}

std::vector<std::uint32_t> FluidParticles::compact(std::span<const std::uint8_t> keep) {
  if (keep.size() != size())
    throw DataError("FluidParticles::compact: keep mask has " + std::to_string(keep.size()) +
                    " entries for " + std::to_string(size()) + " particles");
  std::vector<std::uint32_t> oldIndexOfNew;
  oldIndexOfNew.reserve(size());
  for (std::size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) oldIndexOfNew.push_back(static_cast<std::uint32_t>(i));
  permute(oldIndexOfNew);
  return oldIndexOfNew;
}

std::vector<std::uint32_t> FluidParticles::sortMorton(float cellSizeMetres) {
  const std::size_t n = size();
  std::vector<std::uint32_t> order(n);
  if (n == 0) return order;
  const Vec3f lo = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n), Vec3f::Constant(INFINITY).eval(),
      [&](const tbb::blocked_range<std::size_t>& r, Vec3f m) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) m = m.cwiseMin(x_[i]);
        return m;
      },
      [](const Vec3f& a, const Vec3f& b) { return a.cwiseMin(b); });
  const float inv = 1.f / cellSizeMetres;
  // Key in the high bits, index in the low 32: a plain sort is then stable and exact.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n), [&](const tbb::blocked_range<
                                                               std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Vec3f c = ((x_[i] - lo) * inv).cwiseMax(0.f);
      // Non-finite positions land in cell 0; the solver reports them.
      auto cell = [](float f) {
        return std::isfinite(f) ? static_cast<std::uint32_t>(std::min(f, 2097151.f)) : 0u;
      };
      keys[i] = {mortonCode(cell(c.x()), cell(c.y()), cell(c.z())), static_cast<std::uint32_t>(i)};
    }
  });
  tbb::parallel_sort(keys.begin(), keys.end());
  for (std::size_t i = 0; i < n; ++i) order[i] = keys[i].second;
  permute(order);
  return order;
}

std::size_t FluidParticles::memoryBytes() const {
  return (x_.capacity() + v_.capacity() + a_.capacity()) * sizeof(Vec3f) +
         (rho_.capacity() + p_.capacity() + m_.capacity()) * sizeof(float) +
         id_.capacity() * sizeof(ParticleId);
}

}  // namespace il::sph
