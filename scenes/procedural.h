#pragma once
/// @file
/// @brief Procedural objects, so that built-in scenes and demonstration datasets run without
/// downloads.
///
/// Scene files name them as `"mesh": "builtin:<name>"` or `"builtin:<name>?seed=<n>"`, with
/// optional further `&key=value` parameters (docs/objects.md lists every family, parameter
/// and range). Without a seed a family gives its canonical default instance; with a seed every
/// parameter is drawn from `il::Rng` (portable), so the same spec gives the same mesh on every
/// machine. Explicit parameters override drawn ones, e.g. `builtin:chair?seed=4&legs=pedestal`.
///
/// Conventions: metres, z up, standing on z = 0 (the `sphere`, a driver shape, is centred at
/// the origin), bounding box centred in x and y. Vehicles point their nose to -x (into a wind
/// tunnel's flow). Seating and beds keep the legacy chair's orientation: backs and headboards
/// at -x, so that a sitter faces +x. Every mesh is a union of closed, outward-wound parts
/// (boxes, tubes, tori, solids of revolution) that may overlap (a triangle soup).

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "il/core/mesh.h"

namespace il::scenes {

/// Axis-aligned box with the given edge lengths, centred at `centre`.
TriangleMesh makeBox(const Vec3f& size, const Vec3f& centre = Vec3f::Zero());
/// UV sphere (closed, consistent winding).
TriangleMesh makeSphere(float radius, int segments = 32, int rings = 16);
/// Closed cylinder along z from 0 to height.
TriangleMesh makeCylinder(float radius, float height, int segments = 32);
/// A chair of six overlapping boxes (seat, back, four legs): a triangle soup, as real
/// furniture models often are. About 0.5 x 0.5 x 0.9 m.
TriangleMesh makeChair();

/// A cup: an open cylinder with a bottom, walls `thickness` thick, as a closed solid
/// (outer wall, inner wall, rim, outer and inner bottom; outward winding). Standing on z = 0.
/// The builtin "cup" is 0.3 m across and 0.25 m tall with 0.02 m walls: a bucket-sized cup,
/// so that SPH particles of r = 0.01 m resolve it (the wall is 2r thick).
TriangleMesh makeCup(float outerRadius = 0.15f, float height = 0.25f, float thickness = 0.02f,
                     int segments = 48);
/// A simple car of boxes and wheels, about 1.0 x 0.5 x 0.4 m (a 1:4 model), nose towards -x:
/// body, cabin and four cylindrical wheels, overlapping (a triangle soup).
TriangleMesh makeCar();

/// The builtin "paddle" (a stirrer) is a box 0.02 x 0.08 x 0.25 m standing on z = 0.

/// One parameter of a builtin family.
struct BuiltinParameter {
  std::string name;                  ///< key in the spec, e.g. "seat_height"
  std::string doc;                   ///< meaning, with unit
  double min = 0.0;                  ///< smallest allowed value (numbers; inclusive)
  double max = 0.0;                  ///< largest allowed value (numbers; inclusive)
  double default_value = 0.0;        ///< canonical instance (for choices: index into choices)
  bool integer = false;              ///< the value must be a whole number
  std::vector<std::string> choices;  ///< named values (e.g. style=van); empty for numbers
};

/// A builtin object family: its parameters and what a user (and the tests) may rely on.
struct BuiltinFamily {
  std::string name;         ///< after "builtin:"
  std::string description;  ///< one line
  std::vector<BuiltinParameter> parameters;
  /// Walls (and tubes) at least 0.02 m thick everywhere, so that SPH with r = 0.01 m
  /// resolves them (all pouring families).
  bool thick_walls = false;
  /// An opening faces up: a ray down the bounding box centre line meets the inner bottom.
  bool holds_fluid = false;
  Vec3f min_size = Vec3f::Zero();  ///< smallest bounding-box extents over all parameters, m
  Vec3f max_size = Vec3f::Zero();  ///< largest bounding-box extents over all parameters, m
};

/// A family's place in one of the built-in demonstration datasets (issue 5).
struct DemoFamily {
  std::string dataset;  ///< "pouring", "wind_tunnel", "body" (sit/lie/walk) or "grasping"
  std::string label;    ///< the class within the dataset, e.g. "holds", "sheds", "plane"
  std::string family;   ///< builtin family name
  std::string scene;    ///< scene template in scenes/library the dataset runs it in
};

/// Every function here is safe to call from several threads at once (the tables are
/// immutable after first use).

/// A parsed builtin spec (`<name>[?seed=<n>][&key=value...]`, "builtin:" prefix optional).
struct BuiltinSpec {
  std::string family;
  std::optional<std::uint64_t> seed;
  /// Explicit parameters in spec order; choice parameters hold their index.
  std::vector<std::pair<std::string, double>> overrides;
};

/// Every name accepted after "builtin:" (sorted): primitives and object families.
std::vector<std::string> builtinMeshNames();
/// The object families (sorted), i.e. `builtinMeshNames()` without the primitives box,
/// cylinder, paddle and sphere.
std::vector<std::string> builtinFamilies();
/// Every family's parameters and properties, in `builtinMeshNames()` order.
const std::vector<BuiltinFamily>& builtinFamilyTable();
/// @throw ConfigError for an unknown name (lists the valid ones).
const BuiltinFamily& builtinFamily(const std::string& name);

/// The demonstration datasets' table: which family belongs to which class.
const std::vector<DemoFamily>& demoFamilies();
/// Families of one dataset ("pouring", "wind_tunnel", "body", "grasping"), table order.
/// @throw ConfigError for an unknown dataset name.
std::vector<DemoFamily> demoFamilies(const std::string& dataset);

/// @brief Parses and checks a builtin spec.
/// @param spec e.g. "builtin:chair?seed=3&legs=4" or "chair?seed=3".
/// @throw ConfigError naming the spec for an unknown family (listing the valid ones), a
///        malformed or repeated key, a seed that is not a decimal integer in [0, 2^64), an
///        unknown parameter (listing the family's), or a value outside its range.
BuiltinSpec parseBuiltinSpec(const std::string& spec);

/// @brief The parameter values a spec resolves to, in the family's parameter order:
/// defaults, else seeded draws, then the explicit overrides.
std::vector<double> resolveBuiltinParameters(const BuiltinSpec& spec);

/// @brief Builds a builtin mesh from its spec (see parseBuiltinSpec).
/// @throw ConfigError as parseBuiltinSpec.
TriangleMesh builtinMesh(const std::string& spec);

}  // namespace il::scenes
