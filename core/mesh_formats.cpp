#include "il/core/mesh_formats.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "il/core/atomic_file.h"
#include "il/core/error.h"

// Why PLY, OFF and STL are read here and not by OpenMesh 9 (checked on the installed 9.0):
//  - Its ImporterT rebuilds half-edge connectivity. A face on a "complex edge" (three
//    triangles on an edge, or neighbours with opposite winding) is re-added on fresh copies
//    of its vertices, and a face with a repeated vertex index is dropped ("Face has equal
//    vertices"), with only a message on stderr. A BaseImporter that records raw faces avoids
//    that for PLY and OFF, but not the next two problems.
//  - Its ASCII PLY and OFF readers do not check the stream: a file that ends early, or a
//    token it cannot parse ("nan"), gives faces made of stale or uninitialised indices (a
//    PLY declaring 2 faces with 1 written loads as 2 faces) and reports success.
//  - Its STL reader welds corners and skips facets with two equal corners before any
//    importer sees them.
// Soups must load whole and corrupt files must fail, so the three formats are parsed below
// (PLY ascii/binary of either byte order with any property types, OFF ascii and Geomview
// binary, STL ascii/binary); OBJ goes through tinyobjloader with its gaps closed.

namespace il::detail {
namespace {

constexpr std::uint32_t kInvalidIndex = std::numeric_limits<std::uint32_t>::max();

}  // namespace

/// Fan-triangulates every polygon; one with fewer than 3 corners is an error rather than a
/// silently skipped face.
TriangleMesh triangulate(PolygonSoup&& soup, const std::string& source) {
  TriangleMesh mesh;
  mesh.vertices = std::move(soup.vertices);
  std::size_t triangleCount = 0;
  for (std::size_t k = 0; k < soup.polygonCount(); ++k) {
    const std::size_t n = soup.offsets[k + 1] - soup.offsets[k];
    if (n < 3) {
      throw DataError(source + ": face " + std::to_string(k) + " has " + std::to_string(n) +
                      " vertices, a face needs at least 3");
    }
    triangleCount += n - 2;
  }
  mesh.triangles.reserve(triangleCount);
  for (std::size_t k = 0; k < soup.polygonCount(); ++k) {
    const std::uint32_t* c = soup.corners.data() + soup.offsets[k];
    const std::size_t n = soup.offsets[k + 1] - soup.offsets[k];
    for (std::size_t i = 1; i + 1 < n; ++i) mesh.triangles.push_back({c[0], c[i], c[i + 1]});
  }
  return mesh;
}

std::string lowercase(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return out;
}

/// A number token, whole; nan and inf are accepted (validate() reports them), overflow
/// becomes inf. std::nullopt when the token is not a number.
std::optional<double> parseNumber(std::string_view token) {
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ptr != token.data() + token.size() || token.empty()) return std::nullopt;
  if (ec == std::errc::result_out_of_range) return std::strtod(std::string(token).c_str(), nullptr);
  if (ec != std::errc{}) return std::nullopt;
  return value;
}

namespace {

/// A vertex index from a file value: anything but a non-negative integer in range stays
/// invalid, so that validate() names it instead of it wrapping onto a real vertex.
std::uint32_t toIndex(double value) {
  if (!(value >= 0.0) || value >= static_cast<double>(kInvalidIndex) ||
      value != std::floor(value)) {
    return kInvalidIndex;
  }
  return static_cast<std::uint32_t>(value);
}

}  // namespace

void splitTokens(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  std::size_t pos = 0;
  while ((pos = line.find_first_not_of(" \t\r\f\v", pos)) != std::string_view::npos) {
    const std::size_t end = line.find_first_of(" \t\r\f\v", pos);
    tokens.push_back(line.substr(pos, end - pos));
    pos = end;
  }
}

namespace {

bool onlyBlanks(std::string_view text) {
  return text.find_first_not_of(std::string_view(" \t\r\n\f\v\0", 7)) == std::string_view::npos;
}

// ---------------------------------------------------------------------------------------
// OBJ

/// A face corner's vertex index ("7", "-2", "7/1/3", "7//3") must be a nonzero integer
/// that fits tinyobjloader's int: it reads the digits with atoi, so 4294967295 wrapped to
/// -1 and silently named the last vertex, and 0 is no vertex at all.
void checkObjFaceCorner(std::string_view corner, const std::string& where) {
  const std::string_view digits = corner.substr(0, corner.find('/'));
  const std::optional<double> value = parseNumber(digits);
  if (!value || *value != std::floor(*value)) {
    throw IoError(where + ": cannot parse face index '" + std::string(corner) + "'");
  }
  if (*value == 0.0 ||
      std::abs(*value) > static_cast<double>(std::numeric_limits<std::int32_t>::max())) {
    throw DataError(where + ": face index " + std::string(digits) +
                    " is out of range (1 to 2147483647, or negative for relative indices)");
  }
}

/// tinyobjloader turns a coordinate it cannot parse ("nan", "1,5", "zero") into 0 without
/// a word, which would hide exactly the corrupt input validate() exists to catch; the
/// vertex lines (and the face indices, checkObjFaceCorner) are checked here first.
void checkObjLines(std::string_view text, const std::string& source) {
  LineReader lines(text);
  std::string_view line;
  std::vector<std::string_view> tokens;
  std::size_t vertex = 0;
  while (lines.next(line)) {
    splitTokens(line, tokens);
    if (tokens.empty()) continue;
    if (tokens[0] == "f") {
      const std::string where = source + ":" + std::to_string(lines.number());
      for (std::size_t i = 1; i < tokens.size(); ++i) checkObjFaceCorner(tokens[i], where);
      continue;
    }
    if (tokens[0] != "v") continue;
    const std::string where = source + ":" + std::to_string(lines.number());
    if (tokens.size() < 4) throw IoError(where + ": vertex has fewer than 3 coordinates");
    for (std::size_t axis = 1; axis <= 3; ++axis) {
      const std::optional<double> value = parseNumber(tokens[axis]);
      if (!value) {
        throw IoError(where + ": cannot parse vertex coordinate '" + std::string(tokens[axis]) +
                      "'");
      }
      if (!std::isfinite(static_cast<float>(*value))) {
        throw DataError(source + ": vertex " + std::to_string(vertex) +
                        " has a non-finite coordinate (line " + std::to_string(lines.number()) +
                        ")");
      }
    }
    ++vertex;
  }
}

}  // namespace

PolygonSoup readObj(const std::filesystem::path& path) {
  const std::string source = path.string();
  const std::string text = readFile(path);
  checkObjLines(text, source);

  // triangulate = false: tinyobjloader's own triangulation skips quads with an invalid index
  // and its ear clipper can give up on degenerate polygons, both silently. We fan-triangulate
  // as for the other formats, so a polygon of n corners always gives n - 2 triangles.
  // Materials do not matter for geometry; parsing from a string avoids opening .mtl files.
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromString(text, std::string{}, config)) {
    std::string_view error = reader.Error();
    error = error.substr(0, error.find_first_of("\r\n"));
    throw IoError(source + ": cannot parse OBJ: " + std::string(error));
  }
  // tinyobjloader drops faces with fewer than 3 corners and only warns about it.
  if (reader.Warning().find("Degenerated face") != std::string::npos) {
    throw DataError(source + ": a face has fewer than 3 vertices");
  }

  PolygonSoup soup;
  const std::vector<tinyobj::real_t>& v = reader.GetAttrib().vertices;
  soup.vertices.reserve(v.size() / 3);
  for (std::size_t i = 0; i + 2 < v.size(); i += 3) {
    soup.vertices.emplace_back(static_cast<float>(v[i]), static_cast<float>(v[i + 1]),
                               static_cast<float>(v[i + 2]));
  }
  std::vector<std::uint32_t> polygon;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    std::size_t next = 0;
    for (const unsigned int n : shape.mesh.num_face_vertices) {
      polygon.clear();
      for (unsigned int i = 0; i < n; ++i) {
        // A relative index reaching before the first vertex comes out negative.
        polygon.push_back(toIndex(shape.mesh.indices[next + i].vertex_index));
      }
      next += n;
      soup.addPolygon(polygon);
    }
  }
  return soup;
}

namespace {

// ---------------------------------------------------------------------------------------
// PLY

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

std::optional<PlyType> plyType(std::string_view name) {
  static constexpr std::pair<std::string_view, PlyType> kNames[] = {
      {"char", PlyType::Int8},      {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},    {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16},  {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},    {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32},  {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const auto& [n, t] : kNames) {
    if (n == name) return t;
  }
  return std::nullopt;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;
  std::optional<PlyType> listCount;  ///< set for `property list COUNT TYPE name`
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

/// Values of a PLY body in file order, ASCII tokens or binary of either byte order.
class PlyValues {
 public:
  PlyValues(std::string_view body, int format, const std::string& source)
      : format_(format), text_(body), bytes_(body, format == 2, source), source_(source) {}

  double next(PlyType type, const std::string& element, std::uint64_t index) {
    if (format_ == 0) return nextToken(element, index);
    switch (type) {
      case PlyType::Int8:
        return bytes_.read<std::int8_t>();
      case PlyType::UInt8:
        return bytes_.read<std::uint8_t>();
      case PlyType::Int16:
        return bytes_.read<std::int16_t>();
      case PlyType::UInt16:
        return bytes_.read<std::uint16_t>();
      case PlyType::Int32:
        return bytes_.read<std::int32_t>();
      case PlyType::UInt32:
        return bytes_.read<std::uint32_t>();
      case PlyType::Float32:
        return bytes_.read<float>();
      case PlyType::Float64:
        return bytes_.read<double>();
    }
    return 0.0;
  }

  /// Anything left after the last element means the header's counts are too small, which
  /// would silently drop the faces that follow.
  void expectEnd() const {
    if (!onlyBlanks(format_ == 0 ? text_ : bytes_.rest())) {
      throw IoError(source_ + ": data after the last PLY element (header counts too small?)");
    }
  }

 private:
  double nextToken(const std::string& element, std::uint64_t index) {
    const std::size_t from = text_.find_first_not_of(" \t\r\n\f\v");
    const std::string where = " in " + element + " " + std::to_string(index);
    if (from == std::string_view::npos) {
      throw IoError(source_ + ": file ends early" + where + " (truncated)");
    }
    const std::size_t to = text_.find_first_of(" \t\r\n\f\v", from);
    const std::string_view token = text_.substr(from, to - from);
    text_ = to == std::string_view::npos ? std::string_view{} : text_.substr(to);
    const std::optional<double> value = parseNumber(token);
    if (!value) throw IoError(source_ + ": cannot parse '" + std::string(token) + "'" + where);
    return *value;
  }

  int format_;  // 0 ascii, 1 binary little endian, 2 binary big endian
  std::string_view text_;
  ByteReader bytes_;
  const std::string& source_;
};

}  // namespace

PolygonSoup readPly(const std::filesystem::path& path) {
  const std::string source = path.string();
  const std::string data = readFile(path);
  LineReader lines(data);
  std::string_view line;
  std::vector<std::string_view> tokens;
  const auto bad = [&](const std::string& what) {
    return IoError(source + ":" + std::to_string(lines.number()) + ": PLY header: " + what);
  };

  if (!lines.next(line) || line != "ply") throw IoError(source + ": not a PLY file (no 'ply')");
  int format = -1;
  std::vector<PlyElement> elements;
  bool ended = false;
  while (!ended && lines.next(line)) {
    splitTokens(line, tokens);
    if (tokens.empty() || tokens[0] == "comment" || tokens[0] == "obj_info") continue;
    if (tokens[0] == "end_header") {
      ended = true;
    } else if (tokens[0] == "format" && tokens.size() == 3) {
      const std::array<std::string_view, 3> names = {"ascii", "binary_little_endian",
                                                     "binary_big_endian"};
      const auto it = std::find(names.begin(), names.end(), tokens[1]);
      if (it == names.end()) throw bad("unknown format '" + std::string(tokens[1]) + "'");
      format = static_cast<int>(it - names.begin());
    } else if (tokens[0] == "element" && tokens.size() == 3) {
      const std::optional<double> count = parseNumber(tokens[2]);
      if (!count || *count < 0 || *count != std::floor(*count)) throw bad("bad element count");
      // An item with a property takes at least a byte: a larger count cannot be in the file,
      // and 1e30 would not even convert to an integer (undefined behaviour).
      if (*count > static_cast<double>(data.size())) {
        throw bad("element count " + std::string(tokens[2]) + " exceeds what the file's " +
                  std::to_string(data.size()) + " bytes can hold");
      }
      elements.push_back({std::string(tokens[1]), static_cast<std::uint64_t>(*count), {}});
    } else if (tokens[0] == "property" && !elements.empty() && tokens.size() >= 3) {
      PlyProperty property;
      const bool list = tokens[1] == "list";
      if (tokens.size() != (list ? 5u : 3u)) throw bad("malformed property line");
      const std::optional<PlyType> type = plyType(tokens[list ? 3 : 1]);
      if (!type) throw bad("unknown property type '" + std::string(tokens[list ? 3 : 1]) + "'");
      property.type = *type;
      property.name = std::string(tokens.back());
      if (list) {
        property.listCount = plyType(tokens[2]);
        if (!property.listCount) throw bad("unknown list count type");
      }
      elements.back().properties.push_back(std::move(property));
    } else {
      throw bad("unexpected line '" + std::string(line) + "'");
    }
  }
  if (!ended) throw IoError(source + ": PLY header has no end_header");
  if (format < 0) throw IoError(source + ": PLY header has no format line");

  PolygonSoup soup;
  PlyValues values(lines.rest(), format, source);
  std::vector<std::uint32_t> polygon;
  for (const PlyElement& element : elements) {
    const bool isVertex = element.name == "vertex";
    const bool isFace = element.name == "face";
    std::array<int, 3> axisOf = {-1, -1, -1};  // property index of x, y, z
    int indicesAt = -1;
    for (std::size_t k = 0; k < element.properties.size(); ++k) {
      const PlyProperty& p = element.properties[k];
      if (isVertex && !p.listCount && p.name.size() == 1 && p.name[0] >= 'x' && p.name[0] <= 'z') {
        axisOf[p.name[0] - 'x'] = static_cast<int>(k);
      }
      if (isFace && p.listCount && (p.name == "vertex_indices" || p.name == "vertex_index")) {
        indicesAt = static_cast<int>(k);
      }
    }
    if (isVertex && std::count(axisOf.begin(), axisOf.end(), -1) > 0) {
      throw IoError(source + ": PLY vertex element lacks an x, y or z property");
    }
    if (isFace && indicesAt < 0) {
      throw IoError(source + ": PLY face element has no vertex_indices list");
    }
    // The count comes from the file: reserve no more than the body could hold.
    const std::uint64_t plausible = std::min<std::uint64_t>(element.count, data.size());
    if (isVertex) soup.vertices.reserve(plausible);
    if (isFace) soup.offsets.reserve(plausible + 1);

    for (std::uint64_t i = 0; i < element.count; ++i) {
      Vec3f position = Vec3f::Zero();
      for (std::size_t k = 0; k < element.properties.size(); ++k) {
        const PlyProperty& p = element.properties[k];
        if (!p.listCount) {
          const double v = values.next(p.type, element.name, i);
          for (int axis = 0; axis < 3; ++axis) {
            if (axisOf[axis] == static_cast<int>(k)) position[axis] = static_cast<float>(v);
          }
          continue;
        }
        const double n = values.next(*p.listCount, element.name, i);
        if (!(n >= 0) || n != std::floor(n) || n > 1e6) {
          throw IoError(source + ": bad list length in " + element.name + " " + std::to_string(i));
        }
        const bool keep = static_cast<int>(k) == indicesAt;
        if (keep) polygon.clear();
        for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
          const double v = values.next(p.type, element.name, i);
          if (keep) polygon.push_back(toIndex(v));
        }
      }
      if (isVertex) soup.vertices.push_back(position);
      if (isFace) soup.addPolygon(polygon);
    }
  }
  values.expectEnd();
  return soup;
}

namespace {

// ---------------------------------------------------------------------------------------
// OFF

}  // namespace

/// OFF, ASCII (line based, '#' comments) or Geomview's big-endian binary. The keyword may
/// carry the ST/C/N prefixes; their extra per-vertex values and face colours are skipped.
PolygonSoup readOff(const std::filesystem::path& path) {
  const std::string source = path.string();
  const std::string data = readFile(path);
  LineReader lines(data);
  std::string_view line;
  std::vector<std::string_view> tokens;
  const auto nextTokens = [&]() {
    while (lines.next(line)) {
      splitTokens(line.substr(0, line.find('#')), tokens);
      if (!tokens.empty()) return true;
    }
    return false;
  };
  const auto where = [&]() { return source + ":" + std::to_string(lines.number()); };

  if (!nextTokens()) throw IoError(source + ": not an OFF file (no header)");
  // "[ST][C][N]OFF [BINARY]", then the counts on the same line or the next. Two quirks are
  // common enough to accept: no keyword at all (the spec allows it) and, in ModelNet, the
  // first count glued to the keyword ("OFF490 518 0").
  std::string prefix;
  bool binary = false;
  std::vector<std::string> counts;
  if (parseNumber(tokens[0])) {
    counts.assign(tokens.begin(), tokens.end());
  } else {
    const std::string keyword(tokens[0]);
    const std::size_t offAt = keyword.find("OFF");
    const std::string glued = offAt == std::string::npos ? "" : keyword.substr(offAt + 3);
    if (offAt == std::string::npos || (!glued.empty() && !parseNumber(glued))) {
      throw IoError(source + ": not an OFF file (first word '" + keyword + "')");
    }
    prefix = keyword.substr(0, offAt);
    if (!glued.empty()) counts.push_back(glued);
    for (std::size_t k = 1; k < tokens.size(); ++k) {
      if (tokens[k] == "BINARY") {
        binary = true;
      } else {
        counts.emplace_back(tokens[k]);
      }
    }
  }
  if (prefix.find_first_of("4n") != std::string::npos) {
    throw IoError(source + ": OFF with other than 3 dimensions ('" + prefix +
                  "OFF') not supported");
  }
  const std::size_t extras = (prefix.find("ST") != std::string::npos ? 2 : 0) +
                             (prefix.find('C') != std::string::npos ? 4 : 0) +
                             (prefix.find('N') != std::string::npos ? 3 : 0);

  PolygonSoup soup;
  std::vector<std::uint32_t> polygon;
  if (binary) {
    ByteReader in(lines.rest(), true, source);
    const auto nv = in.read<std::int32_t>();
    const auto nf = in.read<std::int32_t>();
    in.read<std::int32_t>();  // edge count, unused
    if (nv < 0 || nf < 0) throw IoError(source + ": negative counts in binary OFF");
    soup.vertices.reserve(std::min<std::size_t>(static_cast<std::size_t>(nv), data.size() / 12));
    for (std::int32_t i = 0; i < nv; ++i) {
      Vec3f p;
      for (int axis = 0; axis < 3; ++axis) p[axis] = in.read<float>();
      for (std::size_t e = 0; e < extras; ++e) in.read<float>();
      soup.vertices.push_back(p);
    }
    for (std::int32_t f = 0; f < nf; ++f) {
      const auto n = in.read<std::int32_t>();
      if (n < 0 || n > 1'000'000) throw IoError(source + ": bad face size in binary OFF");
      polygon.clear();
      for (std::int32_t j = 0; j < n; ++j) polygon.push_back(toIndex(in.read<std::int32_t>()));
      const auto colours = in.read<std::int32_t>();
      for (std::int32_t c = 0; c < colours; ++c) in.read<float>();
      soup.addPolygon(polygon);
    }
    if (!onlyBlanks(in.rest())) throw IoError(source + ": data after the last binary OFF face");
    return soup;
  }

  // The counts are one line: on the keyword line or the next one, never split over two.
  if (counts.empty()) {
    if (!nextTokens()) throw IoError(source + ": OFF file has no counts");
    counts.assign(tokens.begin(), tokens.end());
  }
  if (counts.size() < 2) {
    throw IoError(where() + ": OFF counts line needs the vertex and face counts, got '" +
                  counts[0] + "' alone");
  }
  const std::optional<double> nv = parseNumber(counts[0]);
  const std::optional<double> nf = parseNumber(counts[1]);
  if (!nv || !nf || !(*nv >= 0) || !(*nf >= 0) || *nv != std::floor(*nv) ||
      *nf != std::floor(*nf)) {
    throw IoError(where() + ": bad OFF counts");
  }
  // A vertex takes at least 6 bytes ("0 0 0\n") and a face 2 ("0\n"): larger counts cannot
  // be in the file, and would not fit a size_t either.
  if (*nv > static_cast<double>(data.size()) / 6 || *nf > static_cast<double>(data.size()) / 2) {
    throw IoError(where() + ": OFF counts " + counts[0] + " vertices, " + counts[1] +
                  " faces exceed what the file's " + std::to_string(data.size()) +
                  " bytes can hold");
  }

  soup.vertices.reserve(std::min<std::size_t>(static_cast<std::size_t>(*nv), data.size()));
  for (std::size_t i = 0; i < static_cast<std::size_t>(*nv); ++i) {
    if (!nextTokens()) throw IoError(source + ": file ends early in vertex " + std::to_string(i));
    if (tokens.size() < 3) throw IoError(where() + ": vertex has fewer than 3 coordinates");
    Vec3f p;
    for (int axis = 0; axis < 3; ++axis) {
      const std::optional<double> v = parseNumber(tokens[axis]);
      if (!v) throw IoError(where() + ": cannot parse '" + std::string(tokens[axis]) + "'");
      p[axis] = static_cast<float>(*v);
    }
    soup.vertices.push_back(p);
  }
  for (std::size_t f = 0; f < static_cast<std::size_t>(*nf); ++f) {
    if (!nextTokens()) throw IoError(source + ": file ends early in face " + std::to_string(f));
    const std::optional<double> n = parseNumber(tokens[0]);
    // NaN passes every comparison false: it must fail the whole-number test, not reach the
    // integer conversion below (undefined behaviour, then reads past the tokens).
    if (!n || !(*n >= 0) || *n != std::floor(*n) || *n + 1 > static_cast<double>(tokens.size())) {
      throw IoError(where() + ": face size does not match its indices");
    }
    polygon.clear();
    for (std::size_t j = 1; j <= static_cast<std::size_t>(*n); ++j) {
      const std::optional<double> v = parseNumber(tokens[j]);
      if (!v) throw IoError(where() + ": cannot parse '" + std::string(tokens[j]) + "'");
      polygon.push_back(toIndex(*v));
    }
    soup.addPolygon(polygon);
  }
  if (nextTokens()) throw IoError(where() + ": data after the last OFF face (counts too small?)");
  return soup;
}

}  // namespace il::detail
