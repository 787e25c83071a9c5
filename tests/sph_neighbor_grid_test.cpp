#include <gtest/gtest.h>

#include <algorithm>

#include "il/core/random.h"
#include "il/sph/neighbor_grid.h"

namespace il::sph {
namespace {

std::vector<Vec3f> randomPoints(std::size_t n, const Vec3f& extent, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Vec3f> p(n);
  for (auto& x : p)
    x = Vec3f(float(rng.uniform()), float(rng.uniform()), float(rng.uniform()))
            .cwiseProduct(extent);
  return p;
}

void expectSameSets(const NeighborLists& a, const NeighborLists& b) {
  ASSERT_EQ(a.queryCount(), b.queryCount());
  ASSERT_EQ(a.pairCount(), b.pairCount());
  for (std::size_t i = 0; i < a.queryCount(); ++i) {
    std::vector<std::uint32_t> x(a.of(i).begin(), a.of(i).end()), y(b.of(i).begin(), b.of(i).end());
    std::sort(x.begin(), x.end());
    std::sort(y.begin(), y.end());
    ASSERT_EQ(x, y) << "query " << i;
  }
}

TEST(NeighborGrid, SelfQueryMatchesBruteForce) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const auto pts = randomPoints(3000, Vec3f(1.f, 0.6f, 0.4f), seed);
    NeighborGrid grid;
    grid.build(pts, 0.07f);
    NeighborLists nl;
    grid.query(pts, 0.07f, nl, true);
    EXPECT_GT(nl.pairCount(), 3000u * 5);
    expectSameSets(nl, bruteForceNeighbors(pts, pts, 0.07f, true));
  }
}

TEST(NeighborGrid, CrossQueryIncludingOutsidePointsMatchesBruteForce) {
  const auto pts = randomPoints(2000, Vec3f(1, 1, 1), 11);
  auto queries = randomPoints(1500, Vec3f(1.6f, 1.6f, 1.6f), 12);
  for (auto& q : queries) q -= Vec3f::Constant(0.3f);  // some outside the grid bounds
  queries.push_back(Vec3f(1e9f, -1e9f, 0.f));          // far away: no overflow
  NeighborGrid grid;
  grid.build(pts, 0.1f);
  NeighborLists nl;
  grid.query(queries, 0.08f, nl, false);  // radius below the cell size is allowed
  expectSameSets(nl, bruteForceNeighbors(queries, pts, 0.08f, false));
  EXPECT_EQ(nl.count(queries.size() - 1), 0u);
}

TEST(NeighborGrid, SparseFarApartPointsStillExact) {
  // Two clusters 1 km apart would need 10^12 cells of 0.1 m: the grid coarsens instead.
  auto pts = randomPoints(500, Vec3f(0.5f, 0.5f, 0.5f), 5);
  auto far = randomPoints(500, Vec3f(0.5f, 0.5f, 0.5f), 6);
  for (auto& p : far) pts.push_back(p + Vec3f(1000.f, 1000.f, 1000.f));
  NeighborGrid grid;
  grid.build(pts, 0.1f);
  EXPECT_LE(double(grid.cellCount()), double(1 << 21));
  NeighborLists nl;
  grid.query(pts, 0.1f, nl, true);
  expectSameSets(nl, bruteForceNeighbors(pts, pts, 0.1f, true));
}

TEST(NeighborGrid, DeterministicOrderAndRadiusCheck) {
  const auto pts = randomPoints(4000, Vec3f(1, 1, 1), 9);
  NeighborGrid g1, g2;
  g1.build(pts, 0.06f);
  g2.build(pts, 0.06f);
  NeighborLists a, b;
  g1.query(pts, 0.06f, a, true);
  g2.query(pts, 0.06f, b, true);
  EXPECT_EQ(a.offsets, b.offsets);
  EXPECT_EQ(a.indices, b.indices);
  EXPECT_ANY_THROW(g1.query(pts, 0.1f, a, true));
}

// markReach skips queries from cells with no point within the radius; the pairs must be
// exactly those of the plain grid, also for queries just outside the reach, outside the
// grid and on a coarsened grid. Squared distances must be the brute-force ones bit for bit.
TEST(NeighborGrid, ReachMaskAndSquaredDistancesAreExact) {
  // Points on two thin walls (as boundary samples), queries filling the space between.
  auto pts = randomPoints(3000, Vec3f(1.f, 1.f, 0.02f), 21);
  for (const Vec3f& p : randomPoints(1500, Vec3f(0.02f, 1.f, 1.f), 22)) pts.push_back(p);
  auto queries = randomPoints(4000, Vec3f(1.4f, 1.4f, 1.4f), 23);
  for (auto& q : queries) q -= Vec3f::Constant(0.2f);
  for (const float radius : {0.05f, 0.11f}) {
    NeighborGrid plain, masked;
    plain.build(pts, radius);
    masked.build(pts, radius, /*markReach=*/true);
    NeighborLists a, b;
    std::vector<float> d2;
    plain.query(queries, radius, a, false);
    masked.query(queries, radius, b, false, &d2);
    EXPECT_EQ(a.offsets, b.offsets);
    EXPECT_EQ(a.indices, b.indices);
    std::size_t empty = 0;
    for (std::size_t i = 0; i < queries.size(); ++i) {
      empty += b.count(i) == 0;
      for (std::uint32_t k = b.offsets[i]; k < b.offsets[i + 1]; ++k)
        ASSERT_EQ(d2[k], (queries[i] - pts[b.indices[k]]).squaredNorm());
    }
    EXPECT_GT(empty, queries.size() / 4) << "the mask would have nothing to skip";
    expectSameSets(b, bruteForceNeighbors(queries, pts, radius, false));
  }
  // Coarsened grid (clusters far apart): the mask's reach follows the larger cells.
  auto sparse = randomPoints(300, Vec3f(0.3f, 0.3f, 0.3f), 24);
  for (const Vec3f& p : randomPoints(300, Vec3f(0.3f, 0.3f, 0.3f), 25))
    sparse.push_back(p + Vec3f(500.f, 0.f, 0.f));
  auto near = randomPoints(600, Vec3f(0.6f, 0.6f, 0.6f), 26);
  for (auto& q : near) q -= Vec3f::Constant(0.15f);
  NeighborGrid coarse;
  coarse.build(sparse, 0.1f, /*markReach=*/true);
  NeighborLists c;
  coarse.query(near, 0.1f, c, false);
  expectSameSets(c, bruteForceNeighbors(near, sparse, 0.1f, false));
}

TEST(NeighborGrid, EmptyInputs) {
  NeighborGrid grid;
  grid.build({}, 0.1f);
  NeighborLists nl;
  const std::vector<Vec3f> q{Vec3f::Zero()};
  grid.query(q, 0.1f, nl, false);
  EXPECT_EQ(nl.queryCount(), 1u);
  EXPECT_EQ(nl.pairCount(), 0u);
}

}  // namespace
}  // namespace il::sph
