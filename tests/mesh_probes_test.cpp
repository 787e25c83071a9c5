// findOpening and measureThinWalls against shapes whose answers are known by construction,
// and against the builtin families' documented properties.
#include "il/core/mesh_probes.h"

#include <gtest/gtest.h>

#include "il/core/error.h"
#include "il/scenes/procedural.h"

namespace il {
namespace {

using scenes::makeBox;

/// An open box (floor and four walls of thickness `wall`) with outer size `size`, its floor
/// on z = 0 and centred on (cx, cy); with `handle`, a block on its +x side.
TriangleMesh tray(const Vec3f& size, float wall, float cx, float cy, bool handle) {
  const float hx = 0.5f * size.x(), hy = 0.5f * size.y(), h = size.z();
  TriangleMesh m = makeBox(Vec3f(size.x(), size.y(), wall), Vec3f(cx, cy, 0.5f * wall));
  m.append(makeBox(Vec3f(wall, size.y(), h), Vec3f(cx - hx + 0.5f * wall, cy, 0.5f * h)));
  m.append(makeBox(Vec3f(wall, size.y(), h), Vec3f(cx + hx - 0.5f * wall, cy, 0.5f * h)));
  m.append(makeBox(Vec3f(size.x(), wall, h), Vec3f(cx, cy - hy + 0.5f * wall, 0.5f * h)));
  m.append(makeBox(Vec3f(size.x(), wall, h), Vec3f(cx, cy + hy - 0.5f * wall, 0.5f * h)));
  if (handle) m.append(makeBox(Vec3f(0.1f, 0.03f, 0.6f * h), Vec3f(cx + hx + 0.05f, cy, 0.5f * h)));
  return m;
}

TriangleMesh flipped(TriangleMesh m) {
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  return m;
}

TEST(FindOpening, CavityCentreNotBoundingBoxCentre) {
  // Cavity centred on (0.1, -0.2); the handle moves the bounding box's centre 0.05 in x.
  const TriangleMesh m = tray(Vec3f(0.3f, 0.2f, 0.15f), 0.02f, 0.1f, -0.2f, true);
  ASSERT_NEAR(m.bounds().center().x(), 0.15f, 1e-6f);
  const auto o = findOpening(m);
  ASSERT_TRUE(o.has_value());
  const double cell = 0.4 / 128;
  EXPECT_NEAR(o->x, 0.1, cell);
  EXPECT_NEAR(o->y, -0.2, cell);
  EXPECT_NEAR(o->area, 0.26 * 0.16, 0.26 * 0.16 * 0.05);  // inner footprint
  EXPECT_NEAR(o->depth, 0.15 - 0.02, cell);
}

TEST(FindOpening, ClosedAndUpsideDownShapesHaveNone) {
  EXPECT_FALSE(findOpening(makeBox(Vec3f(0.3f, 0.2f, 0.1f))).has_value());
  TriangleMesh upsideDown = tray(Vec3f(0.3f, 0.2f, 0.15f), 0.02f, 0, 0, false);
  for (Vec3f& v : upsideDown.vertices) v.z() = 0.15f - v.z();
  EXPECT_FALSE(findOpening(flipped(upsideDown)).has_value());
  // Sheet-thin walls (single quads seen edge-on) still hold water.
  TriangleMesh sheets = makeBox(Vec3f(0.3f, 0.3f, 0.01f), Vec3f(0, 0, 0.005f));
  for (int side = 0; side < 4; ++side) {
    const float s = side % 2 ? 0.15f : -0.15f;
    const bool alongX = side < 2;
    const std::uint32_t base = std::uint32_t(sheets.vertices.size());
    for (float z : {0.f, 0.1f}) {
      for (float u : {-0.15f, 0.15f})
        sheets.vertices.push_back(alongX ? Vec3f(s, u, z) : Vec3f(u, s, z));
    }
    sheets.triangles.push_back({base, base + 1, base + 3});
    sheets.triangles.push_back({base, base + 3, base + 2});
  }
  const auto o = findOpening(sheets);
  ASSERT_TRUE(o.has_value());
  EXPECT_NEAR(o->x, 0.0, 0.01);
  EXPECT_NEAR(o->y, 0.0, 0.01);
}

TEST(FindOpening, BuiltinHoldersHaveOneAndShedderShapesFollowTheirForm) {
  for (const char* spec : {"builtin:cup", "builtin:bowl", "builtin:cup_handle?seed=1",
                           "builtin:cup_handle?seed=2", "builtin:plate"}) {
    const TriangleMesh m = scenes::builtinMesh(spec);
    const auto o = findOpening(m);
    ASSERT_TRUE(o.has_value()) << spec;
    // Revolved about the z axis: the opening is on it, wherever a handle puts the box.
    EXPECT_NEAR(o->x, 0.0, 0.004) << spec;
    EXPECT_NEAR(o->y, 0.0, 0.004) << spec;
  }
  EXPECT_FALSE(findOpening(scenes::builtinMesh("builtin:dome")).has_value());
}

TEST(MeasureThinWalls, SlabThicknessIsMeasured) {
  // A 1 x 1 x 0.01 slab: the two large faces (2 of 2.04 of the area) are 0.01 thick.
  for (const bool inward : {false, true}) {
    TriangleMesh slab = makeBox(Vec3f(1, 1, 0.01f));
    if (inward) slab = flipped(slab);
    const ThinWalls thin = measureThinWalls(slab, 0.02);
    EXPECT_NEAR(thin.checked_area, 2.04, 1e-4);
    EXPECT_NEAR(thin.thin_fraction, 2.0 / 2.04, 0.03);
    EXPECT_NEAR(thin.median_thin_thickness, 0.01, 0.0005);
    EXPECT_EQ(measureThinWalls(slab, 0.009).thin_fraction, 0.0);
  }
}

TEST(MeasureThinWalls, OpenSheetsAreNotChecked) {
  TriangleMesh sheet;
  sheet.vertices = {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(1, 1, 0), Vec3f(0, 1, 0)};
  sheet.triangles = {{0, 1, 2}, {0, 2, 3}};
  const ThinWalls thin = measureThinWalls(sheet, 0.02);
  EXPECT_EQ(thin.checked_area, 0.0);
  EXPECT_EQ(thin.thin_fraction, 0.0);
  EXPECT_THROW(measureThinWalls(sheet, 0.0), DataError);
}

TEST(MeasureThinWalls, BuiltinPouringFamiliesMeetTheirDocumentedMinimum) {
  // docs/objects.md: pouring families' walls are at least 0.02 m thick.
  for (const char* spec : {"builtin:cup", "builtin:bowl?seed=3", "builtin:cup_handle?seed=2",
                           "builtin:plate?seed=1", "builtin:funnel?seed=1"}) {
    const TriangleMesh m = scenes::builtinMesh(spec);
    EXPECT_LT(measureThinWalls(m, 0.019).thin_fraction, 0.01) << spec;
    // Scaled to half size, the same walls are 0.01 thick.
    TriangleMesh half = m;
    for (Vec3f& v : half.vertices) v *= 0.5f;
    const ThinWalls thin = measureThinWalls(half, 0.019);
    EXPECT_GT(thin.thin_fraction, 0.5) << spec;
    EXPECT_NEAR(thin.median_thin_thickness, 0.01, 0.002) << spec;
  }
}

TEST(ConnectedParts, WeldsPositionsAndSplitsSeparateParts) {
  TriangleMesh soup;  // a box whose triangles share no vertex index
  const TriangleMesh box = makeBox(Vec3f(1, 1, 1));
  for (const auto& t : box.triangles) {
    const std::uint32_t b = std::uint32_t(soup.vertices.size());
    for (int k = 0; k < 3; ++k) soup.vertices.push_back(box.vertices[t[k]]);
    soup.triangles.push_back({b, b + 1, b + 2});
  }
  ASSERT_EQ(connectedParts(soup).size(), 1u);
  EXPECT_EQ(connectedParts(soup)[0].vertices.size(), 8u);
  soup.append(makeBox(Vec3f(1, 1, 1), Vec3f(3, 0, 0)));
  EXPECT_EQ(connectedParts(soup).size(), 2u);
}

}  // namespace
}  // namespace il
