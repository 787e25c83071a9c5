#include "landscape/poisson_disk.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "core/error.h"
#include "core/random.h"
#include "core/surface_sampling.h"

namespace il::landscape {

namespace detail {

/// Beyond this many candidates dart throwing takes minutes; the caller almost certainly
/// mistyped the sample distance or the mesh units.
constexpr double kMaxDarts = 1e9;

std::string toString(double value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

/// Checks the parameters and returns the number of darts to throw.
std::size_t dartCount(const TriangleMesh& mesh, float minDistance, float dartsPerSample) {
  if (!(minDistance > 0.f) || !std::isfinite(minDistance)) {
    throw ConfigError("poisson disk: minDistance must be positive and finite, got " +
                      toString(minDistance));
  }
  if (!(dartsPerSample > 0.f) || !std::isfinite(dartsPerSample)) {
    throw ConfigError("poisson disk: dartsPerSample must be positive and finite, got " +
                      toString(dartsPerSample));
  }
  mesh.validate("poisson disk mesh");
  const double c = minDistance;
  const double darts = std::ceil(double(dartsPerSample) * mesh.area() / (c * c));
  if (!(darts <= kMaxDarts)) {
    throw ConfigError("poisson disk: minDistance " + toString(minDistance) + " needs " +
                      toString(darts) + " candidates for surface area " +
                      toString(mesh.area()) + " (limit 1e9); use a larger sample distance");
  }
  return static_cast<std::size_t>(std::max(darts, 1.0));
}

/// The acceptance rule of the paper, shared by both variants so that they agree bit for
/// bit: a candidate is rejected when some kept sample is at distance <= c.
inline bool tooClose(const Vec3f& a, const Vec3f& b, float c2) {
  return (a - b).squaredNorm() <= c2;
}

/// Reciprocal of the hash cell edge. The edge is c grown by a relative 1e-5: the float
/// distance test may call a pair "too close" up to a few ulps beyond c, and the slack
/// guarantees that such a pair still lies in neighbouring cells, so the hashed variant can
/// never accept what the brute-force one rejects.
inline double inverseCellSize(float minDistance) { return 1.0 / (double(minDistance) * 1.00001); }

/// Integer cell of a coordinate. Clamping keeps far-out coordinates in range; it is
/// monotone, so points within c still land in neighbouring cells.
inline std::int32_t cellCoord(float x, double invCell) {
  const double v = std::floor(double(x) * invCell);
  constexpr double lo = std::numeric_limits<std::int32_t>::min() + 2.0;
  constexpr double hi = std::numeric_limits<std::int32_t>::max() - 2.0;
  return static_cast<std::int32_t>(std::clamp(v, lo, hi));
}

/// @brief Open-addressing hash map from a grid cell to the chain of samples inside it.
///
/// Flat slots (no node allocation per cell) with linear probing; chains live in one
/// `next` array indexed by sample. At most a handful of samples share a cell of edge c.
class CellHash {
 public:
  explicit CellHash(std::size_t expectedCells) { rehash(std::bit_ceil(expectedCells * 2 + 16)); }

  /// First sample in the cell, -1 when empty.
  std::int32_t head(std::int32_t x, std::int32_t y, std::int32_t z) const {
    std::size_t i = hash(x, y, z) & mask_;
    while (true) {
      const Slot& s = slots_[i];
      if (s.head < 0) return -1;
      if (s.x == x && s.y == y && s.z == z) return s.head;
      i = (i + 1) & mask_;
    }
  }
  std::int32_t next(std::int32_t sample) const { return next_[sample]; }

  void insert(std::int32_t x, std::int32_t y, std::int32_t z, std::int32_t sample) {
    if ((used_ + 1) * 2 > slots_.size()) rehash(slots_.size() * 2);
    Slot& s = find(x, y, z);
    if (s.head < 0) {
      s.x = x, s.y = y, s.z = z;
      ++used_;
    }
    if (next_.size() <= std::size_t(sample)) next_.resize(std::size_t(sample) + 1, -1);
    next_[sample] = s.head;
    s.head = sample;
  }

 private:
  struct Slot {
    std::int32_t x = 0, y = 0, z = 0;
    std::int32_t head = -1;
  };

  static std::size_t hash(std::int32_t x, std::int32_t y, std::int32_t z) {
    std::uint64_t h = std::uint64_t(std::uint32_t(x)) * 0x9E3779B97F4A7C15ull;
    h ^= std::uint64_t(std::uint32_t(y)) * 0xC2B2AE3D27D4EB4Full;
    h ^= std::uint64_t(std::uint32_t(z)) * 0x165667B19E3779F9ull;
    return std::size_t(h ^ (h >> 29));
  }

  Slot& find(std::int32_t x, std::int32_t y, std::int32_t z) {
    std::size_t i = hash(x, y, z) & mask_;
    while (true) {
      Slot& s = slots_[i];
      if (s.head < 0 || (s.x == x && s.y == y && s.z == z)) return s;
      i = (i + 1) & mask_;
    }
  }

  void rehash(std::size_t capacity) {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(capacity, Slot{});
    mask_ = capacity - 1;
    for (const Slot& s : old) {
      if (s.head >= 0) find(s.x, s.y, s.z) = s;
    }
  }

  std::vector<Slot> slots_;
  std::vector<std::int32_t> next_;
  std::size_t mask_ = 0;
  std::size_t used_ = 0;
};

/// Runs dart throwing with `rejects(candidate)` deciding against the kept samples and
/// `keep(candidate)` recording an accepted one. Both variants share this candidate stream.
template <typename Rejects, typename Keep>
void throwDarts(const TriangleMesh& mesh, std::size_t darts, std::uint64_t seed,
                Rejects&& rejects, Keep&& keep) {
  const AreaSampler sampler(mesh);
  Rng rng(seed);
  for (std::size_t d = 0; d < darts; ++d) {
    const Vec3f candidate = sampler.sample(rng).position(mesh);
    if (!rejects(candidate)) keep(candidate);
  }
}

}  // namespace detail

std::vector<Vec3f> poissonDiskSamples(const TriangleMesh& mesh, float minDistance,
                                      float dartsPerSample, std::uint64_t seed) {
  const std::size_t darts = detail::dartCount(mesh, minDistance, dartsPerSample);
  const float c2 = minDistance * minDistance;
  const double invC = detail::inverseCellSize(minDistance);
  // A maximal set on area A holds about 0.7 A / c^2 samples (random sequential
  // adsorption); reserving for that avoids most regrowth without a second pass.
  const std::size_t expected = std::min<std::size_t>(
      darts, std::size_t(mesh.area() / (double(minDistance) * minDistance)) + 16);
  std::vector<Vec3f> kept;
  kept.reserve(expected);
  detail::CellHash cells(expected);

  auto rejects = [&](const Vec3f& p) {
    const std::int32_t cx = detail::cellCoord(p.x(), invC);
    const std::int32_t cy = detail::cellCoord(p.y(), invC);
    const std::int32_t cz = detail::cellCoord(p.z(), invC);
    for (std::int32_t dz = -1; dz <= 1; ++dz) {
      for (std::int32_t dy = -1; dy <= 1; ++dy) {
        for (std::int32_t dx = -1; dx <= 1; ++dx) {
          for (std::int32_t s = cells.head(cx + dx, cy + dy, cz + dz); s >= 0; s = cells.next(s)) {
            if (detail::tooClose(p, kept[std::size_t(s)], c2)) return true;
          }
        }
      }
    }
    return false;
  };
  auto keep = [&](const Vec3f& p) {
    cells.insert(detail::cellCoord(p.x(), invC), detail::cellCoord(p.y(), invC),
                 detail::cellCoord(p.z(), invC), std::int32_t(kept.size()));
    kept.push_back(p);
  };
  detail::throwDarts(mesh, darts, seed, rejects, keep);
  return kept;
}

std::vector<Vec3f> poissonDiskSamplesBruteForce(const TriangleMesh& mesh, float minDistance,
                                                float dartsPerSample, std::uint64_t seed) {
  const std::size_t darts = detail::dartCount(mesh, minDistance, dartsPerSample);
  const float c2 = minDistance * minDistance;
  std::vector<Vec3f> kept;
  auto rejects = [&](const Vec3f& p) {
    return std::any_of(kept.begin(), kept.end(),
                       [&](const Vec3f& q) { return detail::tooClose(p, q, c2); });
  };
  auto keep = [&](const Vec3f& p) { kept.push_back(p); };
  detail::throwDarts(mesh, darts, seed, rejects, keep);
  return kept;
}

}  // namespace il::landscape
