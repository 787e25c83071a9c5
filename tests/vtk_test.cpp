#include "il/core/vtk.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "il/core/atomic_file.h"
#include "il/core/error.h"

namespace il::vtk {
namespace {

using ::testing::HasSubstr;

std::filesystem::path outputDir() {
  const std::filesystem::path dir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "vtk";
  std::filesystem::create_directories(dir);
  return dir;
}

/// Reads a legacy VTK file back: text lines and big-endian binary blocks, decoded here
/// independently of the writer (byte by byte, most significant first).
class VtkReader {
 public:
  explicit VtkReader(const std::filesystem::path& path) : bytes_(readFile(path)) {}

  std::string line() {
    const std::size_t end = bytes_.find('\n', pos_);
    EXPECT_NE(end, std::string::npos) << "no more lines";
    if (end == std::string::npos) return {};
    std::string text = bytes_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return text;
  }
  std::uint32_t word() {
    EXPECT_LE(pos_ + 4, bytes_.size());
    if (pos_ + 4 > bytes_.size()) return 0;
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes_[pos_ + i]);
    pos_ += 4;
    return v;
  }
  std::vector<float> floats(std::size_t n) {
    std::vector<float> out(n);
    for (float& f : out) f = std::bit_cast<float>(word());
    endOfBlock();
    return out;
  }
  std::vector<std::int32_t> ints(std::size_t n) {
    std::vector<std::int32_t> out(n);
    for (std::int32_t& i : out) i = static_cast<std::int32_t>(word());
    endOfBlock();
    return out;
  }
  bool atEnd() const { return pos_ == bytes_.size(); }

 private:
  void endOfBlock() {
    ASSERT_LT(pos_, bytes_.size());
    EXPECT_EQ(bytes_[pos_], '\n') << "binary block not followed by a newline";
    ++pos_;
  }
  std::string bytes_;
  std::size_t pos_ = 0;
};

void expectHeader(VtkReader& r, const std::string& dataset) {
  EXPECT_EQ(r.line(), "# vtk DataFile Version 3.0");
  EXPECT_FALSE(r.line().empty());  // title
  EXPECT_EQ(r.line(), "BINARY");
  EXPECT_EQ(r.line(), "DATASET " + dataset);
}

TriangleMesh twoTriangles() {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1.5f, -2.25f, 1e-3f}};
  m.triangles = {{0, 1, 2}, {1, 3, 2}};
  return m;
}

TEST(VtkWriter, MeshWithScalarAndVectorPointFields) {
  const auto path = outputDir() / "mesh.vtk";
  const TriangleMesh m = twoTriangles();
  writeMesh(path, m,
            {{"rho", 1, {1.f, 2.f, 3.f, -4.5f}},
             {"velocity", 3, {0, 0, 1, 0, 1, 0, 1, 0, 0, 0.5f, 0.25f, -8.f}}});
  VtkReader r(path);
  expectHeader(r, "POLYDATA");
  EXPECT_EQ(r.line(), "POINTS 4 float");
  const auto xyz = r.floats(12);
  EXPECT_EQ(xyz[9], 1.5f);
  EXPECT_EQ(xyz[10], -2.25f);
  EXPECT_EQ(xyz[11], 1e-3f);
  EXPECT_EQ(r.line(), "POLYGONS 2 8");
  EXPECT_EQ(r.ints(8), (std::vector<std::int32_t>{3, 0, 1, 2, 3, 1, 3, 2}));
  EXPECT_EQ(r.line(), "POINT_DATA 4");
  EXPECT_EQ(r.line(), "FIELD FieldData 2");
  EXPECT_EQ(r.line(), "rho 1 4 float");
  EXPECT_EQ(r.floats(4), (std::vector<float>{1.f, 2.f, 3.f, -4.5f}));
  EXPECT_EQ(r.line(), "velocity 3 4 float");
  EXPECT_EQ(r.floats(12)[11], -8.f);
  EXPECT_TRUE(r.atEnd());
}

TEST(VtkWriter, MeshWithoutFieldsHasNoPointData) {
  const auto path = outputDir() / "bare_mesh.vtk";
  writeMesh(path, twoTriangles());
  VtkReader r(path);
  expectHeader(r, "POLYDATA");
  EXPECT_EQ(r.line(), "POINTS 4 float");
  r.floats(12);
  EXPECT_EQ(r.line(), "POLYGONS 2 8");
  r.ints(8);
  EXPECT_TRUE(r.atEnd());
}

TEST(VtkWriter, PointsAsVertices) {
  const auto path = outputDir() / "points.vtk";
  const std::vector<Vec3f> points = {{1, 2, 3}, {-1, -2, -3}, {0.1f, 0.2f, 0.3f}};
  writePoints(path, points, {{"id", 1, {7, 8, 9}}});
  VtkReader r(path);
  expectHeader(r, "POLYDATA");
  EXPECT_EQ(r.line(), "POINTS 3 float");
  const auto xyz = r.floats(9);
  EXPECT_EQ(xyz[3], -1.f);
  EXPECT_EQ(xyz[8], 0.3f);
  EXPECT_EQ(r.line(), "VERTICES 3 6");
  EXPECT_EQ(r.ints(6), (std::vector<std::int32_t>{1, 0, 1, 1, 1, 2}));
  EXPECT_EQ(r.line(), "POINT_DATA 3");
  EXPECT_EQ(r.line(), "FIELD FieldData 1");
  EXPECT_EQ(r.line(), "id 1 3 float");
  EXPECT_EQ(r.floats(3), (std::vector<float>{7, 8, 9}));
  EXPECT_TRUE(r.atEnd());
}

TEST(VtkWriter, PolylinesWithPointAndLineFields) {
  const auto path = outputDir() / "lines.vtk";
  std::vector<Vec3f> points;
  for (int i = 0; i < 5; ++i) points.emplace_back(static_cast<float>(i), 0.f, 0.f);
  const std::vector<std::uint32_t> offsets = {0, 3, 5};
  writePolylines(path, points, offsets, {{"time", 1, {0, 1, 2, 0, 1}}},
                 {{"speed", 1, {2.5f, 3.5f}}, {"dir", 3, {1, 0, 0, 0, 1, 0}}});
  VtkReader r(path);
  expectHeader(r, "POLYDATA");
  EXPECT_EQ(r.line(), "POINTS 5 float");
  EXPECT_EQ(r.floats(15)[12], 4.f);
  EXPECT_EQ(r.line(), "LINES 2 7");
  EXPECT_EQ(r.ints(7), (std::vector<std::int32_t>{3, 0, 1, 2, 2, 3, 4}));
  EXPECT_EQ(r.line(), "POINT_DATA 5");
  EXPECT_EQ(r.line(), "FIELD FieldData 1");
  EXPECT_EQ(r.line(), "time 1 5 float");
  EXPECT_EQ(r.floats(5)[2], 2.f);
  EXPECT_EQ(r.line(), "CELL_DATA 2");
  EXPECT_EQ(r.line(), "FIELD FieldData 2");
  EXPECT_EQ(r.line(), "speed 1 2 float");
  EXPECT_EQ(r.floats(2), (std::vector<float>{2.5f, 3.5f}));
  EXPECT_EQ(r.line(), "dir 3 2 float");
  EXPECT_EQ(r.floats(6)[4], 1.f);
  EXPECT_TRUE(r.atEnd());
}

TEST(VtkWriter, BoxesAsVoxels) {
  const auto path = outputDir() / "boxes.vtk";
  const std::vector<Aabb> boxes = {Aabb(Vec3f(0, 0, 0), Vec3f(1, 2, 3)),
                                   Aabb(Vec3f(-1, -1, -1), Vec3f(-0.5f, 0, 4))};
  writeBoxes(path, boxes, {{"level", 1, {3, 4}}});
  VtkReader r(path);
  expectHeader(r, "UNSTRUCTURED_GRID");
  EXPECT_EQ(r.line(), "POINTS 16 float");
  const auto xyz = r.floats(48);
  // VTK_VOXEL order: x fastest, then y, then z.
  for (int k = 0; k < 8; ++k) {
    const Vec3f expected((k & 1) ? 1.f : 0.f, (k & 2) ? 2.f : 0.f, (k & 4) ? 3.f : 0.f);
    EXPECT_EQ(Vec3f(xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]), expected) << "corner " << k;
  }
  EXPECT_EQ(Vec3f(xyz[24 + 21], xyz[24 + 22], xyz[24 + 23]), Vec3f(-0.5f, 0, 4));
  EXPECT_EQ(r.line(), "CELLS 2 18");
  const auto cells = r.ints(18);
  EXPECT_EQ(cells[0], 8);
  EXPECT_EQ(cells[9], 8);
  EXPECT_EQ(cells[17], 15);
  EXPECT_EQ(r.line(), "CELL_TYPES 2");
  EXPECT_EQ(r.ints(2), (std::vector<std::int32_t>{11, 11}));
  EXPECT_EQ(r.line(), "CELL_DATA 2");
  EXPECT_EQ(r.line(), "FIELD FieldData 1");
  EXPECT_EQ(r.line(), "level 1 2 float");
  EXPECT_EQ(r.floats(2), (std::vector<float>{3, 4}));
  EXPECT_TRUE(r.atEnd());
}

template <typename F>
void expectDataError(const std::filesystem::path& path, const std::string& fragment, F write) {
  std::filesystem::remove(path);
  try {
    write();
    FAIL() << "no exception";
  } catch (const DataError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
    EXPECT_THAT(e.what(), HasSubstr(fragment));
  }
  EXPECT_FALSE(std::filesystem::exists(path)) << "a rejected write left a file";
}

TEST(VtkWriter, RejectsMismatchedFields) {
  const auto path = outputDir() / "rejected.vtk";
  const TriangleMesh m = twoTriangles();
  const std::vector<Vec3f> points(3, Vec3f::Zero());
  expectDataError(path, "'rho'", [&] { writeMesh(path, m, {{"rho", 1, {1, 2, 3}}}); });
  expectDataError(path, "'v'", [&] { writePoints(path, points, {{"v", 3, {1, 2, 3}}}); });
  expectDataError(path, "components", [&] {
    writePoints(path, points, {{"uv", 2, {1, 2, 3, 4, 5, 6}}});
  });
  expectDataError(path, "blanks", [&] { writePoints(path, points, {{"my field", 1, {1, 2, 3}}}); });
  const std::vector<std::uint32_t> offsets = {0, 2, 3};
  expectDataError(path, "'speed'", [&] {
    writePolylines(path, points, offsets, {}, {{"speed", 1, {1, 2, 3}}});
  });
  const std::vector<std::uint32_t> badOffsets = {0, 2};
  expectDataError(path, "offsets", [&] { writePolylines(path, points, badOffsets); });
  const std::vector<std::uint32_t> decreasing = {0, 2, 1, 3};
  expectDataError(path, "offsets", [&] { writePolylines(path, points, decreasing); });
  const std::vector<Aabb> boxes = {Aabb(Vec3f(0, 0, 0), Vec3f(1, 1, 1))};
  expectDataError(path, "'level'", [&] { writeBoxes(path, boxes, {{"level", 1, {}}}); });
  const std::vector<Aabb> empty = {Aabb()};
  expectDataError(path, "box 0", [&] { writeBoxes(path, empty); });
  TriangleMesh bad = m;
  bad.triangles[1][1] = 4;
  expectDataError(path, "triangle 1", [&] { writeMesh(path, bad); });
}

}  // namespace
}  // namespace il::vtk
