#include "il/landscape/sensor_field.h"

#include <gtest/gtest.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "il/core/error.h"
#include "il/core/random.h"
#include "il/scenes/procedural.h"

#ifndef IL_TEST_OUTPUT_DIR
#define IL_TEST_OUTPUT_DIR "."
#endif

namespace il::landscape {
namespace {

/// UV sphere; 48 rings of 96 segments by default, enough that its area is within 1 % of
/// 4 pi r^2.
TriangleMesh makeSphere(float radius, int rings = 48, int segments = 96) {
  return scenes::makeSphere(radius, segments, rings);
}

using scenes::makeChair;

/// Random points in U grown by `grow` (relative) on every side.
std::vector<Vec3f> randomPoints(const Aabb& box, std::size_t count, std::uint64_t seed,
                                float grow) {
  Rng rng(seed);
  const Vec3f lo = box.min() - grow * box.sizes();
  const Vec3f hi = box.max() + grow * box.sizes();
  std::vector<Vec3f> points(count);
  for (Vec3f& p : points) {
    for (int a = 0; a < 3; ++a) p[a] = float(rng.uniform(lo[a], hi[a]));
  }
  return points;
}

/// Sphere of radius 0.75 in a 6-unit domain at c = 0.1, max depth 8: the paper's setting.
class SphereField : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SensorSettings settings;
    settings.sample_distance = 0.1f;
    settings.max_depth = 8;
    // The domain is deliberately off-centre and non-cubic so that cell borders are not
    // exact binary fractions.
    space_ = InteractionSpace{Aabb(Vec3f(-3.1f, -2.9f, -3.03f), Vec3f(2.9f, 3.3f, 2.97f))};
    field_ = new SensorField(SensorField::build(makeSphere(0.75f), space_, settings, 11));
  }
  static void TearDownTestSuite() {
    delete field_;
    field_ = nullptr;
  }
  static InteractionSpace space_;
  static SensorField* field_;
};
InteractionSpace SphereField::space_;
SensorField* SphereField::field_ = nullptr;

TEST_F(SphereField, SensorCountLikePaper) {
  const SensorField& f = *field_;
  std::printf("sphere r=0.75, c=0.1, depth 8: %zu surface samples, %zu sensors\n",
              f.surfaceSamples().size(), f.sensors().size());
  // The paper reports ~1.6k-3.3k sensors for ~0.3k-1.1k samples.
  EXPECT_GT(f.surfaceSamples().size(), 300u);
  EXPECT_LT(f.surfaceSamples().size(), 1100u);
  EXPECT_GT(f.sensors().size(), 1000u);
  EXPECT_LT(f.sensors().size(), 8000u);
  EXPECT_EQ(f.droppedSamples(), 0u);
}

TEST_F(SphereField, LeavesHoldAtMostOneSampleExceptAtMaxDepth) {
  const SensorField& f = *field_;
  std::size_t total = 0;
  for (const Sensor& s : f.sensors()) {
    EXPECT_TRUE(s.samples <= 1 || s.level == f.maxDepth());
    EXPECT_EQ(s.cells, 1 << (f.maxDepth() - s.level));
    total += std::size_t(s.samples);
  }
  EXPECT_EQ(total, f.surfaceSamples().size());

  // Each sample lies in the sensor that counted it, and every split was needed: the
  // parent cell of each non-root leaf, grown by 5 % of a finest cell (the octree's reach
  // across split planes), held more than one sample.
  const int n = 1 << f.maxDepth();
  const Aabb& u = space_.box;
  std::vector<int> counted(f.sensors().size(), 0);
  std::vector<Eigen::Vector3d> sampleAt;  // in finest-cell units
  for (const Vec3f& p : f.surfaceSamples()) {
    const std::int32_t s = f.find(p);
    ASSERT_GE(s, 0);
    ++counted[std::size_t(s)];
    Eigen::Vector3d at;
    for (int a = 0; a < 3; ++a)
      at[a] = (double(p[a]) - double(u.min()[a])) *
              double(float(double(n) / (double(u.max()[a]) - double(u.min()[a]))));
    sampleAt.push_back(at);
  }
  for (std::size_t s = 0; s < f.sensors().size(); ++s) {
    const Sensor& sensor = f.sensors()[s];
    EXPECT_EQ(counted[s], sensor.samples);
    if (sensor.level == 0) continue;
    const std::int32_t parentCells = sensor.cells * 2;
    const Vec3i parentOrigin =
        sensor.origin.unaryExpr([&](int v) { return v & ~(parentCells - 1); });
    int reaching = 0;
    for (const Eigen::Vector3d& at : sampleAt) {
      bool in = true;
      for (int a = 0; a < 3; ++a)
        in = in && at[a] >= parentOrigin[a] - 0.05 && at[a] < parentOrigin[a] + parentCells + 0.05;
      reaching += in;
    }
    EXPECT_GT(reaching, 1) << "sensor " << s << " at level " << sensor.level;
  }
}

TEST_F(SphereField, SensorsTileSpaceExactly) {
  const SensorField& f = *field_;
  const int n = 1 << f.maxDepth();
  // Integer tiling: every finest cell belongs to exactly one sensor.
  std::vector<std::uint8_t> cover(std::size_t(n) * n * n, 0);
  double volume = 0.0;
  for (const Sensor& s : f.sensors()) {
    volume += double(s.box.volume());
    for (int z = s.origin.z(); z < s.origin.z() + s.cells; ++z) {
      for (int y = s.origin.y(); y < s.origin.y() + s.cells; ++y) {
        for (int x = s.origin.x(); x < s.origin.x() + s.cells; ++x) {
          ++cover[(std::size_t(z) * n + y) * n + x];
        }
      }
    }
  }
  std::size_t bad = 0;
  for (std::uint8_t c : cover) bad += c != 1;
  EXPECT_EQ(bad, 0u);
  EXPECT_NEAR(volume, double(space_.box.volume()), 1e-5 * double(space_.box.volume()));

  // World tiling: outer faces are exactly U's, and boxes meet without gap or overlap
  // (checked pointwise: every point of U lies in exactly one half-open box).
  for (const Sensor& s : f.sensors()) {
    for (int a = 0; a < 3; ++a) {
      if (s.origin[a] == 0) {
        EXPECT_EQ(s.box.min()[a], space_.box.min()[a]);
      }
      if (s.origin[a] + s.cells == n) {
        EXPECT_EQ(s.box.max()[a], space_.box.max()[a]);
      }
    }
  }
  for (const Vec3f& p : randomPoints(space_.box, 20000, 5, 0.f)) {
    int containing = 0;
    for (const Sensor& s : f.sensors()) {
      containing +=
          (p.array() >= s.box.min().array()).all() && (p.array() < s.box.max().array()).all();
    }
    ASSERT_EQ(containing, 1);
  }
}

TEST_F(SphereField, FindMatchesBruteForce) {
  const SensorField& f = *field_;
  std::vector<Vec3f> points = randomPoints(space_.box, 100000, 42, 0.02f);
  // Adversarial points: sensor corners and the float just below them.
  for (std::size_t s = 0; s < f.sensors().size(); s += 7) {
    const Vec3f lo = f.sensors()[s].box.min();
    points.push_back(lo);
    points.push_back(lo.unaryExpr([](float v) { return std::nextafter(v, -INFINITY); }));
    points.push_back(f.sensors()[s].box.max());
  }
  std::size_t mismatches = 0, inside = 0;
  for (const Vec3f& p : points) {
    const std::int32_t s = f.find(p);
    mismatches += s != f.findBruteForce(p);
    inside += s >= 0;
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_GT(inside, 85000u);  // U is 1/1.04^3 = 89% of the sampled box
  EXPECT_LT(inside, points.size());

  std::vector<std::int32_t> all(points.size());
  f.findAll(points, all);
  for (std::size_t i = 0; i < points.size(); ++i) ASSERT_EQ(all[i], f.find(points[i])) << i;
  std::vector<std::int32_t> wrongSize(3);
  EXPECT_THROW(f.findAll(points, wrongSize), DataError);
}

TEST_F(SphereField, PointsOutsideSpaceGiveMinusOne) {
  const SensorField& f = *field_;
  const Aabb& u = space_.box;
  EXPECT_EQ(f.find(u.max()), -1);  // half-open
  EXPECT_EQ(f.find(u.min() - Vec3f(1e-4f, 0.f, 0.f)), -1);
  EXPECT_EQ(f.find(Vec3f(100.f, 0.f, 0.f)), -1);
  EXPECT_EQ(f.find(Vec3f(0.f, -100.f, 0.f)), -1);
  EXPECT_EQ(f.find(Vec3f(NAN, 0.f, 0.f)), -1);
  EXPECT_EQ(f.findBruteForce(Vec3f(NAN, 0.f, 0.f)), -1);
  EXPECT_GE(f.find(u.min()), 0);
  EXPECT_GE(f.find(u.max().unaryExpr([](float v) { return std::nextafter(v, -INFINITY); })), 0);
}

TEST_F(SphereField, SensorsNearSurfaceAreSmaller) {
  const SensorField& f = *field_;
  double nearSum = 0, farSum = 0;
  int nearCount = 0, farCount = 0;
  for (const Sensor& s : f.sensors()) {
    const float d = std::abs(s.center().norm() - 0.75f);
    if (d < 0.05f) nearSum += s.size(), ++nearCount;
    if (d > 1.5f) farSum += s.size(), ++farCount;
  }
  ASSERT_GT(nearCount, 0);
  ASSERT_GT(farCount, 0);
  EXPECT_LT(nearSum / nearCount * 8, farSum / farCount);
  // Even the largest sensor holding a surface sample is smaller than a typical far one.
  float largestWithSample = 0.f;
  for (const Sensor& s : f.sensors()) {
    if (s.samples > 0) largestWithSample = std::max(largestWithSample, s.size());
  }
  EXPECT_LT(largestWithSample, farSum / farCount);
  EXPECT_NEAR(f.sensors()[0].size(), std::cbrt(f.sensors()[0].box.volume()), 1e-6f);
}

TEST_F(SphereField, CoarseCellsAreTiles) {
  const SensorField& f = *field_;
  const SensorIndexStats stats = f.indexStats();
  // Cells of >= 8 finest cells per edge are aligned with VDB leaf nodes and must be tiles:
  // only the finer cells occupy voxels.
  std::uint64_t fineVoxels = 0, coarseSensors = 0;
  for (const Sensor& s : f.sensors()) {
    if (s.cells < 8)
      fineVoxels += std::uint64_t(s.cells) * s.cells * s.cells;
    else
      ++coarseSensors;
  }
  EXPECT_GT(coarseSensors, 0u);
  EXPECT_EQ(stats.active_voxels, fineVoxels);
  EXPECT_GE(stats.active_tiles, coarseSensors);
  std::printf("index: %llu voxels, %llu tiles, %llu leaves, %.1f KiB\n",
              (unsigned long long)stats.active_voxels, (unsigned long long)stats.active_tiles,
              (unsigned long long)stats.leaf_nodes, double(stats.memory_bytes) / 1024.0);
}

TEST_F(SphereField, WriteVdbRoundTrip) {
  const SensorField& f = *field_;
  const std::filesystem::path path =
      std::filesystem::path(IL_TEST_OUTPUT_DIR) / "sensor_field_test" / "sphere_sensors.vdb";
  f.writeVdb(path);

  openvdb::initialize();
  openvdb::io::File file(path.string());
  file.open();
  auto grid = openvdb::gridPtrCast<openvdb::Int32Grid>(file.readGrid("sensor_index"));
  file.close();
  ASSERT_TRUE(grid);
  EXPECT_EQ(grid->background(), -1);
  EXPECT_EQ(grid->metaValue<std::int32_t>("max_depth"), f.maxDepth());
  EXPECT_EQ(grid->metaValue<std::int64_t>("sensor_count"), std::int64_t(f.sensors().size()));
  EXPECT_EQ(grid->tree().activeTileCount(), f.indexStats().active_tiles);

  // World placement: the file's own transform must put each point in the voxel whose
  // value is the sensor we find; skip points within 1e-3 cells of a border.
  const Vec3f h = f.finestCellSize();
  auto acc = grid->getConstAccessor();
  int checked = 0;
  for (const Vec3f& p : randomPoints(space_.box, 5000, 8, 0.f)) {
    const Vec3f cell = (p - space_.box.min()).cwiseQuotient(h);
    const Vec3f frac = cell - cell.array().floor().matrix();
    if ((frac.array() < 1e-3f).any() || (frac.array() > 1.f - 1e-3f).any()) continue;
    const openvdb::Coord ijk =
        grid->transform().worldToIndexCellCentered(openvdb::Vec3d(p.x(), p.y(), p.z()));
    ASSERT_EQ(acc.getValue(ijk), f.find(p));
    ++checked;
  }
  EXPECT_GT(checked, 4900);
  // Voxel (0,0,0) is centred half a cell inside U's min corner.
  const openvdb::Vec3d c0 = grid->transform().indexToWorld(openvdb::Coord(0, 0, 0));
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(c0[a], space_.box.min()[a] + 0.5 * h[a], 1e-5);
}

TEST(SensorField, ChairSensorCount) {
  SensorSettings settings;
  TriangleMesh chair = makeChair();  // 0.9 m tall; scaled to the paper's ~1.45 units
  chair.transform(Affine3f(Eigen::Scaling(1.6f)));
  const Vec3f centre = chair.bounds().center();
  const InteractionSpace space{Aabb(centre - Vec3f::Constant(3.f), centre + Vec3f::Constant(3.f))};
  const SensorField f = SensorField::build(chair, space, settings, 3);
  std::printf("chair ~1.45 units, c=0.1, depth 8: %zu surface samples, %zu sensors\n",
              f.surfaceSamples().size(), f.sensors().size());
  EXPECT_GT(f.sensors().size(), 500u);
  EXPECT_LT(f.sensors().size(), 5000u);
}

TEST(SensorField, DeterministicForSeed) {
  SensorSettings settings;
  settings.sample_distance = 0.2f;
  const TriangleMesh sphere = makeSphere(0.75f, 16, 32);
  const InteractionSpace space = InteractionSpace::around(sphere.bounds(), 1.f);
  const SensorField a = SensorField::build(sphere, space, settings, 9);
  const SensorField b = SensorField::build(sphere, space, settings, 9);
  ASSERT_EQ(a.sensors().size(), b.sensors().size());
  for (std::size_t s = 0; s < a.sensors().size(); ++s) {
    EXPECT_EQ(a.sensors()[s].origin, b.sensors()[s].origin);
    EXPECT_EQ(a.sensors()[s].cells, b.sensors()[s].cells);
  }
}

TEST(SensorField, FromSamplesDropsOutsideAndSplitsOnlyWhenNeeded) {
  const InteractionSpace space{Aabb(Vec3f::Zero(), Vec3f(2.f, 1.f, 4.f))};
  // Empty: the root alone is a sensor covering U.
  const SensorField empty = SensorField::fromSamples({}, space, 5);
  ASSERT_EQ(empty.sensors().size(), 1u);
  EXPECT_EQ(empty.sensors()[0].level, 0);
  EXPECT_EQ(empty.find(Vec3f(1.f, 0.5f, 2.f)), 0);
  EXPECT_EQ(empty.indexStats().active_voxels, 0u);

  // Two samples in opposite octants split the root once: eight sensors, z-y-x order.
  const SensorField two = SensorField::fromSamples(
      {Vec3f(0.1f, 0.1f, 0.1f), Vec3f(1.9f, 0.9f, 3.9f), Vec3f(5.f, 0.f, 0.f), Vec3f(NAN, 0, 0)},
      space, 5);
  EXPECT_EQ(two.droppedSamples(), 2u);
  ASSERT_EQ(two.sensors().size(), 8u);
  EXPECT_EQ(two.sensors()[0].samples, 1);
  EXPECT_EQ(two.sensors()[7].samples, 1);
  EXPECT_EQ(two.sensors()[1].origin, Vec3i(16, 0, 0));
  EXPECT_EQ(two.sensors()[2].origin, Vec3i(0, 16, 0));
  EXPECT_EQ(two.sensors()[4].origin, Vec3i(0, 0, 16));
  EXPECT_EQ(two.sensors()[1].extent(), Vec3f(1.f, 0.5f, 2.f));

  // Coincident samples cannot be separated: they share one leaf at max depth. At the
  // centre of U they lie on all three root split planes, so all eight children count both
  // and split; each child's sub-cell next to the centre splits again, down to max depth 3:
  // 8 x 7 leaves at level 2 and 8 x 8 at level 3.
  const SensorField same =
      SensorField::fromSamples({Vec3f(1.f, 0.5f, 2.f), Vec3f(1.f, 0.5f, 2.f)}, space, 3);
  const std::int32_t s = same.find(Vec3f(1.f, 0.5f, 2.f));
  EXPECT_EQ(same.sensors()[std::size_t(s)].level, 3);
  EXPECT_EQ(same.sensors()[std::size_t(s)].samples, 2);
  EXPECT_EQ(same.sensors().size(), 8u * 7u + 8u * 8u);
}

TEST(SensorField, SurfaceOnASplitPlaneRefinesBothSides) {
  // A flat square exactly on the root's middle plane z = 1 (as flat faces at round
  // coordinates are): the sensors just above and just below it are the same size. With
  // the samples counted only on the side they round to, one side stayed at the root's
  // first split (level 1) right next to the surface.
  const InteractionSpace space{Aabb(Vec3f::Zero(), Vec3f(2.f, 2.f, 2.f))};
  std::vector<Vec3f> samples;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) samples.push_back(Vec3f(0.5f + 0.1f * i, 0.5f + 0.1f * j, 1.f));
  const SensorField f = SensorField::fromSamples(samples, space, 6);
  for (const Vec3f& p : {Vec3f(0.73f, 0.81f, 1.f), Vec3f(1.02f, 0.6f, 1.f)}) {
    const Sensor& below = f.sensors()[std::size_t(f.find(p - Vec3f(0, 0, 0.01f)))];
    const Sensor& above = f.sensors()[std::size_t(f.find(p + Vec3f(0, 0, 0.01f)))];
    EXPECT_GE(below.level, 4);
    EXPECT_EQ(below.level, above.level) << "at " << p.transpose();
  }
}

TEST(SensorField, SettingsValidationNamesField) {
  auto messageOf = [](const SensorSettings& s) -> std::string {
    try {
      s.validate();
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  SensorSettings s;
  EXPECT_EQ(messageOf(s), "");
  s.sample_distance = -1.f;
  EXPECT_NE(messageOf(s).find("/landscape/sensors/sample_distance"), std::string::npos);
  s.sample_distance = INFINITY;
  EXPECT_NE(messageOf(s).find("/landscape/sensors/sample_distance"), std::string::npos);
  s = SensorSettings{};
  s.max_depth = 0;
  EXPECT_NE(messageOf(s).find("/landscape/sensors/max_depth"), std::string::npos);
  s.max_depth = 13;
  EXPECT_NE(messageOf(s).find("13"), std::string::npos);
  s = SensorSettings{};
  s.darts_per_sample = 0.f;
  EXPECT_NE(messageOf(s).find("/landscape/sensors/darts_per_sample"), std::string::npos);

  const TriangleMesh sphere = makeSphere(0.75f, 8, 16);
  const InteractionSpace space = InteractionSpace::around(sphere.bounds(), 1.f);
  EXPECT_THROW(SensorField::build(sphere, space, s, 1), ConfigError);
  EXPECT_THROW(SensorField::build(sphere, InteractionSpace{}, SensorSettings{}, 1), ConfigError);
  EXPECT_THROW(SensorField::fromSamples({}, space, 13), ConfigError);
  EXPECT_THROW(SensorField::build(TriangleMesh{}, space, SensorSettings{}, 1), DataError);
}

}  // namespace
}  // namespace il::landscape
