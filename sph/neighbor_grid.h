#pragma once
/// @file
/// @brief Uniform-grid fixed-radius neighbour search producing CSR neighbour lists.

#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <vector>

#include "il/core/types.h"

namespace il::sph {

/// @brief Neighbour lists in compressed-sparse-row form: the neighbours of query i are
/// indices[offsets[i] .. offsets[i+1]).
struct NeighborLists {
  std::vector<std::uint32_t> offsets{0};
  std::vector<std::uint32_t> indices;

  std::size_t queryCount() const { return offsets.size() - 1; }
  std::size_t pairCount() const { return indices.size(); }
  std::uint32_t count(std::size_t i) const { return offsets[i + 1] - offsets[i]; }
  std::span<const std::uint32_t> of(std::size_t i) const {
    return {indices.data() + offsets[i], indices.data() + offsets[i + 1]};
  }
  std::size_t memoryBytes() const {
    return (offsets.capacity() + indices.capacity()) * sizeof(std::uint32_t);
  }
};

/// @brief Uniform grid over a point set, built by a parallel counting sort over linear
/// cell keys; answers "all points closer than radius" for many queries at once.
///
/// Build: cell index per point, lock-free atomic counts, prefix sum, atomic placement,
/// then each cell's range is sorted by point index so the result does not depend on
/// thread timing. Points are copied in cell order, so a query streams through memory.
/// Cells are half the search radius; a query visits the x-rows (contiguous in memory) of
/// the cells its sphere reaches, each clipped to the sphere's extent in that row, which
/// tests about half the candidates of the classic 3x3x3 block of radius-sized cells.
///
/// The grid spans the points' bounds. If that would need more than max(8 n, 2^21) cells
/// (a few points far apart), the cell size is enlarged until it fits: results stay exact,
/// only more candidates are tested.
///
/// Thread safety: `build` is not re-entrant; const queries may run concurrently.
class NeighborGrid {
 public:
  /// @brief Rebuilds the grid over `points` for queries of radius up to `cellSizeMetres`
  /// (internally cells of half that size, see the class comment).
  /// The grid keeps a copy; `points` may change afterwards.
  /// @param markReach also mark the cells within the build radius of some point (one byte
  /// per cell, O(cells) work): a query from an unmarked cell then returns at once. Worth it
  /// for grids queried by other points that are mostly far away (fluid against boundary
  /// particles); pointless for self queries.
  void build(std::span<const Vec3f> points, float cellSizeMetres, bool markReach = false);

  /// @brief For every query, the indices of grid points p with |q - p|^2 < radius^2.
  /// @param radiusMetres must not exceed the build radius (`cellSizeMetres` of build).
  /// @param excludeSelf when the queries are the grid's own points: leave out j == i.
  /// @param squaredDistances when not null, gets |q_i - p_j|^2 (m^2) per pair, parallel to
  /// out.indices: the same bits as (q - p).squaredNorm(), so that kernel values computed
  /// from them equal those computed from the positions, without reading p_j again.
  /// Row order: by cell (x fastest), then by point index.
  void query(std::span<const Vec3f> queries, float radiusMetres, NeighborLists& out,
             bool excludeSelf, std::vector<float>* squaredDistances = nullptr) const;

  std::size_t pointCount() const { return sortedX_.empty() ? 0 : sortedX_.size() - 3; }
  /// Edge of the grid's cells (half the build radius unless the grid had to coarsen).
  float cellSize() const { return cell_; }
  std::size_t cellCount() const { return cellStart_.empty() ? 0 : cellStart_.size() - 1; }
  std::size_t memoryBytes() const;

 private:
  void markReachableCells();

  Vec3f origin_ = Vec3f::Zero();
  float maxRadius_ = 1.f, cell_ = 1.f, invCell_ = 1.f;
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<std::uint32_t> cellStart_;    // size cells + 1
  std::vector<std::uint32_t> sortedIndex_;  // original index of the k-th point (+3 padding)
  // The points in cell order as coordinate arrays, padded with 3 infinite points (4-wide
  // loads).
  std::vector<float> sortedX_, sortedY_, sortedZ_;
  std::vector<std::uint32_t> cellOfPoint_;  // scratch: cell of each original point
  std::vector<std::uint8_t> reach_;         // per cell: a point within the build radius (markReach)

 public:
  /// Staging rows of one query chunk (kept between queries, see stagingPool_).
  struct Staged {
    std::unique_ptr<std::uint32_t[]> data;
    std::unique_ptr<float[]> d2;  // squared distances, when asked for
    std::size_t capacity = 0, d2Capacity = 0, used = 0;
  };
  struct StagingPool {
    std::mutex mutex;
    std::vector<Staged> buffers;
  };

 private:
  // Staging buffers reused by the next query (fresh large allocations page-fault every
  // step). A query takes them under the lock and gives them back; a concurrent query
  // finds the pool empty and allocates its own.
  std::shared_ptr<StagingPool> stagingPool_ = std::make_shared<StagingPool>();
};

/// @brief Brute-force O(n m) reference with the same comparison as NeighborGrid::query;
/// rows sorted by index. For tests and benchmarks.
NeighborLists bruteForceNeighbors(std::span<const Vec3f> queries, std::span<const Vec3f> points,
                                  float radiusMetres, bool excludeSelf);

}  // namespace il::sph
