#include "il/sph/neighbor_grid.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <memory>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

// The hand-vectorised paths: SSSE3 (native builds on x86 CPUs since 2006), SSE2 (baseline
// x86-64 builds) or plain C++ (other CPUs; IL_NO_SIMD forces it, for the tests of it).
#if !defined(IL_NO_SIMD) && defined(__SSSE3__)
#define IL_GRID_SIMD 2
#include <tmmintrin.h>
#elif !defined(IL_NO_SIMD) && defined(__SSE2__)
#define IL_GRID_SIMD 1
#include <emmintrin.h>
#else
#define IL_GRID_SIMD 0
#endif

#include "il/core/error.h"

namespace il::sph {

namespace {

using Range = tbb::blocked_range<std::size_t>;

struct Bounds {
  Vec3f lo = Vec3f::Constant(INFINITY), hi = Vec3f::Constant(-INFINITY);
};

// Queries are processed in fixed chunks, each staged and then appended in order (query),
// so that no second counting pass over the neighbours is needed. The chunk size is a
// constant, so the output does not depend on the thread count.
constexpr std::size_t kQueryChunk = 2048;

// |q - p|^2 in the order Eigen's squaredNorm() sums a 3-vector, x^2 + (y^2 + z^2), and
// the SIMD paths sum each lane: the same bits as (q - p).squaredNorm().
inline float squaredDistance(const Vec3f& q, float px, float py, float pz) {
  const float dx = q.x() - px, dy = q.y() - py, dz = q.z() - pz;
  return dx * dx + (dy * dy + dz * dz);
}

// Slots past a row's end that a query may write (4-wide packed stores).
constexpr std::size_t kRowSlack = 4;

#if IL_GRID_SIMD == 2
// For each 4-bit hit mask, the byte shuffle that moves the hit lanes (32 bits each) to
// the front, in lane order.
struct PackTable {
  alignas(16) std::uint8_t bytes[16][16];
  constexpr PackTable() : bytes{} {
    for (unsigned m = 0; m < 16; ++m) {
      unsigned o = 0;
      for (unsigned l = 0; l < 4; ++l)
        if ((m >> l) & 1u)
          for (unsigned b = 0; b < 4; ++b) bytes[m][o++] = std::uint8_t(4 * l + b);
      while (o < 16) bytes[m][o++] = 0x80;
    }
  }
};
constexpr PackTable kPackLanes;
#endif

// The x-spans of the grid rows y0..y1 that a query's sphere reaches within one z-slab,
// all rows of the slab at once (a query visits ~25 rows holding ~4 candidates each, so
// the per-row set-up costs as much as the candidate tests). In cell units, g the query.
// A span only has to contain the reached cells: clamping to the grid instead of skipping
// rows that the sphere misses in x only adds candidates that the exact distance test then
// rejects.
class RowSpans {
 public:
  // Rows per query: y1 - y0 <= 2 rc + 1 < 8, since the cells are at least half the radius.
  static constexpr int kLanes = 8;

  RowSpans(const Vec3f& g, int y0, int y1, float xMax) {
    valid_ = y1 >= y0 ? (1u << (y1 - y0 + 1)) - 1u : 0u;
#if IL_GRID_SIMD >= 1
    const __m128 gy = _mm_set1_ps(g.y()), zero = _mm_setzero_ps(), one = _mm_set1_ps(1.f);
    for (int h = 0; h < 2; ++h) {
      const __m128 y =
          _mm_cvtepi32_ps(_mm_add_epi32(_mm_set1_epi32(y0 + 4 * h), _mm_setr_epi32(0, 1, 2, 3)));
      // Distance from q to the row's cells in y (0 inside them).
      const __m128 d =
          _mm_max_ps(_mm_max_ps(_mm_sub_ps(y, gy), _mm_sub_ps(gy, _mm_add_ps(y, one))), zero);
      gy2_[h] = _mm_mul_ps(d, d);
    }
    gx_ = _mm_set1_ps(g.x());
    xMax_ = _mm_set1_ps(xMax);
#else
    for (int l = 0; l < kLanes; ++l) {
      const float y = float(y0 + l);
      const float d = std::max({y - g.y(), g.y() - (y + 1.f), 0.f});
      gy2_[l] = d * d;
    }
    gx_ = g.x();
    xMax_ = xMax;
#endif
  }

  /// Bit l set: row y0 + l is reached, with cells x0[l]..x1[l]. remZ = rc2 - (z distance)^2.
  unsigned slab(float remZ, std::int32_t* x0, std::int32_t* x1) const {
#if IL_GRID_SIMD >= 1
    const __m128 rz = _mm_set1_ps(remZ), zero = _mm_setzero_ps();
    const __m128 r0 = _mm_sub_ps(rz, gy2_[0]), r1 = _mm_sub_ps(rz, gy2_[1]);
    const unsigned rows = (unsigned(_mm_movemask_ps(_mm_cmpgt_ps(r0, zero))) |
                           unsigned(_mm_movemask_ps(_mm_cmpgt_ps(r1, zero))) << 4) &
                          valid_;
    if (rows == 0) return 0;
    const __m128 rem[2] = {r0, r1};
    for (int h = 0; h < 2; ++h) {
      const __m128 w = _mm_sqrt_ps(_mm_max_ps(rem[h], zero));
      // Clamped to [0, xMax] before truncating, so truncation is a floor.
      const __m128 a = _mm_min_ps(_mm_max_ps(_mm_sub_ps(gx_, w), zero), xMax_);
      const __m128 b = _mm_min_ps(_mm_max_ps(_mm_add_ps(gx_, w), zero), xMax_);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(x0 + 4 * h), _mm_cvttps_epi32(a));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(x1 + 4 * h), _mm_cvttps_epi32(b));
    }
    return rows;
#else
    unsigned rows = 0;
    for (int l = 0; l < kLanes; ++l) {
      const float rem = remZ - gy2_[l];
      if (!(rem > 0.f) || !((valid_ >> l) & 1u)) continue;
      const float w = std::sqrt(rem);
      x0[l] = std::int32_t(std::clamp(gx_ - w, 0.f, xMax_));
      x1[l] = std::int32_t(std::clamp(gx_ + w, 0.f, xMax_));
      rows |= 1u << l;
    }
    return rows;
#endif
  }

 private:
  unsigned valid_;
#if IL_GRID_SIMD >= 1
  __m128 gy2_[2], gx_, xMax_;
#else
  float gy2_[kLanes], gx_, xMax_;
#endif
};

}  // namespace

void NeighborGrid::build(std::span<const Vec3f> points, float cellSizeMetres, bool markReach) {
  if (!(cellSizeMetres > 0.f) || !std::isfinite(cellSizeMetres))
    throw ConfigError("NeighborGrid: cell size must be positive, got " +
                      std::to_string(cellSizeMetres));
  const std::size_t n = points.size();
  if (n >= std::size_t(UINT32_MAX)) throw DataError("NeighborGrid: too many points");
  sortedIndex_.assign(n + 3, 0);  // padded for 4-wide loads, as the coordinates
  sortedX_.resize(n + 3);
  sortedY_.resize(n + 3);
  sortedZ_.resize(n + 3);
  cellOfPoint_.resize(n);
  reach_.clear();
  if (n == 0) {
    cellStart_.assign(1, 0);
    dims_.setZero();
    return;
  }
  const Bounds b = tbb::parallel_reduce(
      Range(0, n), Bounds{},
      [&](const Range& r, Bounds acc) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          // Non-finite points would poison the bounds; they go to cell 0 below and the
          // solver reports them by its own check.
          if (!points[i].allFinite()) continue;
          acc.lo = acc.lo.cwiseMin(points[i]);
          acc.hi = acc.hi.cwiseMax(points[i]);
        }
        return acc;
      },
      [](Bounds a, const Bounds& c) {
        a.lo = a.lo.cwiseMin(c.lo);
        a.hi = a.hi.cwiseMax(c.hi);
        return a;
      });
  origin_ = b.lo.allFinite() ? b.lo : Vec3f::Zero();
  const Vec3f extent = b.lo.allFinite() ? (b.hi - b.lo).eval() : Vec3f::Zero();
  const double maxCells = std::max<double>(8.0 * double(n), double(1 << 21));
  // Half-size cells: the rows a sphere of the full radius touches, clipped per row, hold
  // about half the candidates of the classic 3x3x3 block of radius-sized cells.
  maxRadius_ = cellSizeMetres;
  cell_ = 0.5f * cellSizeMetres;
  for (;;) {
    const Eigen::Vector3d d = (extent.cast<double>() / double(cell_)).array().floor() + 1.0;
    if (d.prod() <= maxCells) {
      dims_ = d.cast<int>();
      break;
    }
    cell_ *= 1.25f;
  }
  invCell_ = 1.f / cell_;
  const std::size_t cells = std::size_t(dims_.x()) * dims_.y() * dims_.z();
  cellStart_.assign(cells + 1, 0);

  tbb::parallel_for(Range(0, n), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      std::uint32_t key = 0;
      if (points[i].allFinite()) {
        const Eigen::Vector3i c = ((points[i] - origin_) * invCell_)
                                      .cast<int>()
                                      .cwiseMax(0)
                                      .cwiseMin(dims_ - Eigen::Vector3i::Ones());
        key = std::uint32_t((std::size_t(c.z()) * dims_.y() + c.y()) * dims_.x() + c.x());
      }
      cellOfPoint_[i] = key;
      std::atomic_ref<std::uint32_t>(cellStart_[key + 1]).fetch_add(1, std::memory_order_relaxed);
    }
  });
  for (std::size_t c = 0; c < cells; ++c) cellStart_[c + 1] += cellStart_[c];
  std::vector<std::uint32_t> cursor(cellStart_.begin(), cellStart_.end() - 1);
  tbb::parallel_for(Range(0, n), [&](const Range& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const std::uint32_t slot = std::atomic_ref<std::uint32_t>(cursor[cellOfPoint_[i]])
                                     .fetch_add(1, std::memory_order_relaxed);
      sortedIndex_[slot] = static_cast<std::uint32_t>(i);
    }
  });
  tbb::parallel_for(Range(0, cells, 4096), [&](const Range& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c) {
      const auto first = sortedIndex_.begin() + cellStart_[c];
      const auto last = sortedIndex_.begin() + cellStart_[c + 1];
      if (last - first > 1) std::sort(first, last);
    }
  });
  tbb::parallel_for(Range(0, n), [&](const Range& r) {
    for (std::size_t k = r.begin(); k != r.end(); ++k) {
      const Vec3f p = points[sortedIndex_[k]];
      sortedX_[k] = p.x();
      sortedY_[k] = p.y();
      sortedZ_[k] = p.z();
    }
  });
  for (std::size_t k = n; k < n + 3; ++k) sortedX_[k] = sortedY_[k] = sortedZ_[k] = INFINITY;
  if (markReach) markReachableCells();
}

void NeighborGrid::markReachableCells() {
  // A point closer than the radius R to a query lies at most ceil(R / cell) cells away from
  // the query's cell along each axis (also for a query outside the grid, whose cell is
  // clamped towards the points); one more cell covers the rounding of the cell
  // coordinates. So: occupancy dilated by that many cells per axis, one axis after the
  // other, each as a running window count over a line of cells.
  const int reach = int(std::ceil(maxRadius_ / cell_)) + 1;
  const std::size_t nx = dims_.x(), ny = dims_.y(), nz = dims_.z(), cells = nx * ny * nz;
  std::vector<std::uint8_t> a(cells), b(cells);
  tbb::parallel_for(Range(0, cells, 4096), [&](const Range& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c)
      a[c] = cellStart_[c + 1] > cellStart_[c] ? 1 : 0;
  });
  // Dilates `in` into `out` along the axis with `len` cells spaced `stride` apart; `lines`
  // enumerates the first cell of every line.
  const auto dilate = [&](const std::vector<std::uint8_t>& in, std::vector<std::uint8_t>& out,
                          std::size_t len, std::size_t stride, std::size_t lineCount,
                          auto firstOfLine) {
    tbb::parallel_for(Range(0, lineCount, 64), [&](const Range& r) {
      for (std::size_t line = r.begin(); line != r.end(); ++line) {
        const std::size_t base = firstOfLine(line);
        int count = 0;  // occupied cells in [i - reach, i + reach]
        for (std::size_t i = 0; i < std::min<std::size_t>(reach, len); ++i)
          count += in[base + i * stride];
        for (std::size_t i = 0; i < len; ++i) {
          if (i + reach < len) count += in[base + (i + reach) * stride];
          if (i >= std::size_t(reach) + 1) count -= in[base + (i - reach - 1) * stride];
          out[base + i * stride] = count > 0 ? 1 : 0;
        }
      }
    });
  };
  dilate(a, b, nx, 1, ny * nz, [&](std::size_t l) { return l * nx; });
  dilate(b, a, ny, nx, nx * nz, [&](std::size_t l) { return (l / nx) * nx * ny + l % nx; });
  dilate(a, b, nz, nx * ny, nx * ny, [&](std::size_t l) { return l; });
  reach_ = std::move(b);
}

void NeighborGrid::query(std::span<const Vec3f> queries, float radiusMetres, NeighborLists& out,
                         bool excludeSelf, std::vector<float>* squaredDistances) const {
  if (!(radiusMetres <= maxRadius_ * (1.f + 1e-6f)))
    throw ConfigError("NeighborGrid::query: radius " + std::to_string(radiusMetres) +
                      " exceeds the grid's build radius " + std::to_string(maxRadius_));
  const std::size_t m = queries.size();
  out.offsets.assign(m + 1, 0);
  if (m == 0 || pointCount() == 0) {
    out.indices.clear();
    if (squaredDistances) squaredDistances->clear();
    return;
  }
  const bool withDistances = squaredDistances != nullptr;
  const float r2 = radiusMetres * radiusMetres;
  const std::size_t chunks = (m + kQueryChunk - 1) / kQueryChunk;
  // Chunks are searched in parallel into staging rows (written without zero-filling
  // first: every slot read back was written) and appended to the lists in chunk order, in
  // a pipeline: the staging holds the chunks in flight, a few hundred kB, not a second copy
  // of the lists. (Each chunk had its own buffer until session 6: 8 bytes per pair kept
  // between steps, as much as the lists themselves.) Slot chunk % slots is free again when
  // its chunk re-enters: at most `slots` chunks are in flight and they leave in order.
  const std::size_t slots =
      std::min(chunks, 2 * std::size_t(std::max(1, tbb::this_task_arena::max_concurrency())));
  std::vector<Staged> staged;
  {
    std::lock_guard<std::mutex> lock(stagingPool_->mutex);
    staged.swap(stagingPool_->buffers);
  }
  staged.resize(slots);
  const std::size_t nx = dims_.x(), ny = dims_.y();
  const float rc = radiusMetres * invCell_, rc2 = rc * rc;
  const float big = float(dims_.maxCoeff() + 2);
  auto searchChunk = [&](std::size_t chunk) {
    // Locals, not members or captures: the stores into the row buffers are unsigned ints,
    // which may alias dims_ (int) and would make the compiler reload them in the row loop.
    const std::uint32_t* cellStart = cellStart_.data();
    const std::uint32_t* sortedIndex = sortedIndex_.data();
    const float* sx = sortedX_.data();
    const float* sy = sortedY_.data();
    const float* sz = sortedZ_.data();
    const std::uint8_t* reach = reach_.empty() ? nullptr : reach_.data();
    const Vec3f origin = origin_;
    const float invCell = invCell_, r2l = r2, rcl = rc, rc2l = rc2, bigl = big;
    const int dimX = dims_.x(), dimY = dims_.y(), dimZ = dims_.z();
    const std::size_t nxl = nx, nyl = ny;
    {
      Staged& buf = staged[chunk % slots];
      if (buf.capacity < kQueryChunk * 48 || !buf.data) {
        buf.capacity = kQueryChunk * 48;
        buf.data = std::make_unique_for_overwrite<std::uint32_t[]>(buf.capacity);
      }
      if (withDistances && buf.d2Capacity < buf.capacity) {
        buf.d2 = std::make_unique_for_overwrite<float[]>(buf.capacity);
        buf.d2Capacity = buf.capacity;
      }
      std::size_t used = 0;
      const std::size_t end = std::min(m, (chunk + 1) * kQueryChunk);
      for (std::size_t i = chunk * kQueryChunk; i < end; ++i) {
        const Vec3f q = queries[i];
        const std::size_t before = used;
        const std::uint32_t self = excludeSelf ? std::uint32_t(i) : UINT32_MAX;
        if (q.allFinite() && reach) {
          const Eigen::Vector3i c = ((q - origin) * invCell)
                                        .cwiseMax(-1.f)
                                        .cwiseMin(bigl)
                                        .cast<int>()
                                        .cwiseMax(0)
                                        .cwiseMin(Eigen::Vector3i(dimX - 1, dimY - 1, dimZ - 1));
          if (!reach[(std::size_t(c.z()) * nyl + c.y()) * nxl + c.x()]) {
            out.offsets[i + 1] = 0;
            continue;  // no point within the radius of this cell
          }
        }
        if (q.allFinite()) {
          // Everything in cell units. Clamping to [-2, big] keeps far-away queries from
          // overflowing the int conversion, and makes int(v + 2) - 2 a floor (std::floor
          // is a library call without SSE4.1).
          const Vec3f g = ((q - origin) * invCell).cwiseMax(-2.f).cwiseMin(bigl);
          auto fl = [](float v) { return int(v + 2.f) - 2; };
          const int z0 = std::max(fl(g.z() - rcl), 0), z1 = std::min(fl(g.z() + rcl), dimZ - 1);
          const int y0 = std::max(fl(g.y() - rcl), 0), y1 = std::min(fl(g.y() + rcl), dimY - 1);
          const RowSpans spans(g, y0, y1, float(dimX - 1));
          for (int z = z0; z <= z1; ++z) {
            // Distance from q to the slab of cells z (0 inside it), in cell units.
            const float gz = std::max({float(z) - g.z(), g.z() - float(z + 1), 0.f});
            const float remZ = rc2l - gz * gz;
            if (remZ <= 0.f) continue;
            std::int32_t x0s[RowSpans::kLanes], x1s[RowSpans::kLanes];
            unsigned rows = spans.slab(remZ, x0s, x1s);
            const std::size_t slabBase = std::size_t(z) * nyl;
            for (; rows != 0; rows &= rows - 1) {
              const int l = std::countr_zero(rows);
              const std::size_t row = (slabBase + std::size_t(y0 + l)) * nxl;
              const std::uint32_t kb = cellStart[row + x0s[l]], ke = cellStart[row + x1s[l] + 1];
              if (kb == ke) continue;
              // Branch-free append: about half the candidates hit, at random, which a
              // branch would mispredict; write always and advance the end on a hit.
              if (buf.capacity < used + (ke - kb) + kRowSlack) {
                const std::size_t grown = 2 * (used + (ke - kb) + kRowSlack);
                auto bigger = std::make_unique_for_overwrite<std::uint32_t[]>(grown);
                std::copy(buf.data.get(), buf.data.get() + used, bigger.get());
                buf.data = std::move(bigger);
                if (withDistances) {
                  auto biggerD2 = std::make_unique_for_overwrite<float[]>(grown);
                  std::copy(buf.d2.get(), buf.d2.get() + used, biggerD2.get());
                  buf.d2 = std::move(biggerD2);
                  buf.d2Capacity = grown;
                }
                buf.capacity = grown;
              }
              std::uint32_t* out = buf.data.get();
              if (withDistances) {
                float* outD2 = buf.d2.get();
                std::uint32_t k = kb;
#if IL_GRID_SIMD == 2
                // Four candidates at a time: the same operations per lane as
                // (q - p).squaredNorm(), which Eigen sums as x^2 + (y^2 + z^2); the hits
                // are packed to the front with one byte shuffle (the coordinate and index
                // arrays are padded by 3, the rows by kRowSlack).
                const __m128 qx = _mm_set1_ps(q.x()), qy = _mm_set1_ps(q.y()),
                             qz = _mm_set1_ps(q.z()), rr = _mm_set1_ps(r2l);
                const __m128i selfv = _mm_set1_epi32(std::int32_t(self));
                for (; k < ke; k += 4) {
                  const __m128 dx = _mm_sub_ps(qx, _mm_loadu_ps(sx + k));
                  const __m128 dy = _mm_sub_ps(qy, _mm_loadu_ps(sy + k));
                  const __m128 dz = _mm_sub_ps(qz, _mm_loadu_ps(sz + k));
                  const __m128 d2v = _mm_add_ps(_mm_mul_ps(dx, dx),
                                                _mm_add_ps(_mm_mul_ps(dy, dy), _mm_mul_ps(dz, dz)));
                  const __m128i jv =
                      _mm_loadu_si128(reinterpret_cast<const __m128i*>(sortedIndex + k));
                  const unsigned inRow = ke - k >= 4 ? 15u : (1u << (ke - k)) - 1u;
                  const unsigned bits =
                      unsigned(_mm_movemask_ps(_mm_cmplt_ps(d2v, rr))) & inRow &
                      ~unsigned(_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(jv, selfv))));
                  const __m128i pack =
                      _mm_load_si128(reinterpret_cast<const __m128i*>(kPackLanes.bytes[bits]));
                  _mm_storeu_si128(reinterpret_cast<__m128i*>(out + used),
                                   _mm_shuffle_epi8(jv, pack));
                  _mm_storeu_si128(reinterpret_cast<__m128i*>(outD2 + used),
                                   _mm_shuffle_epi8(_mm_castps_si128(d2v), pack));
                  used += std::size_t(std::popcount(bits));
                }
#elif IL_GRID_SIMD == 1
                // Four candidates at a time: the same operations per lane as
                // (q - p).squaredNorm(), which Eigen sums as x^2 + (y^2 + z^2).
                const __m128 qx = _mm_set1_ps(q.x()), qy = _mm_set1_ps(q.y()),
                             qz = _mm_set1_ps(q.z()), rr = _mm_set1_ps(r2l);
                for (; k + 1 < ke; k += 4) {
                  const __m128 dx = _mm_sub_ps(qx, _mm_loadu_ps(sx + k));
                  const __m128 dy = _mm_sub_ps(qy, _mm_loadu_ps(sy + k));
                  const __m128 dz = _mm_sub_ps(qz, _mm_loadu_ps(sz + k));
                  const __m128 d2v = _mm_add_ps(_mm_mul_ps(dx, dx),
                                                _mm_add_ps(_mm_mul_ps(dy, dy), _mm_mul_ps(dz, dz)));
                  const unsigned bits = unsigned(_mm_movemask_ps(_mm_cmplt_ps(d2v, rr)));
                  alignas(16) float d2s[4];
                  _mm_store_ps(d2s, d2v);
                  const std::uint32_t lanes = std::min<std::uint32_t>(4, ke - k);
                  for (std::uint32_t l = 0; l < lanes; ++l) {
                    const std::uint32_t j = sortedIndex[k + l];
                    out[used] = j;
                    outD2[used] = d2s[l];
                    used += ((bits >> l) & 1u) & (j != self);
                  }
                }
#endif
                for (; k < ke; ++k) {
                  const std::uint32_t j = sortedIndex[k];
                  const float d2 = squaredDistance(q, sx[k], sy[k], sz[k]);
                  out[used] = j;
                  outD2[used] = d2;
                  used += (d2 < r2l) & (j != self);
                }
              } else {
                for (std::uint32_t k = kb; k < ke; ++k) {
                  const std::uint32_t j = sortedIndex[k];
                  out[used] = j;
                  used += (squaredDistance(q, sx[k], sy[k], sz[k]) < r2l) & (j != self);
                }
              }
            }
          }
        }
        out.offsets[i + 1] = static_cast<std::uint32_t>(used - before);
      }
      buf.used = used;
    }
  };
  // Appending keeps the lists' capacity from the last query: no zero-filling, and no
  // reallocation once the pair count has settled.
  out.indices.clear();
  if (withDistances) squaredDistances->clear();
  std::size_t next = 0;
  tbb::parallel_pipeline(
      slots, tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                                 [&](tbb::flow_control& fc) -> std::size_t {
                                                   if (next == chunks) fc.stop();
                                                   return next++;
                                                 }) &
                 tbb::make_filter<std::size_t, std::size_t>(tbb::filter_mode::parallel,
                                                            [&](std::size_t chunk) {
                                                              searchChunk(chunk);
                                                              return chunk;
                                                            }) &
                 tbb::make_filter<std::size_t, void>(
                     tbb::filter_mode::serial_in_order, [&](std::size_t chunk) {
                       const Staged& st = staged[chunk % slots];
                       const std::size_t end = std::min(m, (chunk + 1) * kQueryChunk);
                       for (std::size_t i = chunk * kQueryChunk; i < end; ++i)
                         out.offsets[i + 1] += out.offsets[i];
                       out.indices.insert(out.indices.end(), st.data.get(),
                                          st.data.get() + st.used);
                       if (withDistances)
                         squaredDistances->insert(squaredDistances->end(), st.d2.get(),
                                                  st.d2.get() + st.used);
                     }));
  std::lock_guard<std::mutex> lock(stagingPool_->mutex);
  if (stagingPool_->buffers.empty()) stagingPool_->buffers.swap(staged);
}

std::size_t NeighborGrid::memoryBytes() const {
  return (cellStart_.capacity() + sortedIndex_.capacity() + cellOfPoint_.capacity()) *
             sizeof(std::uint32_t) +
         (sortedX_.capacity() + sortedY_.capacity() + sortedZ_.capacity()) * sizeof(float) +
         reach_.capacity();
}

NeighborLists bruteForceNeighbors(std::span<const Vec3f> queries, std::span<const Vec3f> points,
                                  float radiusMetres, bool excludeSelf) {
  NeighborLists out;
  out.offsets.assign(queries.size() + 1, 0);
  const float r2 = radiusMetres * radiusMetres;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    for (std::size_t j = 0; j < points.size(); ++j) {
      if (excludeSelf && i == j) continue;
      if ((queries[i] - points[j]).squaredNorm() < r2)
        out.indices.push_back(static_cast<std::uint32_t>(j));
    }
    out.offsets[i + 1] = static_cast<std::uint32_t>(out.indices.size());
  }
  return out;
}

}  // namespace il::sph
