#include "il/core/mesh.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "il/core/error.h"

namespace il {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

/// Unit cube [0,1]^3, 12 outward-wound triangles.
TriangleMesh unitCube() {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6},   // z = 0, z = 1
                 {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7},   // y = 0, y = 1
                 {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};  // x = 0, x = 1
  return m;
}

TEST(TriangleMesh, UnitCubeBoundsAndArea) {
  const TriangleMesh cube = unitCube();
  const Aabb box = cube.bounds();
  EXPECT_EQ(box.min(), Vec3f(0, 0, 0));
  EXPECT_EQ(box.max(), Vec3f(1, 1, 1));
  EXPECT_NEAR(cube.area(), 6.0, 1e-9);
  for (std::size_t t = 0; t < cube.triangleCount(); ++t) {
    EXPECT_FLOAT_EQ(cube.triangleArea(t), 0.5f) << "triangle " << t;
  }
  EXPECT_NO_THROW(cube.validate("cube"));
}

TEST(TriangleMesh, FaceNormalsPointOutOfTheCube) {
  const TriangleMesh cube = unitCube();
  const Vec3f centre(0.5f, 0.5f, 0.5f);
  for (std::size_t t = 0; t < cube.triangleCount(); ++t) {
    const Vec3f n = cube.faceNormal(t);
    EXPECT_NEAR(n.norm(), 1.f, 1e-6f);
    const auto& tri = cube.triangles[t];
    const Vec3f c = (cube.vertices[tri[0]] + cube.vertices[tri[1]] + cube.vertices[tri[2]]) / 3.f;
    EXPECT_GT(n.dot(c - centre), 0.4f) << "triangle " << t;  // outward, axis-aligned
  }
}

TEST(TriangleMesh, EmptyBoundsAndDegenerateNormal) {
  TriangleMesh empty;
  EXPECT_TRUE(empty.bounds().isEmpty());
  TriangleMesh line;
  line.vertices = {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(2, 0, 0)};
  line.triangles = {{0, 1, 2}};
  EXPECT_EQ(line.faceNormal(0), Vec3f::Zero());
  EXPECT_EQ(line.triangleArea(0), 0.f);
}

TEST(TriangleMesh, TransformAndAppend) {
  TriangleMesh a = unitCube();
  TriangleMesh b = unitCube();
  b.transform(Affine3f(Eigen::Translation3f(2, 0, 0)) * Eigen::Scaling(2.f));
  EXPECT_EQ(b.bounds().min(), Vec3f(2, 0, 0));
  EXPECT_EQ(b.bounds().max(), Vec3f(4, 2, 2));
  EXPECT_NEAR(b.area(), 24.0, 1e-6);
  a.append(b);
  EXPECT_EQ(a.vertexCount(), 16u);
  EXPECT_EQ(a.triangleCount(), 24u);
  EXPECT_EQ(a.triangles[12][0], b.triangles[0][0] + 8);
  EXPECT_NEAR(a.area(), 30.0, 1e-6);
  EXPECT_NO_THROW(a.validate("appended"));
}

TEST(TriangleMeshValidate, EmptyMesh) {
  TriangleMesh m;
  try {
    m.validate("scene.objects[0].mesh");
    FAIL() << "no exception";
  } catch (const DataError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("scene.objects[0].mesh"), HasSubstr("no triangles")));
  }
}

TEST(TriangleMeshValidate, NanVertex) {
  TriangleMesh m = unitCube();
  m.vertices[3].y() = std::numeric_limits<float>::quiet_NaN();
  try {
    m.validate("bunny.obj");
    FAIL() << "no exception";
  } catch (const DataError& e) {
    EXPECT_THAT(e.what(),
                AllOf(HasSubstr("bunny.obj"), HasSubstr("vertex 3"), HasSubstr("non-finite")));
  }
  m.vertices[3].y() = std::numeric_limits<float>::infinity();
  EXPECT_THROW(m.validate("bunny.obj"), DataError);
}

TEST(TriangleMeshValidate, IndexOutOfRange) {
  TriangleMesh m = unitCube();
  m.triangles[5][2] = 8;
  try {
    m.validate("cube.ply");
    FAIL() << "no exception";
  } catch (const DataError& e) {
    EXPECT_THAT(e.what(),
                AllOf(HasSubstr("cube.ply"), HasSubstr("triangle 5"), HasSubstr("vertex 8 of 8")));
  }
}

TEST(TriangleMeshValidate, AllDegenerate) {
  TriangleMesh m;
  m.vertices = {Vec3f(0, 0, 0), Vec3f(1, 1, 1), Vec3f(2, 2, 2)};
  m.triangles = {{0, 1, 2}, {0, 0, 1}, {2, 2, 2}};
  try {
    m.validate("flat.stl");
    FAIL() << "no exception";
  } catch (const DataError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("flat.stl"), HasSubstr("zero area")));
  }
  // One good triangle among degenerate ones is enough.
  m.vertices.emplace_back(0, 1, 0);
  m.triangles.push_back({0, 1, 3});
  EXPECT_NO_THROW(m.validate("flat.stl"));
}

}  // namespace
}  // namespace il
