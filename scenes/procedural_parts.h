#pragma once
/// @file
/// @brief Internal: shared builders of the procedural families (solids of revolution, shells,
/// tubes, tori, hexahedra) and the family registry plumbing. Not installed; include only from
/// scenes/procedural*.cpp and tests.
///
/// Every part is a closed surface with outward winding, so that a family built from parts is
/// a union of closed surfaces (overlaps allowed). Trigonometry and profile offsets are done in
/// double and rounded to float once: libm's double sin/cos agree to within an ulp across
/// platforms, and such a difference almost never survives the rounding to float, whereas the
/// float functions (sinf, cosf) differ more often between C libraries.

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "il/core/mesh.h"
#include "il/scenes/procedural.h"

namespace il::scenes::detail {

using Vec2d = Eigen::Vector2d;

/// Resolved parameter values of one family, looked up by name.
class Params {
 public:
  Params(const BuiltinFamily& family, std::vector<double> values)
      : family_(family), values_(std::move(values)) {}
  /// The numeric value of `name` (metres, degrees, counts as documented).
  double value(std::string_view name) const;
  /// The value as float, for mesh coordinates.
  float f(std::string_view name) const { return static_cast<float>(value(name)); }
  /// The chosen name of a choice parameter.
  const std::string& choice(std::string_view name) const;

 private:
  std::size_t index(std::string_view name) const;
  const BuiltinFamily& family_;
  std::vector<double> values_;
};

using FamilyBuilder = TriangleMesh (*)(const Params&);

/// A family's public description and its builder.
struct FamilyEntry {
  BuiltinFamily info;
  FamilyBuilder build = nullptr;
};

/// A numeric parameter for a family table.
BuiltinParameter number(std::string name, std::string doc, double min, double max,
                        double defaultValue);
/// A named choice; the default is `choices[defaultIndex]`.
BuiltinParameter choice(std::string name, std::string doc, std::vector<std::string> choices,
                        int defaultIndex);

/// Families by file; procedural.cpp joins them into builtinFamilyTable().
std::vector<FamilyEntry> primitiveFamilies();  // procedural.cpp
std::vector<FamilyEntry> furnitureFamilies();  // procedural_furniture.cpp
std::vector<FamilyEntry> containerFamilies();  // procedural_containers.cpp
std::vector<FamilyEntry> vehicleFamilies();    // procedural_vehicles.cpp

/// @brief Solid of revolution about z of a closed profile in the (r, z) half plane.
/// @param profile counter-clockwise (interior on the left, r to the right, z up), r >= 0;
///        points with r == 0 become single pole vertices and a segment along the axis is
///        left out, so that a profile touching the axis gives a closed, watertight surface.
/// @param segments angular subdivisions (>= 3).
TriangleMesh lathe(std::span<const Vec2d> profile, int segments);

/// @brief Closed profile of a wall of constant thickness behind an open polyline.
///
/// The inner side is the outer polyline offset by `thickness` to its left (mitred joins),
/// so that the wall is `thickness` thick measured perpendicular to every segment. Start the
/// polyline on the axis with a horizontal segment for a closed bottom (the inner side then
/// starts on the axis too), or with a vertical one for an open bottom (a bottom ring
/// closes it); end it with a vertical segment for a flat rim.
std::vector<Vec2d> shellProfile(std::span<const Vec2d> outer, double thickness);

/// Closed cylinder of `radius` from a to b (caps at both ends).
TriangleMesh tube(const Vec3d& a, const Vec3d& b, double radius, int segments = 16);

/// @brief A torus, or an arc of one with capped ends.
/// @param centre centre of the path circle.
/// @param axis unit normal of the path circle's plane.
/// @param start unit vector from the centre to where the arc starts (perpendicular to axis).
/// @param major path radius; @param minor tube radius (< major).
/// @param angle arc length in radians, counter-clockwise about `axis`; 2π gives a full torus.
TriangleMesh torusArc(const Vec3d& centre, const Vec3d& axis, const Vec3d& start, double major,
                      double minor, double angle, int pathSegments, int tubeSegments);

/// @brief Closed hexahedron from eight corners in makeBox's order: corner i lies on the +x
/// side when bit 0 is set, on the +y side for bit 1, on the +z side for bit 2 (a deformed
/// box, e.g. a tapered wing; faces are split into two triangles each).
TriangleMesh hexahedron(const std::array<Vec3d, 8>& corners);

/// Translates the mesh so that its bounding box is centred in x and y and starts at z = 0.
void placeCanonically(TriangleMesh& mesh);

/// The angle grid used by lathe(): (cos, sin) of 2πk/n, k = 0..n-1, in double.
std::vector<Vec2d> unitCircle(int segments);

}  // namespace il::scenes::detail
