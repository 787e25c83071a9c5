// Correspondence: an object against itself maps to itself; a moved and scaled copy under
// the same (moved, scaled) interaction recovers the same sides; a mirrored interaction
// moves the salient side; files round-trip.
#include "il/analysis/correspondence.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>

#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/mesh_io.h"
#include "il/scenes/runner.h"
#include "il/scenes/scene.h"

namespace il::analysis {
using namespace il::landscape;  // the signatures and sensors analysed here
namespace {

const std::filesystem::path kDir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "correspondence";

/// The builtin 0.5 m box and a block of the same size sweeping along y past its +x face
/// (side = +1) or its -x face (side = -1), the whole scene scaled by `k` and moved by `t`.
std::string sceneJson(double side, double k, const Vec3f& t) {
  char buf[2048];
  std::snprintf(buf, sizeof buf, R"({
    "name": "sweep_box", "seed": 5,
    "object": { "mesh": "builtin:box",
                "transform": { "scale": %g, "translate": [%g, %g, %g] } },
    "interaction_space": { "margin": %g },
    "drivers": [ { "type": "rigid", "mesh": "builtin:box", "transform": { "scale": %g },
      "particle_count": 1000,
      "keyframes": [ { "time_seconds": 0.0, "translate": [%g, %g, %g] },
                     { "time_seconds": 1.0, "translate": [%g, %g, %g] } ] } ],
    "capture": { "dt_seconds": 0.025, "duration_seconds": 1.0 },
    "landscape": { "sensors": { "sample_distance": %g, "max_depth": 5 },
                   "encoder": { "field_resolution": 4 } }
  })",
                k, t.x(), t.y(), t.z(), 0.3 * k, k, side * 0.52 * k + t.x(), -1.0 * k + t.y(),
                t.z(), side * 0.52 * k + t.x(), 1.0 * k + t.y(), t.z(), 0.1 * k);
  return buf;
}

SaliencyMap saliencyOf(double side, double k, const Vec3f& t) {
  const scenes::Scene scene = scenes::parseScene(sceneJson(side, k, t), kDir / "scene.json");
  scenes::RunOptions options;
  options.keep_fields = true;
  const scenes::RunResult r = scenes::runScene(scene, options);
  return computeSaliency(r.object, *r.sensor_field, r.fields, scene.encoder);
}

const SaliencyMap& plusX() {
  static const SaliencyMap m = saliencyOf(1.0, 1.0, Vec3f::Zero());
  return m;
}

/// Face of an axis-aligned box a vertex lies on, 0..5 = -x, +x, -y, +y, -z, +z, from its
/// position in the mesh's bounding box; `margin` > 0 returns -1 for vertices within that
/// fraction of another face (edges and corners are ambiguous).
int faceOf(const TriangleMesh& mesh, std::size_t v, float margin) {
  const Aabb box = mesh.bounds();
  const Vec3f q = (mesh.vertices[v] - box.min()).cwiseQuotient(box.sizes());
  float d[6];
  for (int a = 0; a < 3; ++a) {
    d[2 * a] = q[a];
    d[2 * a + 1] = 1.f - q[a];
  }
  int best = 0;
  for (int f = 1; f < 6; ++f) best = d[f] < d[best] ? f : best;
  for (int f = 0; f < 6; ++f) {
    if (f != best && d[f] < margin) return -1;
  }
  return best;
}

TEST(Correspondence, ObjectAgainstItselfIsTheIdentity) {
  const SaliencyMap& a = plusX();
  const Correspondence c = correspond(a, a);
  std::size_t same = 0;
  for (std::size_t v = 0; v < c.match_a.size(); ++v) same += c.match_a[v] == std::int32_t(v);
  const double fraction = double(same) / double(c.match_a.size());
  std::printf("identity %.4f of %zu vertices, %zu regions\n", fraction, c.match_a.size(),
              c.regions.size());
  EXPECT_GT(fraction, 0.9);
  EXPECT_EQ(c.region_a, c.region_b);
  ASSERT_GE(c.regions.size(), 2u);  // the salient side and the rest at least
  for (const RegionPair& p : c.regions) {
    EXPECT_EQ(p.score, 1.0);
    EXPECT_EQ(p.consistency, 1.0);
    EXPECT_EQ(p.a_vertices, p.b_vertices);
  }
}

TEST(Correspondence, MovedAndScaledCopyRecoversTheSameSides) {
  const SaliencyMap& a = plusX();
  const SaliencyMap b = saliencyOf(1.0, 1.5, Vec3f(2.f, -1.f, 0.5f));
  const Correspondence c = correspond(a, b);
  std::size_t interior = 0, sameSide = 0, salient = 0, salientSameSide = 0;
  for (std::size_t v = 0; v < a.mesh.vertexCount(); ++v) {
    const int f = faceOf(a.mesh, v, 0.1f);
    if (f < 0) continue;
    ++interior;
    const bool same = faceOf(b.mesh, c.match_a[v], 0.f) == f;
    sameSide += same;
    if (a.saliency[v] > 0.3f) {
      ++salient;
      salientSameSide += same;
    }
  }
  std::printf("same side: %zu of %zu face vertices, %zu of %zu salient ones\n", sameSide, interior,
              salientSameSide, salient);
  ASSERT_GT(salient, 100u);
  EXPECT_GT(double(sameSide) / interior, 0.9);
  EXPECT_GT(double(salientSameSide) / salient, 0.9);
}

TEST(Correspondence, MirroredInteractionMatchesTheSalientSides) {
  // B is swept past its -x face: A's salient +x face should find B's -x face, although it
  // lies across the object, because the descriptor difference outweighs the spatial term.
  const SaliencyMap& a = plusX();
  const SaliencyMap b = saliencyOf(-1.0, 1.0, Vec3f::Zero());
  const Correspondence c = correspond(a, b);
  std::size_t salient = 0, toMinusX = 0;
  for (std::size_t v = 0; v < a.mesh.vertexCount(); ++v) {
    if (faceOf(a.mesh, v, 0.1f) != 1 || a.saliency[v] < 0.3f) continue;
    ++salient;
    toMinusX += faceOf(b.mesh, c.match_a[v], 0.f) == 0;
  }
  std::printf("mirrored: %zu of %zu salient +x vertices matched onto -x\n", toMinusX, salient);
  ASSERT_GT(salient, 100u);
  EXPECT_GT(double(toMinusX) / salient, 0.8);  // 0.94 at the time of writing
  // With only the spatial term the match stays on the same side: the descriptor is what moves it.
  CorrespondenceSettings spatialOnly;
  spatialOnly.weights.w = {1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9};
  spatialOnly.spatial_weight = 1.0;
  const Correspondence s = correspond(a, b, spatialOnly);
  std::size_t staysPlusX = 0;
  for (std::size_t v = 0; v < a.mesh.vertexCount(); ++v) {
    if (faceOf(a.mesh, v, 0.1f) != 1 || a.saliency[v] < 0.3f) continue;
    staysPlusX += faceOf(b.mesh, s.match_a[v], 0.f) == 1;
  }
  EXPECT_EQ(staysPlusX, salient);
}

TEST(Correspondence, WritesRegionPlysAndCsv) {
  const SaliencyMap& a = plusX();
  const Correspondence c = correspond(a, a);
  writeRegionPly(kDir / "a_regions.ply", a.mesh, c.region_a);
  writeRegionCsv(kDir / "regions.csv", c);
  EXPECT_EQ(loadMesh(kDir / "a_regions.ply").vertexCount(), a.mesh.vertexCount());
  std::istringstream csv(readFile(kDir / "regions.csv"));
  std::string line;
  std::size_t lines = 0;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("region,score,consistency,", 0), 0u);
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, c.regions.size());
  EXPECT_THROW(writeRegionPly(kDir / "bad.ply", a.mesh, {1, 2}), DataError);
  EXPECT_NE(regionColor(0), regionColor(9));  // second cycle is lighter
  EXPECT_EQ(regionColor(-1), (std::array<std::uint8_t, 3>{90, 90, 90}));
}

TEST(Correspondence, RejectsBadSettingsAndEmptyMaps) {
  CorrespondenceSettings s;
  s.grid_resolution = 0;
  EXPECT_THROW(s.validate(), ConfigError);
  s = {};
  s.spatial_weight = -1.0;
  EXPECT_THROW(s.validate(), ConfigError);
  EXPECT_THROW(correspond(SaliencyMap{}, plusX()), DataError);
}

}  // namespace
}  // namespace il::analysis
