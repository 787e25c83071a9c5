// Bilateral farthest point sampling of motion particles and the shrinking-ball lfs.
#include "il/drivers/motion_sampling.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <numbers>
#include <set>

#include "il/core/error.h"
#include "il/core/random.h"
#include "il/drivers/local_feature_size.h"
#include "il/scenes/procedural.h"

namespace il::drivers {
namespace {

/// Brute-force O(n^2) minimum pairwise distance.
double minPairwiseDistance(const std::vector<Vec3f>& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j)
      best = std::min(best, static_cast<double>((p[i] - p[j]).norm()));
  return best;
}

std::vector<Vec3f> positionsOf(const TriangleMesh& mesh, const std::vector<SurfaceSample>& s) {
  std::vector<Vec3f> out;
  for (const SurfaceSample& x : s) out.push_back(x.position(mesh));
  return out;
}

/// A flat block (1 x 0.6 x 0.2 m, top at z = 0.2) with five thin fingers (4 cm square, 25 cm
/// tall) standing on it: one detailed part on a big flat one. The fingers are open boxes
/// without their bottom face, standing on the block's top face: a triangle soup.
TriangleMesh fingersOnBlock() {
  TriangleMesh m = scenes::makeBox(Vec3f(1.0f, 0.6f, 0.2f), Vec3f(0, 0, 0.1f));
  for (int k = 0; k < 5; ++k) {
    TriangleMesh finger = scenes::makeBox(
        Vec3f(0.04f, 0.04f, 0.25f), Vec3f(-0.3f + 0.07f * static_cast<float>(k), 0.f, 0.325f));
    finger.triangles.erase(finger.triangles.begin(), finger.triangles.begin() + 2);  // z = min
    m.append(finger);
  }
  return m;
}

bool onFinger(const Vec3f& p) {
  return p.z() > 0.2f + 1e-4f;
}

TEST(MotionSamplingSettings, BadValuesAreConfigErrorsNamingPathAndValue) {
  MotionSamplingSettings s;
  EXPECT_NO_THROW(s.validate());
  s.particle_count = 0;
  try {
    s.validate("/drivers/0/sampling");
    FAIL() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/drivers/0/sampling/particle_count"), std::string::npos)
        << e.what();
  }
  s = {};
  s.candidate_count = 1999;
  try {
    s.validate();
    FAIL() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/sampling/candidate_count"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("1999"), std::string::npos) << e.what();
  }
  const TriangleMesh box = scenes::makeBox(Vec3f(1, 1, 1));
  EXPECT_THROW(sampleMotionParticles(box, s), ConfigError);
  LocalFeatureSizeOptions lfs;
  lfs.max_iterations = 0;
  EXPECT_THROW(lfs.validate(), ConfigError);
}

TEST(MotionSampling, CandidatesAreUsedVerticesToppedUpWhenTheMeshIsCoarse) {
  // Coarse: 8 box vertices (+ one unused vertex) topped up to 10 per particle.
  TriangleMesh box = scenes::makeBox(Vec3f(1, 1, 1));
  box.vertices.emplace_back(5.f, 5.f, 5.f);  // referenced by no triangle: not on the surface
  MotionSamplingSettings s;
  s.particle_count = 300;
  detail::Candidates c = detail::motionSamplingCandidates(box, s);
  ASSERT_EQ(c.positions.size(), 3000u);
  for (std::size_t i = 0; i < c.positions.size(); ++i) {
    EXPECT_LT((c.samples[i].position(box) - c.positions[i]).norm(), 1e-6f);
    EXPECT_LE(c.positions[i].cwiseAbs().maxCoeff(), 0.5f + 1e-6f);
    EXPECT_NEAR(c.normals[i].norm(), 1.f, 1e-5f);
  }
  for (std::size_t i = 0; i < 8; ++i)
    EXPECT_NEAR(c.positions[i].cwiseAbs().minCoeff(), 0.5f, 1e-6f) << "vertex " << i;
  for (std::size_t i = 8; i < c.positions.size(); ++i)  // random points: creases not smoothed
    EXPECT_LT((c.normals[i] - box.faceNormal(c.samples[i].triangle)).norm(), 1e-6f);

  // Fine enough: the vertices only, with normals within a degree of the sphere's.
  const TriangleMesh sphere = scenes::makeSphere(1.f, 64, 32);
  s.particle_count = 100;
  c = detail::motionSamplingCandidates(sphere, s);
  ASSERT_EQ(c.positions.size(), sphere.vertexCount());
  for (std::size_t i = 0; i < c.positions.size(); ++i)
    EXPECT_GT(c.normals[i].dot(c.positions[i].normalized()), std::cos(std::numbers::pi / 180)) << i;
  // Random points on the sphere's facets get smooth (Phong) normals, not the facet's.
  s.particle_count = 1000;
  c = detail::motionSamplingCandidates(sphere, s);
  ASSERT_EQ(c.positions.size(), 10000u);
  for (std::size_t i = sphere.vertexCount(); i < c.positions.size(); ++i)
    ASSERT_GT(c.normals[i].dot(c.positions[i].normalized()), std::cos(std::numbers::pi / 180)) << i;

  // An explicit count below the vertex count takes a seeded subset of distinct vertices.
  s.candidate_count = 500;
  s.particle_count = 100;
  c = detail::motionSamplingCandidates(sphere, s);
  ASSERT_EQ(c.positions.size(), 500u);
  std::set<std::array<float, 3>> distinct;
  for (const Vec3f& p : c.positions) distinct.insert({p.x(), p.y(), p.z()});
  EXPECT_EQ(distinct.size(), 500u);
}

TEST(MotionSampling, FastPathPicksTheBruteForceSetInTheSameOrder) {
  const TriangleMesh mesh = fingersOnBlock();
  MotionSamplingSettings s;
  s.particle_count = 150;
  s.candidate_count = 3000;
  const detail::Candidates c = detail::motionSamplingCandidates(mesh, s);
  ASSERT_EQ(c.positions.size(), 3000u);
  const std::vector<float> lfs = localFeatureSize(c.positions, c.normals);
  std::vector<float> rhoLfs(lfs.size()), rhoOne(lfs.size(), 1.f);
  for (std::size_t i = 0; i < lfs.size(); ++i) rhoLfs[i] = 1.f / (lfs[i] * lfs[i]);
  for (const auto* rho : {&rhoLfs, &rhoOne}) {
    for (std::uint32_t first : {0u, 1234u}) {
      const auto fast = detail::farthestPointSampling(c.positions, *rho, 150, first);
      const auto brute = detail::farthestPointSamplingBruteForce(c.positions, *rho, 150, first);
      ASSERT_EQ(fast.size(), 150u);
      EXPECT_EQ(fast, brute);
    }
  }
  // A regular grid has many exact ties: both break them towards the lower index.
  std::vector<Vec3f> grid;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j) grid.emplace_back(static_cast<float>(i), static_cast<float>(j), 0);
  const std::vector<float> ones(grid.size(), 1.f);
  EXPECT_EQ(detail::farthestPointSampling(grid, ones, 60, 0),
            detail::farthestPointSamplingBruteForce(grid, ones, 60, 0));
}

TEST(MotionSampling, PlainFpsIsFarBetterSpreadThanRandomSamples) {
  const TriangleMesh mesh = scenes::makeSphere(1.f, 48, 24);
  MotionSamplingSettings s;
  s.particle_count = 400;
  s.bilateral = false;
  const auto fps = positionsOf(mesh, sampleMotionParticles(mesh, s));
  const auto random = positionsOf(mesh, sampleSurface(mesh, 400, 7));
  const double dFps = minPairwiseDistance(fps), dRandom = minPairwiseDistance(random);
  std::cout << "min pairwise distance, 400 on a unit sphere: fps " << dFps << ", random " << dRandom
            << "\n";
  EXPECT_GT(dFps, 5.0 * dRandom);
  // Greedy FPS invariant, checked by brute force: the picks are at least as far apart as the
  // largest distance from any candidate to its nearest pick (the covering radius).
  const detail::Candidates c = detail::motionSamplingCandidates(mesh, s);
  double cover = 0;
  for (const Vec3f& x : c.positions) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const Vec3f& p : fps) nearest = std::min(nearest, static_cast<double>((x - p).norm()));
    cover = std::max(cover, nearest);
  }
  EXPECT_GE(dFps, cover * (1 - 1e-5));
  EXPECT_LT(cover, 2.5 * dFps);
}

TEST(LocalFeatureSize, SphereIsItsRadius) {
  const float radius = 0.7f;
  const TriangleMesh mesh = scenes::makeSphere(radius, 64, 32);
  MotionSamplingSettings s;
  s.particle_count = 400;  // 4000 candidates: the 1986 vertices plus random facet points
  const detail::Candidates c = detail::motionSamplingCandidates(mesh, s);
  const std::vector<float> lfs = localFeatureSize(c.positions, c.normals);
  std::vector<float> sorted = lfs;
  std::sort(sorted.begin(), sorted.end());
  const float median = sorted[sorted.size() / 2];
  const float low = sorted[sorted.size() / 100];  // 1st percentile
  std::cout << "sphere R = " << radius << ": lfs median " << median << ", 1st percentile " << low
            << ", max " << sorted.back() << "\n";
  EXPECT_NEAR(median, radius, 0.01 * radius);
  EXPECT_GT(low, 0.95 * radius);
  EXPECT_LT(sorted.back(), 1.02 * radius);  // the outer ball found nothing, the inner won
}

TEST(LocalFeatureSize, ThinSlabIsHalfItsThickness) {
  const float thickness = 0.05f;
  const TriangleMesh mesh = scenes::makeBox(Vec3f(1.f, 1.f, thickness));
  const std::vector<SurfaceSample> samples = sampleSurface(mesh, 20000, 3);
  std::vector<Vec3f> points, normals;
  for (const auto& x : samples) {
    points.push_back(x.position(mesh));
    normals.push_back(mesh.faceNormal(x.triangle));
  }
  const std::vector<float> lfs = localFeatureSize(points, normals);
  double sum = 0, worst = 0;
  int count = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    // Big faces, away from the rim where the medial axis bends to the edges.
    if (std::abs(normals[i].z()) < 0.5f || points[i].head<2>().cwiseAbs().maxCoeff() > 0.4f)
      continue;
    sum += lfs[i];
    worst = std::max(worst, std::abs(lfs[i] - 0.5 * thickness));
    ++count;
  }
  std::cout << "slab t = " << thickness << ": mean lfs " << sum / count << " over " << count
            << " points, worst deviation " << worst << "\n";
  ASSERT_GT(count, 10000);
  EXPECT_NEAR(sum / count, 0.5 * thickness, 0.05 * thickness);
  EXPECT_LT(worst, 0.25 * thickness);

  // Balls on a 4,000-point subset, the rest from their nearest subset point: still t / 2.
  LocalFeatureSizeOptions o;
  o.max_ball_points = 4000;
  const std::vector<float> sub = localFeatureSize(points, normals, o);
  sum = 0;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (std::abs(normals[i].z()) > 0.5f && points[i].head<2>().cwiseAbs().maxCoeff() <= 0.4f)
      sum += sub[i];
  std::cout << "slab, 4000 ball points: mean lfs " << sum / count << "\n";
  EXPECT_NEAR(sum / count, 0.5 * thickness, 0.1 * thickness);
}

TEST(LocalFeatureSize, OpenSheetGetsTheCapAndNormalSignDoesNotMatter) {
  // A single square: no medial axis on either side, so every ball stays at the cap.
  TriangleMesh sheet;
  sheet.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  sheet.triangles = {{0, 1, 2}, {0, 2, 3}};
  const auto samples = sampleSurface(sheet, 2000, 5);
  std::vector<Vec3f> points, up, flipped;
  Rng rng(9);
  for (const auto& x : samples) {
    points.push_back(x.position(sheet));
    up.emplace_back(0, 0, 1);
    flipped.emplace_back(0, 0, rng.uniform() < 0.5 ? 1.f : -1.f);
  }
  LocalFeatureSizeOptions o;
  o.max_radius = 3.f;
  for (float v : localFeatureSize(points, up, o)) EXPECT_EQ(v, 3.f);

  // A sphere whose triangle normals are flipped at random (an inconsistent soup) gets the same
  // lfs as the consistent one.
  const TriangleMesh sphere = scenes::makeSphere(1.f, 32, 16);
  const auto ss = sampleSurface(sphere, 3000, 11);
  std::vector<Vec3f> sp, sn, snFlipped;
  for (const auto& x : ss) {
    sp.push_back(x.position(sphere));
    sn.push_back(sphere.faceNormal(x.triangle));
    snFlipped.push_back(rng.uniform() < 0.5 ? sn.back() : Vec3f(-sn.back()));
  }
  EXPECT_EQ(localFeatureSize(sp, sn), localFeatureSize(sp, snFlipped));
  EXPECT_THROW(localFeatureSize(sp, up), DataError);
}

TEST(MotionSampling, BilateralPutsClearlyMoreParticlesOnTheDetailedPart) {
  const TriangleMesh mesh = fingersOnBlock();
  double fingerArea = 0;
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3f centre =
        (mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3;
    if (onFinger(centre)) fingerArea += mesh.triangleArea(t);
  }
  const double areaShare = fingerArea / mesh.area();
  {
    // The soup's lfs against the analytic one. A finger side point at offset u from the
    // side's centre line: inner ball a - |u| (a = half width 0.02, it touches the adjacent
    // side); facing sides of neighbouring fingers (gap 0.03) also have an outer ball of 0.015.
    // The middle of the block's bottom: half the block's thickness, 0.1.
    MotionSamplingSettings s;
    s.candidate_count = 60000;  // spacing sqrt(area / n) = 5.8 mm
    const detail::Candidates c = detail::motionSamplingCandidates(mesh, s);
    const std::vector<float> lfs = localFeatureSize(c.positions, c.normals);
    double fingerError = 0;
    std::vector<float> bottom;
    int fingerCount = 0;
    for (std::size_t i = 0; i < lfs.size(); ++i) {
      const Vec3f& p = c.positions[i];
      if (p.z() > 0.25f && p.z() < 0.4f) {
        const int k = static_cast<int>(std::lround((p.x() + 0.3f) / 0.07f));
        const float dx = p.x() - (-0.3f + 0.07f * static_cast<float>(k)), dy = p.y();
        const bool xFace = std::abs(dx) > std::abs(dy);
        const bool facing = xFace && ((dx > 0 && k < 4) || (dx < 0 && k > 0));
        double expected = 0.02 - std::abs(xFace ? dy : dx);
        if (facing) expected = std::min(expected, 0.015);
        fingerError += std::abs(lfs[i] - expected);
        ++fingerCount;
      }
      if (p.z() < 1e-4f && p.head<2>().cwiseAbs().maxCoeff() < 0.2f) bottom.push_back(lfs[i]);
    }
    std::sort(bottom.begin(), bottom.end());
    ASSERT_GT(fingerCount, 500);
    ASSERT_GT(bottom.size(), 500u);
    std::cout << "fingers on block: mean |lfs - analytic| on fingers " << fingerError / fingerCount
              << " (half width 0.02), median on block bottom " << bottom[bottom.size() / 2]
              << " (0.1)\n";
    EXPECT_LT(fingerError / fingerCount, 0.002);
    EXPECT_NEAR(bottom[bottom.size() / 2], 0.1f, 0.01f);
  }
  MotionSamplingSettings s;
  double share[2];
  for (bool bilateral : {false, true}) {
    s.bilateral = bilateral;
    const auto p = positionsOf(mesh, sampleMotionParticles(mesh, s));
    ASSERT_EQ(p.size(), 2000u);
    share[bilateral] = static_cast<double>(std::count_if(p.begin(), p.end(), onFinger)) / 2000.0;
  }
  std::cout << "fingers: " << 100 * areaShare << " % of the area; share of 2000 particles: plain "
            << 100 * share[0] << " %, bilateral " << 100 * share[1] << " %\n";
  EXPECT_NEAR(share[0], areaShare, 0.3 * areaShare);  // plain FPS is about uniform in area
  EXPECT_GT(share[1], 2.0 * share[0]);
}

TEST(MotionSampling, SameAtOneAndTwoThreadsAndDependsOnSeed) {
  const TriangleMesh mesh = fingersOnBlock();
  MotionSamplingSettings s;
  s.particle_count = 1000;
  std::vector<SurfaceSample> r[2];
  for (int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    r[threads - 1] = sampleMotionParticles(mesh, s);
  }
  ASSERT_EQ(r[0].size(), r[1].size());
  EXPECT_EQ(0, std::memcmp(r[0].data(), r[1].data(), r[0].size() * sizeof(SurfaceSample)));
  s.seed = 2;
  const auto other = sampleMotionParticles(mesh, s);
  EXPECT_NE(0, std::memcmp(r[0].data(), other.data(), r[0].size() * sizeof(SurfaceSample)));
}

TEST(MotionSampling, CoarseBoxGivesTwoThousandDistinctWellSpreadParticles) {
  const TriangleMesh box = scenes::makeBox(Vec3f(1.f, 0.8f, 0.6f));
  for (bool bilateral : {true, false}) {
    MotionSamplingSettings s;
    s.bilateral = bilateral;
    const auto samples = sampleMotionParticles(box, s);
    ASSERT_EQ(samples.size(), 2000u);
    for (const auto& x : samples) {
      ASSERT_LT(x.triangle, box.triangleCount());
      EXPECT_NEAR(x.wa + x.wb + x.wc, 1.f, 1e-5f);
    }
    const auto p = positionsOf(box, samples);
    const double dmin = minPairwiseDistance(p);
    // Particles on each face: a box has six, each must get its share of the area (within
    // a factor of two), the bilateral emphasis on edges notwithstanding.
    int perFace[6] = {};
    for (const auto& x : samples) ++perFace[x.triangle / 2];
    std::cout << (bilateral ? "bilateral" : "plain") << " box: min pairwise " << dmin
              << ", per face";
    for (int f = 0; f < 6; ++f) std::cout << " " << perFace[f];
    std::cout << "\n";
    EXPECT_GT(dmin, 0.0);
    for (int f = 0; f < 6; ++f) {
      const double share = box.triangleArea(2 * f) * 2 / box.area();
      EXPECT_GT(perFace[f], 0.5 * share * 2000) << "face " << f;
    }
  }
}

TEST(MotionSampling, TooFewDistinctPointsIsADataError) {
  // Two triangles on the same three positions (a duplicated face of a soup): 3 distinct points.
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}, {3, 5, 4}};
  MotionSamplingSettings s;
  s.particle_count = 4;
  s.candidate_count = 6;
  EXPECT_THROW(sampleMotionParticles(m, s), DataError);
  s.particle_count = 3;
  const auto p = positionsOf(m, sampleMotionParticles(m, s));
  EXPECT_GT(minPairwiseDistance(p), 0.9);
}

}  // namespace
}  // namespace il::drivers
