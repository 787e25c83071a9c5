#pragma once
/// @file
/// @brief Functional probes of an object mesh: where its opening is (seen from above), and
/// where its walls are thinner than a given thickness.

#include <cstdint>
#include <optional>
#include <vector>

#include "il/core/mesh.h"

namespace il {

/// @brief Triangles grouped into edge- or vertex-connected parts, after welding vertices
/// that share a position exactly (STL files and soups share no indices). Parts are in the
/// order of their first triangle; each part's vertices are in order of first use.
std::vector<TriangleMesh> connectedParts(const TriangleMesh& mesh);

/// The opening of a container seen from above (+z is up).
struct Opening {
  double x = 0, y = 0;  ///< centroid of the basin's footprint, mesh units
  double area = 0;      ///< footprint area of the basin, mesh units^2
  double depth = 0;     ///< deepest standing water in it, mesh units
};

/// @brief The largest basin of the mesh's height map: where water poured from above would
/// stand.
///
/// The height map is the highest surface over each cell of a `resolution`-cell grid over
/// the larger of the x/y extents (triangles rasterised at cell centres and, so that
/// vertical and sheet-thin walls also block water, along their edges); cells the mesh does
/// not cover are at its lowest z. The map is filled from its border by priority flood
/// (Barnes, Lehman & Mulla 2014, "Priority-flood: an optimal depression-filling and
/// watershed-labeling algorithm"); cells where the filled level stands more than 5 % of
/// the mesh's height above the surface are basin cells, and the largest 4-connected group
/// of them is the opening. A cup's cavity, a bottle's neck, a plate's dish, a funnel's
/// mouth are openings; a closed box, an upside-down cup and a dome have none.
///
/// Written here rather than taken from a library: it is a few dozen lines on a grid the
/// project already needs nowhere else, and OpenVDB's level-set tools answer other
/// questions (inside/outside, not standing water).
/// @return nothing when the mesh has no basin (or no extent in x/y or z).
std::optional<Opening> findOpening(const TriangleMesh& mesh, int resolution = 128);

/// Where a mesh's walls are thinner than a thickness.
struct ThinWalls {
  double checked_area = 0;   ///< surface of the closed parts, whose inside is defined
  double thin_area = 0;      ///< estimated surface whose wall is thinner than asked
  double thin_fraction = 0;  ///< thin_area / checked_area (0 when nothing was checked)
  /// Median thickness at the thin samples (0 when there are none), mesh units.
  double median_thin_thickness = 0;
};

/// @brief Measures, at `samples` area-weighted surface points, whether the wall behind the
/// point is thinner than `thickness`.
///
/// Only closed parts count (connectedParts; every edge shared by two faces wound against
/// each other), wound either way: an open sheet has no inside to measure. A point on a
/// wall of thickness T probed at depth d along its inward normal is nearer the wall's
/// opposite face than its own exactly when d > T / 2, so the probe at d = thickness / 2
/// tells thin walls (the nearest face of the same part faces the other way), and a
/// bisection on d measures T. A probe beside a convex edge finds the adjacent face (about
/// perpendicular, not opposite) and does not count.
/// @throw DataError when thickness is not positive and finite.
ThinWalls measureThinWalls(const TriangleMesh& mesh, double thickness, std::size_t samples = 4000,
                           std::uint64_t seed = 1);

}  // namespace il
