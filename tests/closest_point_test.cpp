#include "il/core/closest_point.h"

#include <gtest/gtest.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include "il/core/error.h"
#include "il/core/random.h"
#include "il/core/surface_sampling.h"

namespace il {
namespace {

Vec3f randomPoint(Rng& rng, float lo, float hi) {
  return Vec3f(static_cast<float>(rng.uniform(lo, hi)), static_cast<float>(rng.uniform(lo, hi)),
               static_cast<float>(rng.uniform(lo, hi)));
}

/// Random triangles of random sizes in [0,1]^3, with slivers and a few degenerate ones.
TriangleMesh randomSoup(std::size_t count, std::uint64_t seed) {
  Rng rng(seed);
  TriangleMesh m;
  for (std::size_t t = 0; t < count; ++t) {
    const Vec3f a = randomPoint(rng, 0.f, 1.f);
    const float size = static_cast<float>(rng.uniform(0.01, 0.3));
    Vec3f b = a + size * randomPoint(rng, -1.f, 1.f);
    Vec3f c = a + size * randomPoint(rng, -1.f, 1.f);
    if (t % 17 == 0) c = a + 0.5f * (b - a) + 1e-4f * size * randomPoint(rng, -1.f, 1.f);  // sliver
    if (t % 31 == 0) c = b;  // degenerate: must be ignored
    const auto base = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.insert(m.vertices.end(), {a, b, c});
    m.triangles.push_back({base, base + 1, base + 2});
  }
  return m;
}

/// Icosphere: icosahedron subdivided `levels` times, vertices on the unit sphere.
TriangleMesh unitSphere(int levels) {
  const float p = (1.f + std::sqrt(5.f)) / 2.f;
  TriangleMesh m;
  m.vertices = {{-1, p, 0},  {1, p, 0},  {-1, -p, 0}, {1, -p, 0}, {0, -1, p},  {0, 1, p},
                {0, -1, -p}, {0, 1, -p}, {p, 0, -1},  {p, 0, 1},  {-p, 0, -1}, {-p, 0, 1}};
  for (Vec3f& v : m.vertices) v.normalize();
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoints;
    const auto midpoint = [&](std::uint32_t i, std::uint32_t j) {
      const auto key = std::minmax(i, j);
      const auto it = midpoints.find(key);
      if (it != midpoints.end()) return it->second;
      m.vertices.push_back((m.vertices[i] + m.vertices[j]).normalized());
      const auto index = static_cast<std::uint32_t>(m.vertices.size() - 1);
      midpoints.emplace(key, index);
      return index;
    };
    std::vector<std::array<std::uint32_t, 3>> finer;
    for (const auto& t : m.triangles) {
      const std::uint32_t a = midpoint(t[0], t[1]);
      const std::uint32_t b = midpoint(t[1], t[2]);
      const std::uint32_t c = midpoint(t[2], t[0]);
      finer.push_back({t[0], a, c});
      finer.push_back({t[1], b, a});
      finer.push_back({t[2], c, b});
      finer.push_back({a, b, c});
    }
    m.triangles = std::move(finer);
  }
  return m;
}

/// Independent reference for one triangle: project onto the plane; if the projection is
/// inside (barycentric test) it is the answer, else the best of the three edges.
Vec3d referenceClosest(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const auto segment = [&p](const Vec3d& s, const Vec3d& e) {
    const Vec3d d = e - s;
    const double t =
        d.squaredNorm() > 0 ? std::clamp((p - s).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    return Vec3d(s + t * d);
  };
  const Vec3d n = (b - a).cross(c - a);
  if (n.squaredNorm() > 0) {
    const Vec3d q = p - n * ((p - a).dot(n) / n.squaredNorm());
    const double wa = (b - q).cross(c - q).dot(n);
    const double wb = (c - q).cross(a - q).dot(n);
    const double wc = (a - q).cross(b - q).dot(n);
    if (wa >= 0 && wb >= 0 && wc >= 0) return q;
  }
  Vec3d best = segment(a, b);
  for (const Vec3d& cand : {segment(b, c), segment(c, a)}) {
    if ((cand - p).squaredNorm() < (best - p).squaredNorm()) best = cand;
  }
  return best;
}

TEST(ClosestPointOnTriangle, MatchesProjectionReference) {
  Rng rng(7);
  for (int i = 0; i < 20000; ++i) {
    const Vec3f a = randomPoint(rng, -1, 1);
    const Vec3f b = randomPoint(rng, -1, 1);
    Vec3f c = randomPoint(rng, -1, 1);
    if (i % 4 == 0) c = a + 0.3f * (b - a) + 1e-5f * randomPoint(rng, -1, 1);  // sliver
    const Vec3f p = randomPoint(rng, -2, 2);
    const Vec3f q = closestPointOnTriangle(p, a, b, c);
    const Vec3d r =
        referenceClosest(p.cast<double>(), a.cast<double>(), b.cast<double>(), c.cast<double>());
    ASSERT_NEAR((q.cast<double>() - p.cast<double>()).norm(), (r - p.cast<double>()).norm(), 2e-6)
        << "case " << i;
    ASSERT_LT((q.cast<double>() - r).norm(), 1e-3) << "case " << i;
  }
}

TEST(ClosestPointOnTriangle, RegionsAndDegenerateInput) {
  const Vec3f a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_EQ(closestPointOnTriangle(Vec3f(0.2f, 0.2f, 5), a, b, c), Vec3f(0.2f, 0.2f, 0));
  EXPECT_EQ(closestPointOnTriangle(Vec3f(-1, -1, 0), a, b, c), a);
  EXPECT_EQ(closestPointOnTriangle(Vec3f(3, -1, 1), a, b, c), b);
  EXPECT_EQ(closestPointOnTriangle(Vec3f(0.5f, -2, 0), a, b, c), Vec3f(0.5f, 0, 0));
  EXPECT_TRUE(closestPointOnTriangle(Vec3f(1, 1, 0), a, b, c).isApprox(Vec3f(0.5f, 0.5f, 0)));
  // Degenerate triangles give a finite point on their segment / at their point.
  const Vec3f onSegment = closestPointOnTriangle(Vec3f(0.5f, 1, 0), a, b, Vec3f(0.5f, 0, 0));
  EXPECT_TRUE(onSegment.isApprox(Vec3f(0.5f, 0, 0)));
  EXPECT_EQ(closestPointOnTriangle(Vec3f(1, 2, 3), a, a, a), a);
  EXPECT_TRUE(closestPointOnTriangle(Vec3f(0.25f, 3, 0), a, a, b).isApprox(Vec3f(0.25f, 0, 0)));
}

void expectMatchesBruteForce(const TriangleMesh& mesh, float lo, float hi, std::uint64_t seed) {
  const SurfaceQuery query(mesh);
  Rng rng(seed);
  for (int i = 0; i < 10000; ++i) {
    const Vec3f q = randomPoint(rng, lo, hi);
    const SurfacePoint fast = query.closest(q);
    const SurfacePoint slow = closestPointBruteForce(mesh, q);
    ASSERT_NEAR(fast.distance, slow.distance, 1e-5f * std::max(slow.distance, 1e-3f))
        << "query " << i;
    // SurfaceQuery settles near-ties exactly, so even where two triangles are almost
    // equally close (a sphere seen from inside) it picks the reference's triangle.
    ASSERT_EQ(fast.triangle, slow.triangle) << "query " << i;
    ASSERT_EQ(fast.point, slow.point) << "query " << i;
    ASSERT_EQ(fast.normal, slow.normal) << "query " << i;
    ASSERT_NEAR(fast.distance, (q - fast.point).norm(), 1e-5f);
    ASSERT_GT(mesh.triangleArea(fast.triangle), 0.f) << "a degenerate triangle was returned";
    // The point lies on the reported triangle.
    const auto& t = mesh.triangles[fast.triangle];
    const Vec3f onTri = closestPointOnTriangle(fast.point, mesh.vertices[t[0]], mesh.vertices[t[1]],
                                               mesh.vertices[t[2]]);
    ASSERT_LT((onTri - fast.point).norm(), 1e-5f);
    // Unit normal of that face, towards the query.
    ASSERT_NEAR(fast.normal.norm(), 1.f, 1e-5f);
    ASSERT_NEAR(std::abs(fast.normal.dot(mesh.faceNormal(fast.triangle))), 1.f, 1e-5f);
    ASSERT_GE((q - fast.point).dot(fast.normal), 0.f) << "query " << i;
    ASSERT_GE((q - slow.point).dot(slow.normal), 0.f) << "query " << i;
  }
}

TEST(SurfaceQuery, RandomSoupMatchesBruteForce) {
  const TriangleMesh soup = randomSoup(3000, 11);
  expectMatchesBruteForce(soup, -0.5f, 1.5f, 12);
}

TEST(SurfaceQuery, SphereMatchesBruteForce) {
  const TriangleMesh sphere = unitSphere(3);  // 1280 triangles
  expectMatchesBruteForce(sphere, -1.5f, 1.5f, 13);
}

TEST(SurfaceQuery, MeshFarFromTheOriginMatchesBruteForce) {
  // Coordinates around 1000 leave float ~1e-4 of resolution: the ranking slack must grow
  // with them for the answer to stay the reference's.
  TriangleMesh soup = randomSoup(1500, 51);
  soup.transform(Affine3f(Eigen::Translation3f(1000.f, -500.f, 250.f)));
  const SurfaceQuery query(soup);
  Rng rng(52);
  for (int i = 0; i < 3000; ++i) {
    const Vec3f q = Vec3f(1000.f, -500.f, 250.f) + randomPoint(rng, -0.5f, 1.5f);
    const SurfacePoint fast = query.closest(q);
    const SurfacePoint slow = closestPointBruteForce(soup, q);
    ASSERT_EQ(fast.triangle, slow.triangle) << "query " << i;
    ASSERT_EQ(fast.point, slow.point) << "query " << i;
  }
}

// closestWithin is closest() cut at a radius, and within() lists every triangle the
// brute-force reference finds inside it, with the same points.
TEST(SurfaceQuery, RangeQueriesMatchBruteForce) {
  const TriangleMesh soup = randomSoup(1500, 61);
  const SurfaceQuery query(soup);
  Rng rng(62);
  std::vector<SurfacePoint> hits;
  std::size_t listed = 0, found = 0;
  for (int i = 0; i < 1000; ++i) {
    const Vec3f q = randomPoint(rng, -0.5f, 1.5f);
    const float radius = 0.05f + 0.002f * float(i % 50);
    const SurfacePoint nearest = query.closest(q);
    const auto cut = query.closestWithin(q, radius);
    ASSERT_EQ(cut.has_value(), nearest.distance <= radius) << i;
    if (cut) {
      ++found;
      ASSERT_EQ(cut->triangle, nearest.triangle);
      ASSERT_EQ(cut->point, nearest.point);
    }
    query.within(q, radius, hits);
    std::vector<std::uint32_t> expected;
    for (std::uint32_t t = 0; t < soup.triangleCount(); ++t) {
      if (!(soup.triangleArea(t) > 0.f)) continue;
      const auto& tri = soup.triangles[t];
      const Vec3f p = closestPointOnTriangle(q, soup.vertices[tri[0]], soup.vertices[tri[1]],
                                             soup.vertices[tri[2]]);
      // Away from the radius by more than float rounding: the exact routine decides there.
      const float d = (q - p).norm();
      if (std::abs(d - radius) < 1e-5f) {
        expected.clear();
        break;
      }
      if (d <= radius) expected.push_back(t);
    }
    if (expected.empty()) continue;
    ASSERT_EQ(hits.size(), expected.size()) << i;
    std::vector<std::uint32_t> got;
    for (const SurfacePoint& h : hits) got.push_back(h.triangle);
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got, expected) << i;
    // Each hit is its triangle's exact closest point, the nearest one closest()'s.
    const auto first = std::min_element(
        hits.begin(), hits.end(), [](const SurfacePoint& a, const SurfacePoint& b) {
          return a.distance < b.distance || (a.distance == b.distance && a.triangle < b.triangle);
        });
    ASSERT_EQ(first->triangle, nearest.triangle);
    ASSERT_EQ(first->point, nearest.point);
    listed += hits.size();
  }
  EXPECT_GT(found, 100u);  // the radii reach the surface often enough to mean something
  EXPECT_GT(listed, 1000u);
  EXPECT_FALSE(query.closestWithin(Vec3f(50, 50, 50), 1.f).has_value());
}

TEST(SurfaceQuery, PointsOnTheSurface) {
  const TriangleMesh soup = randomSoup(2000, 21);
  const SurfaceQuery query(soup);
  for (const SurfaceSample& s : sampleSurface(soup, 5000, 22)) {
    const Vec3f p = s.position(soup);
    const SurfacePoint r = query.closest(p);
    ASSERT_LT(r.distance, 1e-6f);
    ASSERT_LT((r.point - p).norm(), 1e-6f);
    // On the surface nothing is flipped: the face normal itself.
    ASSERT_TRUE(r.normal.isApprox(soup.faceNormal(r.triangle), 1e-6f));
  }
}

TEST(SurfaceQuery, DegenerateTrianglesAreIgnored) {
  TriangleMesh m;
  // Degenerate triangles right at the query; the only real triangle is far away.
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 0, 5}, {1, 0, 5}, {0, 1, 5}};
  m.triangles = {{0, 1, 2}, {0, 0, 1}, {3, 4, 5}, {2, 2, 2}};
  const SurfaceQuery query(m);
  EXPECT_EQ(query.triangleCount(), 1u);
  const SurfacePoint r = query.closest(Vec3f(0.5f, 0, 0));
  EXPECT_EQ(r.triangle, 2u);
  EXPECT_NEAR(r.distance, 5.f, 1e-6f);
  EXPECT_TRUE(r.normal.isApprox(Vec3f(0, 0, -1)));  // flipped towards the query below
  EXPECT_EQ(closestPointBruteForce(m, Vec3f(0.5f, 0, 0)).triangle, 2u);

  TriangleMesh flat;
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.triangles = {{0, 1, 2}};
  EXPECT_THROW(SurfaceQuery{flat}, DataError);
  EXPECT_THROW(SurfaceQuery{TriangleMesh{}}, DataError);
}

TEST(SurfaceQuery, UnitSphereAnalytic) {
  const TriangleMesh sphere = unitSphere(4);  // 5120 triangles
  const SurfaceQuery query(sphere);
  // Flat faces sit inside the sphere by at most the sagitta of the largest face.
  float sagitta = 0.f;
  for (std::size_t t = 0; t < sphere.triangleCount(); ++t) {
    const auto& tri = sphere.triangles[t];
    const Vec3f c = (sphere.vertices[tri[0]] + sphere.vertices[tri[1]] + sphere.vertices[tri[2]]);
    sagitta = std::max(sagitta, 1.f - (c / 3.f).norm());
  }
  ASSERT_LT(sagitta, 2e-3f);
  Rng rng(31);
  for (int i = 0; i < 5000; ++i) {
    const Vec3f dir = randomPoint(rng, -1, 1).normalized();
    const float radius = static_cast<float>(rng.uniform(0.3, 3.0));
    const Vec3f q = radius * dir;
    const SurfacePoint r = query.closest(q);
    ASSERT_NEAR(r.distance, std::abs(radius - 1.f), sagitta + 1e-5f) << "radius " << radius;
    ASSERT_NEAR(r.point.norm(), 1.f, sagitta + 1e-5f);
    // Outside the normal points out, inside it points in: always towards the query.
    const float expectedSign = radius > 1.f ? 1.f : -1.f;
    ASSERT_GT(expectedSign * r.normal.dot(dir), 0.98f) << "radius " << radius;
  }
}

TEST(SurfaceQuery, ConcurrentQueriesAgreeWithSerial) {
  const TriangleMesh soup = randomSoup(5000, 41);
  const SurfaceQuery query(soup);
  Rng rng(42);
  std::vector<Vec3f> points(20000);
  for (Vec3f& p : points) p = randomPoint(rng, -0.2f, 1.2f);
  std::vector<SurfacePoint> serial(points.size()), parallel(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) serial[i] = query.closest(points[i]);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 64),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        parallel[i] = query.closest(points[i]);
                      }
                    });
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(serial[i].point, parallel[i].point);
    ASSERT_EQ(serial[i].triangle, parallel[i].triangle);
  }
}

TEST(SurfaceQuery, CopiesTheMeshAndMoves) {
  TriangleMesh m = unitSphere(1);
  SurfaceQuery query(m);
  const SurfacePoint before = query.closest(Vec3f(2, 0, 0));
  m.vertices.assign(m.vertices.size(), Vec3f(9, 9, 9));  // the query must not see this
  SurfaceQuery moved(std::move(query));
  const SurfacePoint after = moved.closest(Vec3f(2, 0, 0));
  EXPECT_EQ(before.point, after.point);
  EXPECT_EQ(before.triangle, after.triangle);
}

}  // namespace
}  // namespace il
