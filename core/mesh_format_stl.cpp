#include "il/core/mesh_formats.h"

#include <array>
#include <bit>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "il/core/atomic_file.h"
#include "il/core/error.h"

namespace il::detail {

namespace {

// ---------------------------------------------------------------------------------------
// STL

/// Joins bit-identical corner positions so that an STL soup gets shared vertices without
/// touching the faces. -0 and +0 are one position.
class VertexWelder {
 public:
  explicit VertexWelder(PolygonSoup& soup) : soup_(soup) {}
  std::uint32_t add(const Vec3f& p) {
    std::array<std::uint32_t, 3> key;
    for (int axis = 0; axis < 3; ++axis) key[axis] = std::bit_cast<std::uint32_t>(p[axis] + 0.f);
    const auto [it, inserted] =
        index_.try_emplace(key, static_cast<std::uint32_t>(soup_.vertices.size()));
    if (inserted) soup_.vertices.push_back(p);
    return it->second;
  }

 private:
  struct KeyHash {
    std::size_t operator()(const std::array<std::uint32_t, 3>& k) const {
      std::uint64_t h = 0xcbf29ce484222325ull;
      for (const std::uint32_t v : k) h = (h ^ v) * 0x100000001b3ull;
      return static_cast<std::size_t>(h ^ (h >> 29));
    }
  };
  PolygonSoup& soup_;
  std::unordered_map<std::array<std::uint32_t, 3>, std::uint32_t, KeyHash> index_;
};

}  // namespace

/// Binary when the size matches the facet count in the header (even if the header starts
/// with "solid", as some exporters write), ASCII otherwise. A loop of more than 3 corners
/// is fan-triangulated like a polygon.
PolygonSoup readStl(const std::filesystem::path& path) {
  const std::string source = path.string();
  const std::string data = readFile(path);
  PolygonSoup soup;
  VertexWelder welder(soup);

  if (data.size() >= 84) {
    ByteReader in(std::string_view(data).substr(80), false, source);
    const auto count = in.read<std::uint32_t>();
    const std::uint64_t expected = 84 + 50 * static_cast<std::uint64_t>(count);
    // ASCII STL has no NUL byte; a binary one nearly always does (its facet count's top
    // byte, at least): a size mismatch then means a truncated or padded binary file.
    if (expected != data.size() && data.find('\0') != std::string::npos) {
      throw IoError(source + ": binary STL of " + std::to_string(count) + " facets needs " +
                    std::to_string(expected) + " bytes, the file has " +
                    std::to_string(data.size()));
    }
    if (expected == data.size()) {
      std::array<std::uint32_t, 3> facet;
      for (std::uint32_t f = 0; f < count; ++f) {
        for (int k = 0; k < 3; ++k) in.read<float>();  // normal, recomputed from the corners
        for (int c = 0; c < 3; ++c) {
          const float x = in.read<float>(), y = in.read<float>(), z = in.read<float>();
          facet[c] = welder.add(Vec3f(x, y, z));
        }
        in.read<std::uint16_t>();  // attribute byte count
        soup.addPolygon(facet);
      }
      return soup;
    }
  }

  LineReader lines(data);
  std::string_view line;
  std::vector<std::string_view> tokens;
  bool any = false;
  bool inLoop = false;
  std::vector<std::uint32_t> loop;
  while (lines.next(line)) {
    splitTokens(line, tokens);
    if (tokens.empty()) continue;
    const std::string keyword = lowercase(tokens[0]);
    const std::string where = source + ":" + std::to_string(lines.number());
    if (!any && keyword != "solid") {
      throw IoError(source + ": not an STL file (neither a binary size match nor 'solid')");
    }
    any = true;
    if (keyword == "outer") {
      if (inLoop) throw IoError(where + ": 'outer loop' inside a loop");
      inLoop = true;
      loop.clear();
    } else if (keyword == "vertex") {
      if (!inLoop) throw IoError(where + ": 'vertex' outside 'outer loop'");
      if (tokens.size() < 4) throw IoError(where + ": vertex has fewer than 3 coordinates");
      Vec3f p;
      for (int axis = 0; axis < 3; ++axis) {
        const std::optional<double> v = parseNumber(tokens[axis + 1]);
        if (!v) throw IoError(where + ": cannot parse '" + std::string(tokens[axis + 1]) + "'");
        p[axis] = static_cast<float>(*v);
      }
      loop.push_back(welder.add(p));
    } else if (keyword == "endloop") {
      if (!inLoop) throw IoError(where + ": 'endloop' without 'outer loop'");
      inLoop = false;
      soup.addPolygon(loop);
    }
    // solid, facet normal, endfacet and endsolid carry nothing we keep.
  }
  if (!any) throw IoError(source + ": not an STL file (no 'solid')");
  if (inLoop) throw IoError(source + ": file ends inside an 'outer loop'");
  return soup;
}

}  // namespace il::detail
