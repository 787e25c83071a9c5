#include "il/landscape/poisson_disk.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "il/core/error.h"
#include "il/core/random.h"
#include "il/core/surface_sampling.h"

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
                      toString(darts) + " candidates for surface area " + toString(mesh.area()) +
                      " (limit 1e9); use a larger sample distance");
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
inline double inverseCellSize(float minDistance) {
  return 1.0 / (double(minDistance) * 1.00001);
}

/// Cell coordinates are clamped to +-2^20 so that three fit one 64-bit key. Clamping is
/// monotone, so points within c still land in the same or neighbouring cells; far-out
/// points merely share boundary cells (more distance tests, same answer).
constexpr std::int32_t kCellLimit = (1 << 20) - 2;

/// Integer cell of a coordinate given in cell units.
inline std::int32_t cellCoord(double x) {
  return static_cast<std::int32_t>(
      std::clamp(std::floor(x), double(-kCellLimit), double(kCellLimit)));
}

inline std::uint64_t cellKey(std::int32_t x, std::int32_t y, std::int32_t z) {
  constexpr std::int64_t bias = 1 << 20;
  return std::uint64_t(x + bias) << 42 | std::uint64_t(y + bias) << 21 | std::uint64_t(z + bias);
}

/// @brief Open-addressing hash map from a grid cell to the chain of samples inside it.
///
/// Flat slots (no node allocation per cell), Fibonacci hashing, linear probing, load
/// <= 1/2; chains live in one `next` array indexed by sample. At most a handful of samples
/// share a cell of edge c.
class CellHash {
 public:
  explicit CellHash(std::size_t expectedCells) { rehash(std::bit_ceil(expectedCells * 2 + 16)); }

  /// First sample in the cell, -1 when empty.
  std::int32_t head(std::uint64_t key) const {
    for (std::size_t i = slot(key);; i = (i + 1) & mask_) {
      const Slot& s = slots_[i];
      if (s.head < 0 || s.key == key) return s.head;
    }
  }
  std::int32_t next(std::int32_t sample) const { return next_[std::size_t(sample)]; }

  void insert(std::uint64_t key, std::int32_t sample) {
    if ((used_ + 1) * 2 > slots_.size()) rehash(slots_.size() * 2);
    Slot& s = find(key);
    if (s.head < 0) {
      s.key = key;
      ++used_;
    }
    if (next_.size() <= std::size_t(sample)) next_.resize(std::size_t(sample) + 1, -1);
    next_[std::size_t(sample)] = s.head;
    s.head = sample;
  }

 private:
  struct Slot {
    std::uint64_t key = 0;
    std::int32_t head = -1;
  };

  std::size_t slot(std::uint64_t key) const {
    return std::size_t((key * 0x9E3779B97F4A7C15ull) >> shift_);
  }

  Slot& find(std::uint64_t key) {
    for (std::size_t i = slot(key);; i = (i + 1) & mask_) {
      Slot& s = slots_[i];
      if (s.head < 0 || s.key == key) return s;
    }
  }

  void rehash(std::size_t capacity) {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(capacity, Slot{});
    mask_ = capacity - 1;
    shift_ = 64 - std::countr_zero(capacity);
    for (const Slot& s : old) {
      if (s.head >= 0) find(s.key) = s;
    }
  }

  std::vector<Slot> slots_;
  std::vector<std::int32_t> next_;
  std::size_t mask_ = 0;
  int shift_ = 64;
  std::size_t used_ = 0;
};

/// Runs dart throwing with `rejects(candidate)` deciding against the kept samples and
/// `keep(candidate)` recording an accepted one. Both variants share this candidate stream.
template <typename Rejects, typename Keep>
void throwDarts(const TriangleMesh& mesh, std::size_t darts, std::uint64_t seed, Rejects&& rejects,
                Keep&& keep) {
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
    // Per axis: the cell, and the gap (in cell units) from p to the lower and upper
    // neighbour cells. A neighbour whose squared gap sum exceeds 1 lies farther than one
    // cell edge (> c) and cannot hold a too-close sample, which skips ~1/4 of the 27 cells.
    // The gaps are lower bounds even for clamped cells, so the pruning never misses.
    std::array<std::int32_t, 3> cell;
    std::array<std::array<double, 3>, 3> gap2;  // [axis][offset + 1]
    for (int a = 0; a < 3; ++a) {
      const double x = double(p[a]) * invC;
      cell[a] = detail::cellCoord(x);
      const double below = std::clamp(x - cell[a], 0.0, 1.0);
      const double above = std::clamp(cell[a] + 1.0 - x, 0.0, 1.0);
      gap2[a] = {below * below, 0.0, above * above};
    }
    // Own cell first, then faces, edges, corners: the nearest samples reject soonest.
    constexpr std::int32_t order[3] = {0, -1, 1};
    for (std::int32_t dz : order) {
      for (std::int32_t dy : order) {
        for (std::int32_t dx : order) {
          if (gap2[0][dx + 1] + gap2[1][dy + 1] + gap2[2][dz + 1] > 1.0) continue;
          const std::uint64_t key = detail::cellKey(cell[0] + dx, cell[1] + dy, cell[2] + dz);
          for (std::int32_t s = cells.head(key); s >= 0; s = cells.next(s)) {
            if (detail::tooClose(p, kept[std::size_t(s)], c2)) return true;
          }
        }
      }
    }
    return false;
  };
  auto keep = [&](const Vec3f& p) {
    cells.insert(detail::cellKey(detail::cellCoord(double(p.x()) * invC),
                                 detail::cellCoord(double(p.y()) * invC),
                                 detail::cellCoord(double(p.z()) * invC)),
                 std::int32_t(kept.size()));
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
