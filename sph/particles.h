#pragma once
/// @file
/// @brief Structure-of-arrays fluid particle set with stable ids and Morton sorting.

#include <cstdint>
#include <span>
#include <vector>

#include "il/core/particle_view.h"
#include "il/core/types.h"

namespace il::sph {

/// @brief Fluid particles as parallel arrays (structure of arrays).
///
/// Element i of every array belongs to the same particle. Ids are handed out from a
/// counter and never reused, so that a deleted and re-emitted particle gets a new id and
/// a trajectory never jumps. Sorting and compaction permute every array together.
///
/// Thread safety: none; the solver owns the set and mutates it between parallel loops.
class FluidParticles {
 public:
  std::size_t size() const { return x_.size(); }
  bool empty() const { return x_.empty(); }
  void reserve(std::size_t n);

  /// @brief Appends one particle and returns its new id.
  /// @param massKg particle mass in kg (> 0).
  ParticleId add(const Vec3f& positionMetres, const Vec3f& velocityMetresPerSecond, float massKg);

  /// @brief Keeps the particles with keep[i] != 0, in order (compaction after deletion).
  /// @return oldIndexOfNew: for each surviving particle its former index.
  std::vector<std::uint32_t> compact(std::span<const std::uint8_t> keep);

  /// @brief Reorders every array so that new particle i is former particle oldIndexOfNew[i].
  /// oldIndexOfNew must be a permutation of [0, size()) (or a subset, for compaction).
  void permute(std::span<const std::uint32_t> oldIndexOfNew);

  /// @brief Sorts particles along a Morton (z-order) curve of cells of `cellSizeMetres`.
  ///
  /// Neighbours in space become neighbours in memory, which keeps the neighbour loops in
  /// cache. Ties (same cell) keep their current order, so the sort is deterministic.
  /// @return oldIndexOfNew, for callers that keep per-particle state of their own.
  std::vector<std::uint32_t> sortMorton(float cellSizeMetres);

  /// Next id that `add` will hand out (ids are never reused).
  ParticleId nextId() const { return nextId_; }

  // Zero-copy access. Spans stay valid until particles are added, removed or sorted.
  std::span<Vec3f> positions() { return x_; }
  std::span<const Vec3f> positions() const { return x_; }
  std::span<Vec3f> velocities() { return v_; }
  std::span<const Vec3f> velocities() const { return v_; }
  /// Accelerations (m/s^2) of the last step's non-pressure forces; solver scratch.
  std::span<Vec3f> accelerations() { return a_; }
  std::span<const Vec3f> accelerations() const { return a_; }
  /// Densities in kg/m^3.
  std::span<float> densities() { return rho_; }
  std::span<const float> densities() const { return rho_; }
  /// Pressures in Pa.
  std::span<float> pressures() { return p_; }
  std::span<const float> pressures() const { return p_; }
  /// Masses in kg.
  std::span<const float> masses() const { return m_; }
  std::span<const ParticleId> ids() const { return id_; }

  /// Bytes held by the arrays (capacity), for memory reports.
  std::size_t memoryBytes() const;

 private:
  std::vector<Vec3f> x_, v_, a_;
  std::vector<float> rho_, p_, m_;
  std::vector<ParticleId> id_;
  ParticleId nextId_ = 0;
};

/// Interleaves the low 21 bits of x, y, z into a 63-bit Morton code (x in bit 0).
std::uint64_t mortonCode(std::uint32_t x, std::uint32_t y, std::uint32_t z);

/// Applies oldIndexOfNew to one array (helper for per-particle state outside the set).
template <class T>
void permuteArray(std::vector<T>& data, std::span<const std::uint32_t> oldIndexOfNew) {
  std::vector<T> out(oldIndexOfNew.size());
  for (std::size_t i = 0; i < oldIndexOfNew.size(); ++i) out[i] = data[oldIndexOfNew[i]];
  data.swap(out);
}

}  // namespace il::sph
