#include "il/core/mesh_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "il/core/atomic_file.h"
#include "il/core/error.h"

namespace il {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::filesystem::path outputDir() {
  const std::filesystem::path dir = std::filesystem::path(IL_TEST_OUTPUT_DIR) / "mesh_io";
  std::filesystem::create_directories(dir);
  return dir;
}

std::filesystem::path writeFile(const std::string& name, const std::string& bytes) {
  const auto path = outputDir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  EXPECT_TRUE(out.good()) << path;
  return path;
}

// A non-manifold soup. Faces 0-2 share edge (0,1) (a "complex edge" for a half-edge mesh),
// faces 3 and 4 share edge (0,1) with opposite winding, face 5 repeats vertex 0 (zero area).
// A half-edge mesh cannot hold it as is; loadMesh must keep every face and the vertex list.
const std::vector<Vec3f> kSoupVertices = {Vec3f(0, 0, 0),    Vec3f(1, 0, 0),
                                          Vec3f(0.5f, 1, 0), Vec3f(0.5f, -1, 0),
                                          Vec3f(0.5f, 0, 1), Vec3f(0.5f, 0, -1)};
const std::vector<std::array<std::uint32_t, 3>> kSoupFaces = {{0, 1, 2}, {0, 1, 3}, {0, 1, 4},
                                                              {1, 0, 5}, {0, 1, 5}, {0, 0, 2}};

void expectSoup(const TriangleMesh& mesh) {
  ASSERT_EQ(mesh.triangleCount(), kSoupFaces.size());
  ASSERT_EQ(mesh.vertexCount(), kSoupVertices.size());
  for (std::size_t i = 0; i < kSoupVertices.size(); ++i) {
    EXPECT_EQ(mesh.vertices[i], kSoupVertices[i]) << "vertex " << i;
  }
  for (std::size_t t = 0; t < kSoupFaces.size(); ++t) {
    EXPECT_EQ(mesh.triangles[t], kSoupFaces[t]) << "triangle " << t;
  }
}

std::string soupObj() {
  std::string s = "# soup\n";
  for (const Vec3f& v : kSoupVertices) {
    s += "v " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z()) +
         "\n";
  }
  for (const auto& f : kSoupFaces) {
    s += "f " + std::to_string(f[0] + 1) + " " + std::to_string(f[1] + 1) + " " +
         std::to_string(f[2] + 1) + "\n";
  }
  return s;
}

std::string asciiPlyHeader(std::size_t vertices, std::size_t faces) {
  return "ply\nformat ascii 1.0\nelement vertex " + std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
         std::to_string(faces) + "\nproperty list uchar int vertex_indices\nend_header\n";
}

std::string soupPlyAscii() {
  std::string s = asciiPlyHeader(kSoupVertices.size(), kSoupFaces.size());
  for (const Vec3f& v : kSoupVertices) {
    s += std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z()) + "\n";
  }
  for (const auto& f : kSoupFaces) {
    s += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) +
         "\n";
  }
  return s;
}

template <typename T>
void append(std::string& out, T value, bool bigEndian) {
  std::array<char, sizeof(T)> b;
  std::memcpy(b.data(), &value, sizeof(T));
  if ((std::endian::native == std::endian::big) != bigEndian) std::reverse(b.begin(), b.end());
  out.append(b.data(), b.size());
}

std::string binaryPly(const std::vector<Vec3f>& vertices,
                      const std::vector<std::vector<std::int32_t>>& faces, bool bigEndian) {
  std::string s =
      std::string("ply\nformat ") + (bigEndian ? "binary_big_endian" : "binary_little_endian") +
      " 1.0\nelement vertex " + std::to_string(vertices.size()) +
      "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
      std::to_string(faces.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Vec3f& v : vertices) {
    for (int a = 0; a < 3; ++a) append(s, v[a], bigEndian);
  }
  for (const auto& f : faces) {
    append(s, static_cast<std::uint8_t>(f.size()), bigEndian);
    for (const std::int32_t i : f) append(s, i, bigEndian);
  }
  return s;
}

std::vector<std::vector<std::int32_t>> soupFaceLists() {
  std::vector<std::vector<std::int32_t>> faces;
  for (const auto& f : kSoupFaces) {
    faces.push_back({static_cast<std::int32_t>(f[0]), static_cast<std::int32_t>(f[1]),
                     static_cast<std::int32_t>(f[2])});
  }
  return faces;
}

std::string soupOff() {
  std::string s = "OFF\n" + std::to_string(kSoupVertices.size()) + " " +
                  std::to_string(kSoupFaces.size()) + " 0\n";
  for (const Vec3f& v : kSoupVertices) {
    s += std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z()) + "\n";
  }
  for (const auto& f : kSoupFaces) {
    s += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) +
         "\n";
  }
  return s;
}

std::string soupStlAscii() {
  std::string s = "solid soup\n";
  for (const auto& f : kSoupFaces) {
    s += "  facet normal 0 0 0\n    outer loop\n";
    for (const std::uint32_t i : f) {
      const Vec3f& v = kSoupVertices[i];
      s += "      vertex " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " +
           std::to_string(v.z()) + "\n";
    }
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid soup\n";
}

std::string soupStlBinary() {
  // The header starts with "solid", as some exporters write it, to make sure the file is
  // still recognised as binary by its size.
  std::string s = "solid but actually binary";
  s.resize(80, ' ');
  append(s, static_cast<std::uint32_t>(kSoupFaces.size()), false);
  for (const auto& f : kSoupFaces) {
    for (int a = 0; a < 3; ++a) append(s, 0.f, false);  // normal
    for (const std::uint32_t i : f) {
      for (int a = 0; a < 3; ++a) append(s, kSoupVertices[i][a], false);
    }
    append(s, std::uint16_t{0}, false);
  }
  return s;
}

TEST(LoadMesh, ObjSoupKeepsEveryFace) {
  expectSoup(loadMesh(writeFile("soup.obj", soupObj())));
}

TEST(LoadMesh, PlyAsciiSoupKeepsEveryFace) {
  expectSoup(loadMesh(writeFile("soup_ascii.ply", soupPlyAscii())));
}

TEST(LoadMesh, PlyBinarySoupKeepsEveryFace) {
  expectSoup(loadMesh(writeFile("soup_le.ply", binaryPly(kSoupVertices, soupFaceLists(), false))));
  expectSoup(loadMesh(writeFile("soup_be.ply", binaryPly(kSoupVertices, soupFaceLists(), true))));
}

TEST(LoadMesh, OffSoupKeepsEveryFace) {
  expectSoup(loadMesh(writeFile("soup.off", soupOff())));
}

std::string soupOffBinary() {
  // Geomview binary OFF: big-endian int32 counts, float32 vertices, then per face its size,
  // the indices and a colour count.
  std::string s = "OFF BINARY\n";
  append(s, static_cast<std::int32_t>(kSoupVertices.size()), true);
  append(s, static_cast<std::int32_t>(kSoupFaces.size()), true);
  append(s, std::int32_t{0}, true);
  for (const Vec3f& v : kSoupVertices) {
    for (int a = 0; a < 3; ++a) append(s, v[a], true);
  }
  for (const auto& f : kSoupFaces) {
    append(s, std::int32_t{3}, true);
    for (const std::uint32_t i : f) append(s, static_cast<std::int32_t>(i), true);
    append(s, std::int32_t{0}, true);
  }
  return s;
}

TEST(LoadMesh, OffBinarySoupKeepsEveryFace) {
  expectSoup(loadMesh(writeFile("soup_binary.off", soupOffBinary())));
}

TEST(LoadMesh, OffHeaderVariants) {
  std::string body = soupOff().substr(4);  // counts line onwards
  // ModelNet writes the first count glued to the keyword; the keyword itself is optional.
  expectSoup(loadMesh(writeFile("glued.off", "OFF" + body)));
  expectSoup(loadMesh(writeFile("no_keyword.off", body)));
  // Comments, blank lines, counts on the keyword line, and per-vertex colours.
  std::string coff = "# made by hand\nCOFF 6 6 0\n\n";
  for (const Vec3f& v : kSoupVertices) {
    coff += std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z()) +
            " 255 0 0 255\n";
  }
  for (const auto& f : kSoupFaces) {
    coff += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) +
            "  # face\n";
  }
  expectSoup(loadMesh(writeFile("coloured.off", coff)));
}

TEST(LoadMesh, PlyWithExtraPropertiesAndElements) {
  // Double coordinates, extra vertex and face properties, an unrelated element in between,
  // uint8/uint32 list types, CRLF line ends: only x, y, z and vertex_index matter.
  std::string ply =
      "ply\r\nformat ascii 1.0\r\ncomment extra\r\nelement vertex 6\r\nproperty double x\r\n"
      "property double y\r\nproperty double z\r\nproperty list uchar float uv\r\n"
      "property uchar red\r\nelement material 1\r\nproperty float shine\r\n"
      "element face 6\r\nproperty int flags\r\nproperty list uint8 uint32 vertex_index\r\n"
      "end_header\r\n";
  for (const Vec3f& v : kSoupVertices) {
    ply += std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z()) +
           " 2 0.5 0.25 7\r\n";
  }
  ply += "0.75\r\n";
  for (const auto& f : kSoupFaces) {
    ply += "9 3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) +
           "\r\n";
  }
  expectSoup(loadMesh(writeFile("extra_properties.ply", ply)));
}

TEST(LoadMesh, StlSoupKeepsEveryFace) {
  // STL stores corners, not shared vertices; bit-identical corners are welded in first-use
  // order, which for this soup happens to be the order of kSoupVertices.
  expectSoup(loadMesh(writeFile("soup_ascii.stl", soupStlAscii())));
  expectSoup(loadMesh(writeFile("soup_binary.stl", soupStlBinary())));
}

TEST(LoadMesh, ExtensionIsCaseInsensitive) {
  expectSoup(loadMesh(writeFile("SOUP_UPPER.PLY", soupPlyAscii())));
  expectSoup(loadMesh(writeFile("soup_mixed.Obj", soupObj())));
}

void expectFans(const TriangleMesh& m) {
  // One quad (0 1 2 3) and one pentagon (0 1 4 5 6): fans from the first corner.
  ASSERT_EQ(m.triangleCount(), 5u);
  const std::vector<std::array<std::uint32_t, 3>> expected = {
      {0, 1, 2}, {0, 2, 3}, {0, 1, 4}, {0, 4, 5}, {0, 5, 6}};
  for (std::size_t t = 0; t < expected.size(); ++t) {
    EXPECT_EQ(m.triangles[t], expected[t]) << "triangle " << t;
  }
}

const char* kPolygonVertices = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n1 0 1\n0.5 0 2\n0 0 1\n";

TEST(LoadMesh, PolygonsAreFanTriangulated) {
  std::string obj;
  std::string verts = kPolygonVertices;
  for (std::size_t pos = 0, next; pos < verts.size(); pos = next + 1) {
    next = verts.find('\n', pos);
    obj += "v " + verts.substr(pos, next - pos) + "\n";
  }
  obj += "f 1 2 3 4\nf 1 2 5 6 7\n";
  expectFans(loadMesh(writeFile("polygons.obj", obj)));

  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 7\nproperty float x\nproperty float y\n"
      "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n";
  ply += kPolygonVertices;
  ply += "4 0 1 2 3\n5 0 1 4 5 6\n";
  expectFans(loadMesh(writeFile("polygons.ply", ply)));

  std::string off = "OFF\n7 2 0\n";
  off += kPolygonVertices;
  off += "4 0 1 2 3\n5 0 1 4 5 6\n";
  expectFans(loadMesh(writeFile("polygons.off", off)));

  const std::string stl =
      "solid quad\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\n"
      "vertex 0 1 0\nendloop\nendfacet\nendsolid quad\n";
  EXPECT_EQ(loadMesh(writeFile("quad.stl", stl)).triangleCount(), 2u);
}

TEST(LoadMesh, ObjWithTextureNormalAndRelativeIndices) {
  const std::string obj =
      "mtllib missing.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n"
      "usemtl nothing\ng part\nf 1/1/1 2/2/1 3/3/1\nf -3//1 -1//1 -2//1\n";
  const TriangleMesh m = loadMesh(writeFile("attributes.obj", obj));
  ASSERT_EQ(m.triangleCount(), 2u);
  EXPECT_EQ(m.triangles[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(m.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 1}));
}

template <typename Error>
void expectError(const std::filesystem::path& path, const std::string& fragment) {
  try {
    loadMesh(path);
    FAIL() << "no exception for " << path;
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr(path.string()), HasSubstr(fragment)));
  } catch (const std::exception& e) {
    FAIL() << "wrong exception type for " << path << ": " << e.what();
  }
}

TEST(LoadMeshErrors, MissingFile) {
  expectError<IoError>(outputDir() / "no_such_mesh.obj", "no such file");
}

TEST(LoadMeshErrors, UnknownExtension) {
  const auto path = writeFile("mesh.xyz", soupObj());
  expectError<IoError>(path, ".xyz");
  expectError<IoError>(path, ".obj, .ply, .off, .stl");
  expectError<IoError>(writeFile("no_extension", soupObj()), "supported");
}

TEST(LoadMeshErrors, EmptyFile) {
  for (const char* name : {"empty.obj", "empty.ply", "empty.off", "empty.stl"}) {
    expectError<DataError>(writeFile(name, ""), "no triangles");
  }
  // Well-formed files without faces are DataError as well.
  expectError<DataError>(writeFile("points_only.obj", "v 0 0 0\nv 1 0 0\n"), "no triangles");
  expectError<DataError>(writeFile("no_faces.ply", asciiPlyHeader(1, 0) + "0 0 0\n"),
                         "no triangles");
  expectError<DataError>(writeFile("no_facets.stl", "solid a\nendsolid a\n"), "no triangles");
}

TEST(LoadMeshErrors, NanVertex) {
  expectError<DataError>(writeFile("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"),
                         "vertex 1 has a non-finite coordinate");
  expectError<DataError>(writeFile("inf.obj", "v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n"),
                         "non-finite");
  expectError<DataError>(
      writeFile("nan_ascii.ply", asciiPlyHeader(3, 1) + "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n"),
      "vertex 1 has a non-finite coordinate");
  expectError<DataError>(writeFile("nan.off", "OFF\n3 1 0\n0 0 0\n0 nan 0\n0 1 0\n3 0 1 2\n"),
                         "vertex 1 has a non-finite coordinate");
  std::vector<Vec3f> vertices = kSoupVertices;
  vertices[2].z() = std::numeric_limits<float>::quiet_NaN();
  expectError<DataError>(writeFile("nan.ply", binaryPly(vertices, soupFaceLists(), false)),
                         "vertex 2 has a non-finite coordinate");
  expectError<DataError>(
      writeFile("nan.stl",
                "solid n\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                "vertex 0 nan 0\nendloop\nendfacet\nendsolid n\n"),
      "non-finite");
}

TEST(LoadMeshErrors, BadIndex) {
  expectError<DataError>(writeFile("bad_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"),
                         "refers to vertex 3 of 3");
  expectError<DataError>(writeFile("bad_relative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n"),
                         "triangle 0");
  // tinyobjloader reads an index with atoi: 4294967295 wrapped to -1, the last vertex.
  expectError<DataError>(
      writeFile("wrapping_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4294967295\n"),
      "wrapping_index.obj:4: face index 4294967295 is out of range");
  expectError<DataError>(writeFile("zero_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"),
                         "face index 0 is out of range");
  expectError<IoError>(writeFile("word_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x/1\n"),
                       "cannot parse face index 'x/1'");
  expectError<DataError>(
      writeFile("bad_index.ply", binaryPly(kSoupVertices, {{0, 1, 2}, {0, 1, 9}}, false)),
      "triangle 1 refers to vertex 9");
}

TEST(LoadMeshErrors, MalformedFiles) {
  expectError<IoError>(writeFile("garbage.ply", "this is not a ply file\n"), "not a PLY file");
  expectError<IoError>(writeFile("garbage.stl", "this is not an stl file\n"), "not an STL");
  expectError<IoError>(writeFile("bad_number.obj", "v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n"),
                       "cannot parse vertex coordinate 'zero'");
  expectError<IoError>(
      writeFile("unterminated.stl", "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"),
      "outer loop");
  expectError<DataError>(writeFile("two_corners.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n"),
                         "face 0 has 2 vertices");
}

TEST(LoadMeshErrors, TruncatedOrOverlongFilesFail) {
  // A reader that does not check its input would invent faces here (OpenMesh 9's ASCII
  // readers do): the file must fail, naming itself, never load with made-up triangles.
  const std::string ascii = soupPlyAscii();
  expectError<IoError>(writeFile("truncated_ascii.ply", ascii.substr(0, ascii.size() - 8)),
                       "ends early");
  const std::string binary = binaryPly(kSoupVertices, soupFaceLists(), false);
  expectError<IoError>(writeFile("truncated_binary.ply", binary.substr(0, binary.size() - 5)),
                       "ends early");
  expectError<IoError>(writeFile("overlong.ply", ascii + "3 0 1 2\n"), "after the last");
  const std::string off = soupOff();
  expectError<IoError>(writeFile("truncated.off", off.substr(0, off.size() - 8)),
                       "ends early in face 5");
  expectError<IoError>(writeFile("overlong.off", off + "3 0 1 2\n"), "after the last");
  const std::string offBinary = soupOffBinary();
  expectError<IoError>(writeFile("truncated_binary.off", offBinary.substr(0, offBinary.size() - 6)),
                       "ends early");
  const std::string stl = soupStlBinary();
  // One byte short, although the header starts with "solid" like ASCII STL.
  expectError<IoError>(writeFile("truncated_binary.stl", stl.substr(0, stl.size() - 1)),
                       "needs 384 bytes, the file has 383");
  expectError<IoError>(
      writeFile("bad_token.ply", asciiPlyHeader(3, 1) + "0 0 0\n1 0 0\n0 1 0\n3 0 x 2\n"),
      "cannot parse 'x' in face 0");
}

// Found by tests/fuzz (ply_fuzz, off_fuzz; corpus files ply/crash_huge_element_count.ply,
// off/crash_nan_face_size.off): a count no integer can hold was converted to one anyway
// (undefined behaviour), and a NaN face size passed every check and read past the tokens.
TEST(LoadMeshErrors, CountsBeyondTheFileOrNanAreErrors) {
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const std::string header = asciiPlyHeader(3, 1);
  std::string huge = header;
  huge.replace(huge.find("vertex 3"), 8, "vertex 41e30");
  expectError<IoError>(writeFile("huge_count.ply", huge + body),
                       "element count 41e30 exceeds what the file's");
  // An element without properties takes no bytes, so its count bounded no loop either.
  std::string empty = header;
  empty.replace(empty.find("element face"), 12, "element junk 1000000000000\nelement face");
  expectError<IoError>(writeFile("huge_empty_element.ply", empty + body),
                       "element count 1000000000000 exceeds");
  for (const char* size : {"nan", "-nan", "2.5", "-1"}) {
    expectError<IoError>(writeFile("bad_face_size.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n" +
                                                            std::string(size) + " 0 1 2\n"),
                         "face size does not match");
  }
}

TEST(SavePly, RoundTripWithScalarsAndColours) {
  TriangleMesh mesh;
  mesh.vertices = kSoupVertices;
  mesh.triangles = kSoupFaces;
  std::vector<float> scalars = {0.f, 1.5f, -2.f, 3.25f, 1e-3f, 7.f};
  std::vector<std::array<std::uint8_t, 3>> colors = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255},
                                                     {1, 2, 3},   {4, 5, 6},   {7, 8, 9}};
  for (int variant = 0; variant < 4; ++variant) {
    const auto path = outputDir() / ("saved_" + std::to_string(variant) + ".ply");
    const std::span<const float> s =
        (variant & 1) ? std::span<const float>(scalars) : std::span<const float>();
    const std::span<const std::array<std::uint8_t, 3>> c =
        (variant & 2) ? std::span<const std::array<std::uint8_t, 3>>(colors)
                      : std::span<const std::array<std::uint8_t, 3>>();
    savePly(path, mesh, s, c);
    expectSoup(loadMesh(path));

    const std::string bytes = readFile(path);
    const std::size_t headerEnd = bytes.find("end_header\n");
    ASSERT_NE(headerEnd, std::string::npos);
    const std::string header = bytes.substr(0, headerEnd);
    EXPECT_THAT(header, HasSubstr("format binary_little_endian 1.0"));
    EXPECT_THAT(header, HasSubstr("element vertex 6"));
    EXPECT_THAT(header, HasSubstr("element face 6"));
    EXPECT_THAT(header, HasSubstr("property list uchar int vertex_indices"));
    EXPECT_EQ(header.find("property float scalar") != std::string::npos, (variant & 1) != 0);
    EXPECT_EQ(header.find("property uchar red") != std::string::npos, (variant & 2) != 0);
    const std::size_t stride = 12 + ((variant & 1) ? 4 : 0) + ((variant & 2) ? 3 : 0);
    EXPECT_EQ(bytes.size(), headerEnd + 11 + 6 * stride + 6 * 13);

    // Decode vertex 3 by hand: little-endian floats, then scalar, then colour.
    const char* v3 = bytes.data() + headerEnd + 11 + 3 * stride;
    float x;
    std::memcpy(&x, v3, 4);
    EXPECT_EQ(x, 0.5f);
    if (variant & 1) {
      float scalar;
      std::memcpy(&scalar, v3 + 12, 4);
      EXPECT_EQ(scalar, 3.25f);
    }
    if (variant & 2) {
      const char* rgb = v3 + 12 + ((variant & 1) ? 4 : 0);
      EXPECT_EQ(static_cast<std::uint8_t>(rgb[0]), 1);
      EXPECT_EQ(static_cast<std::uint8_t>(rgb[2]), 3);
    }
  }
}

TEST(SavePly, RejectsMismatchedSizes) {
  TriangleMesh mesh;
  mesh.vertices = kSoupVertices;
  mesh.triangles = kSoupFaces;
  const auto path = outputDir() / "mismatch.ply";
  std::filesystem::remove(path);
  const std::vector<float> scalars(5, 0.f);
  EXPECT_THROW(savePly(path, mesh, scalars), DataError);
  const std::vector<std::array<std::uint8_t, 3>> colors(7);
  EXPECT_THROW(savePly(path, mesh, {}, colors), DataError);
  mesh.triangles[0][1] = 6;
  EXPECT_THROW(savePly(path, mesh), DataError);
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace il

namespace il {
namespace {

// Regression (hostile input): a counts line holding one number made the reader index past its
// tokens (heap-buffer-overflow). The counts are one line, on the keyword line or the next.
TEST(LoadMeshErrors, OffCountsLineWithOneNumber) {
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n3 1 3 2\n";
  for (const std::string keyword : {"OFF", "COFF", "NOFF"}) {
    expectError<IoError>(writeFile("one_count.off", keyword + "\n4\n" + body),
                         "counts line needs the vertex and face counts, got '4' alone");
  }
  // A comment that leaves one token on the counts line.
  expectError<IoError>(writeFile("comment_count.off", "OFF\n4 # 4 0\n" + body), "got '4' alone");
  // No keyword and one count (the spec allows leaving the keyword out).
  expectError<IoError>(writeFile("bare_count.off", "4\n" + body), "got '4' alone");
}

TEST(LoadMeshErrors, OffCountsBeyondTheFile) {
  expectError<IoError>(writeFile("huge_count.off", "OFF\n1e300 1 0\n0 0 0\n3 0 0 0\n"),
                       "exceed what the file's");
  expectError<IoError>(writeFile("huge_faces.off", "OFF\n3 4000000000 0\n0 0 0\n"),
                       "exceed what the file's");
}

}  // namespace
}  // namespace il
