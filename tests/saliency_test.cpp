// Saliency: a flow on one side of a box makes that side salient; the kd-tree evaluation
// equals a scan over all cells and a hand computation; files are deterministic.
#include "il/analysis/saliency.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <string>

#include <tbb/global_control.h>

#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/mesh_io.h"
#include "il/scenes/procedural.h"
#include "il/scenes/runner.h"
#include "il/scenes/scene.h"

namespace il::analysis {
using namespace il::landscape;  // the signatures and sensors analysed here
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

const std::filesystem::path kDir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "saliency";

/// The builtin 0.5 m box (centred at z = 0.25) and a block of the same size sweeping along
/// y past its +x face, 2 cm away: the -x face never sees a particle. Coarse sensors (c = 0.1,
/// depth 5, 4^3 cells), 1 s capture.
std::string sweepSceneJson() {
  return R"({
    "name": "sweep_box_px", "seed": 3,
    "object": { "mesh": "builtin:box" },
    "interaction_space": { "margin": 0.3 },
    "drivers": [ { "type": "rigid", "mesh": "builtin:box", "particle_count": 1000,
      "keyframes": [ { "time_seconds": 0.0, "translate": [0.52, -1.0, 0.0] },
                     { "time_seconds": 1.0, "translate": [0.52, 1.0, 0.0] } ] } ],
    "capture": { "dt_seconds": 0.025, "duration_seconds": 1.0 },
    "landscape": { "sensors": { "sample_distance": 0.1, "max_depth": 5 },
                   "encoder": { "field_resolution": 4 } }
  })";
}

struct Capture {
  scenes::Scene scene;
  scenes::RunResult run;
};

const Capture& sweep() {
  static const Capture c = [] {
    Capture out;
    out.scene = scenes::parseScene(sweepSceneJson(), kDir / "sweep.json");
    scenes::RunOptions options;
    options.keep_fields = true;
    out.run = scenes::runScene(out.scene, options);
    return out;
  }();
  return c;
}

SaliencyMap sweepSaliency(const SaliencySettings& s = {}) {
  const Capture& c = sweep();
  return computeSaliency(c.run.object, *c.run.sensor_field, c.run.fields, c.scene.encoder, s);
}

TEST(Saliency, RunnerKeepsFieldsSensorsAndObject) {
  const Capture& c = sweep();
  ASSERT_TRUE(c.run.sensor_field);
  EXPECT_EQ(c.run.fields.size(), c.run.signature.full().active_sensors);
  EXPECT_EQ(c.run.object.vertexCount(), 8u);
  scenes::RunOptions plain;
  EXPECT_TRUE(scenes::runScene(c.scene, plain).fields.empty());
}

TEST(Saliency, SweptSideIsSalientAndTheOppositeSideIsNot) {
  const SaliencyMap map = sweepSaliency();
  ASSERT_GT(map.mesh.vertexCount(), 500u);  // the 8-vertex box was subdivided
  double sum[2] = {0, 0};
  int count[2] = {0, 0};
  for (std::size_t v = 0; v < map.mesh.vertexCount(); ++v) {
    const float x = map.mesh.vertices[v].x();
    if (std::abs(x - 0.25f) < 1e-5f) {
      sum[0] += map.saliency[v];
      ++count[0];
    } else if (std::abs(x + 0.25f) < 1e-5f) {
      sum[1] += map.saliency[v];
      ++count[1];
    }
  }
  ASSERT_GT(count[0], 50);
  ASSERT_EQ(count[0], count[1]);  // subdivision is symmetric
  const double plusX = sum[0] / count[0], minusX = sum[1] / count[1];
  std::printf("mean saliency +x %.4f, -x %.6f (ratio %.1f); radius %.4f, %zu vertices, %zu cells\n",
              plusX, minusX, minusX > 0 ? plusX / minusX : INFINITY, map.radius,
              map.mesh.vertexCount(), map.active_cells);
  EXPECT_GT(plusX, 0.2);
  EXPECT_GT(plusX, 20.0 * minusX);
  float maxValue = 0.f;
  for (float s : map.saliency) {
    EXPECT_GE(s, 0.f);
    EXPECT_LE(s, 1.f);
    maxValue = std::max(maxValue, s);
  }
  EXPECT_EQ(maxValue, 1.f);  // normalised per object
}

TEST(Saliency, AMapThatIsZeroEverywhereIsAnError) {
  const Capture& c = sweep();
  const auto expectZeroMap = [&](const TriangleMesh& object, std::span<const SensorCellData> fields,
                                 const char* cells) {
    try {
      computeSaliency(object, *c.run.sensor_field, fields, c.scene.encoder, {});
      ADD_FAILURE() << "no error";
    } catch (const RuntimeFailure& e) {
      EXPECT_THAT(e.what(), HasSubstr("does not reach the object's surface"));
      EXPECT_THAT(e.what(), HasSubstr(cells));
    }
  };
  // No cell saw motion.
  expectZeroMap(c.run.object, {}, "(0 such cells)");
  // The motion is real, but the object is 10 m away from it.
  TriangleMesh far = c.run.object;
  for (Vec3f& v : far.vertices) v.x() += 10.f;
  expectZeroMap(far, c.run.fields,
                ("(" + std::to_string(sweepSaliency().active_cells) + " such cells)").c_str());
}

TEST(Saliency, SaturateFractionNormalisesByARank) {
  SaliencySettings s;
  s.saturate_fraction = 0.1;
  const SaliencyMap map = sweepSaliency(s);
  std::vector<float> salient;
  for (float r : map.raw) {
    if (r > 0.f) salient.push_back(r);
  }
  std::sort(salient.begin(), salient.end());
  ASSERT_GT(salient.size(), 100u);
  const std::size_t k = static_cast<std::size_t>(std::floor(0.9 * double(salient.size() - 1)));
  EXPECT_EQ(map.normalizer, salient[k]);
  std::size_t ones = 0;
  for (std::size_t v = 0; v < map.raw.size(); ++v) {
    EXPECT_FLOAT_EQ(map.saliency[v], std::min(1.f, map.raw[v] / map.normalizer));
    ones += map.saliency[v] == 1.f;
  }
  EXPECT_GE(ones, salient.size() - k);  // the top 10 % (and ties with the normaliser)
  EXPECT_LT(ones, salient.size() / 5);
  s.saturate_fraction = 1.0;
  EXPECT_THROW(s.validate(), ConfigError);
}

TEST(Saliency, KdTreeEqualsScanOverAllCells) {
  SaliencySettings s;
  s.target_edge = 0.1;  // a few hundred vertices: the scan stays quick
  const Capture& c = sweep();
  const SaliencyMap fast = sweepSaliency(s);
  const SaliencyMap brute = computeSaliencyBruteForce(c.run.object, *c.run.sensor_field,
                                                      c.run.fields, c.scene.encoder, s);
  ASSERT_EQ(fast.raw.size(), brute.raw.size());
  EXPECT_EQ(fast.raw, brute.raw);
  EXPECT_EQ(fast.saliency, brute.saliency);
  EXPECT_EQ(fast.attributes, brute.attributes);
  int nonzero = 0;
  for (float r : fast.raw) nonzero += r > 0.f;
  EXPECT_GT(nonzero, 20);
}

TEST(Saliency, MatchesHandComputationOnOneSensor) {
  // Two samples split the 2 m root once: the sensor [0, 1]^3 with 4^3 cells 0.25 wide, and
  // three active cells with known attributes.
  InteractionSpace space;
  space.box = Aabb(Vec3f(0, 0, 0), Vec3f(2, 2, 2));
  const SensorField field =
      SensorField::fromSamples({Vec3f(0.5f, 0.5f, 0.5f), Vec3f(1.5f, 1.5f, 1.5f)}, space, 1);
  ASSERT_EQ(field.sensors().size(), 8u);
  const std::int32_t sensor = field.find(Vec3f(0.1f, 0.1f, 0.1f));
  ASSERT_EQ(field.sensors()[sensor].box.min(), Vec3f(0, 0, 0));
  EncoderSettings enc;
  enc.field_resolution = 4;  // cells 0.25 wide
  SensorCellData data;
  data.sensor = sensor;
  // Cell (1,1,1): centre (0.375)^3; cell (2,1,1): centre (0.625, 0.375, 0.375); cell (3,3,3).
  data.cells = {(1 * 4 + 1) * 4 + 1, (1 * 4 + 1) * 4 + 2, (3 * 4 + 3) * 4 + 3};
  data.attributes = {{1.f, 0.f, 0.f, 0.f, 1.f, 1.f},
                     {0.f, 3.f, 0.f, 0.f, 3.f, -1.f},
                     {1.f, 1.f, 1.f, 1.f, 1.f, 1.f}};
  TriangleMesh tri;
  tri.vertices = {Vec3f(0.375f, 0.375f, 0.375f), Vec3f(1.9f, 0.1f, 0.1f), Vec3f(0.1f, 1.9f, 0.1f)};
  tri.triangles = {{0, 1, 2}};
  SaliencySettings s;
  s.radius = 0.3;  // reaches cell (1,1,1) (d = 0) and (2,1,1) (d = 0.25) from vertex 0
  s.target_edge = -1.0;
  const SaliencyMap map = computeSaliency(tri, field, {&data, 1}, enc, s);
  ASSERT_EQ(map.mesh.vertexCount(), 3u);
  // Mapped values: v / (v + 1) for scaled attributes, (o + 1) / 2 for orientation.
  const double w[6] = {1.0, 2.0, 0.5, 1.0, 0.5, 2.0}, wsum = 7.0;
  const double m0[6] = {0.5, 0, 0, 0, 0.5, 1.0}, m1[6] = {0, 0.75, 0, 0, 0.75, 0.0};
  double s0 = 0, s1 = 0;
  for (int a = 0; a < 6; ++a) {
    s0 += w[a] * m0[a] / wsum;
    s1 += w[a] * m1[a] / wsum;
  }
  const double volume = 0.25 * 0.25 * 0.25;
  const double ball = 4.0 / 3.0 * std::numbers::pi * 0.3 * 0.3 * 0.3;
  EXPECT_NEAR(map.raw[0], volume * (s0 + s1) / ball, 1e-6);
  EXPECT_NEAR(map.attributes[0][1], volume * 0.75 / ball, 1e-6);
  EXPECT_EQ(map.raw[1], 0.f);  // no active cell near: 0
  EXPECT_EQ(map.raw[2], 0.f);
  EXPECT_EQ(map.saliency[0], 1.f);

  SensorCellData bad = data;
  bad.sensor = 8;  // one past the last sensor
  EXPECT_THROW(computeSaliency(tri, field, {&bad, 1}, enc, s), DataError);
  bad = data;
  bad.cells[0] = 64;  // one past the last cell of a 4^3 field
  EXPECT_THROW(computeSaliency(tri, field, {&bad, 1}, enc, s), DataError);
}

TEST(Saliency, PlyIsBitIdenticalAtOneAndTwoThreadsAndRoundTrips) {
  std::string bytes[2];
  SaliencyMap map;
  for (int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    map = sweepSaliency();
    const auto path = kDir / ("threads" + std::to_string(threads) + ".ply");
    writeSaliencyPly(path, map);
    bytes[threads - 1] = readFile(path);
  }
  EXPECT_EQ(bytes[0], bytes[1]);
  // The per-vertex value is named for what it is, right after the position.
  const std::string header = bytes[0].substr(0, bytes[0].find("end_header\n"));
  EXPECT_THAT(header, HasSubstr("property float z\nproperty float saliency\nproperty uchar red"));
  EXPECT_THAT(header, Not(HasSubstr("scalar")));
  const TriangleMesh loaded = loadMesh(kDir / "threads1.ply");
  EXPECT_EQ(loaded.vertexCount(), map.mesh.vertexCount());
  EXPECT_EQ(loaded.triangleCount(), map.mesh.triangleCount());
  writeSaliencyVtk(kDir / "saliency.vtk", map);
  EXPECT_GT(std::filesystem::file_size(kDir / "saliency.vtk"), map.mesh.vertexCount() * 8 * 4);
}

TEST(Subdivision, BoxEdgesBelowTargetClosedAndSameArea) {
  const TriangleMesh box = scenes::makeBox(Vec3f(1.f, 0.5f, 0.25f));
  const TriangleMesh fine = subdivideToEdgeLength(box, 0.1f);
  EXPECT_NEAR(fine.area(), box.area(), 1e-4 * box.area());
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (const auto& t : fine.triangles) {
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = t[e], b = t[(e + 1) % 3];
      EXPECT_LE((fine.vertices[a] - fine.vertices[b]).norm(), 0.1f + 1e-6f);
      ++edges[{std::min(a, b), std::max(a, b)}];
    }
    // Winding kept: every face normal still points out of the box.
    const Vec3f centre = (fine.vertices[t[0]] + fine.vertices[t[1]] + fine.vertices[t[2]]) / 3.f;
    EXPECT_GT(fine.faceNormal(&t - fine.triangles.data()).dot(centre), 0.f);
  }
  for (const auto& [edge, n] : edges) EXPECT_EQ(n, 2);  // no T-junctions, still closed
  for (std::size_t v = 0; v < box.vertexCount(); ++v) EXPECT_EQ(fine.vertices[v], box.vertices[v]);
  EXPECT_THROW(subdivideToEdgeLength(box, 0.001f, 10000), DataError);
  EXPECT_THROW(subdivideToEdgeLength(box, 0.f), ConfigError);
}

TEST(Saliency, ViridisEndsAndInvalidSettings) {
  EXPECT_EQ(viridis(0.f), (std::array<std::uint8_t, 3>{68, 1, 84}));
  EXPECT_EQ(viridis(1.f), (std::array<std::uint8_t, 3>{253, 231, 37}));
  EXPECT_EQ(viridis(2.f), viridis(1.f));
  EXPECT_EQ(viridis(NAN), viridis(0.f));
  SaliencySettings s;
  s.radius = -1.0;
  EXPECT_THROW(s.validate(), ConfigError);
  try {
    s.validate("saliency");
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("saliency/radius"), std::string::npos);
  }
  s = {};
  s.weights.w = {0, 0, 0, 0, 0, 0};
  EXPECT_THROW(sweepSaliency(s), ConfigError);
}

}  // namespace
}  // namespace il::analysis
