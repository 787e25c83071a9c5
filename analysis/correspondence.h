#pragma once
/// @file
/// @brief Corresponding regions of two objects that went through the same interaction,
/// from their saliency (paper, "Applications: Shape Correspondence").
///
/// ## Method (documented choices; docs/saliency.md has the long form)
/// The paper inserts the vertices of both meshes into a uniform grid and calls the regions
/// with the minimal sum of saliency differences corresponding. We make that concrete:
/// 1. Normalised frames: each object's bounding box is mapped onto the unit cube (per axis,
///    so boxes of different proportions align); a shared G^3 grid covers the cube.
/// 2. Descriptor per vertex: its six mapped attribute means (SaliencyMap::attributes), each
///    divided by that attribute's maximum over the object, as the saliency itself is
///    normalised per object; this makes the descriptor indifferent to a uniform speed-up
///    or a scaled scene. Per grid cell: the area-weighted mean descriptor and saliency of
///    the vertices in it (vertex area = a third of its triangles' areas).
/// 3. Matching: each occupied cell g of A is matched to the occupied cell h of B with the
///    least cost Σ_a w_a |D_A(g)_a - D_B(h)_a| / Σ_a w_a + λ |x_g - x_h| / √3 (x = cell
///    centres in the unit cube), the "sum of differences" plus a small spatial term that
///    decides between equally salient candidates; ties go to the lower cell index. B is
///    matched to A the same way.
/// 4. Regions: A's occupied cells are split into `saliency_levels` equal bands of their
///    mean saliency divided by the largest cell mean, and the 26-connected components
///    within a band are A's regions. A B cell
///    belongs to the region of the A cell it matches, so corresponding regions share an id
///    (and a colour in the PLYs).
/// 5. Vertex correspondence: a vertex of A in cell g goes to the B vertex of cell
///    h = match(g) nearest to its position moved by x_h - x_g (normalised frame).

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "il/analysis/saliency.h"

namespace il::analysis {

/// Parameters of correspond (CLI: --grid, --spatial-weight, --levels, --weights).
struct CorrespondenceSettings {
  int grid_resolution = 8;       ///< G, cells per unit-cube edge, in [1, 64]
  double spatial_weight = 0.25;  ///< λ, cost of the whole cube diagonal, >= 0
  int saliency_levels = 4;       ///< saliency bands for regions, in [1, 64]
  landscape::AttributeWeights weights;

  /// @throw ConfigError naming `<path>/<field>` and the value.
  void validate(const std::string& path = "correspondence") const;
};

/// One pair of corresponding regions (A's region and the B cells that match into it).
struct RegionPair {
  std::int32_t region = 0;
  std::size_t a_vertices = 0, b_vertices = 0;
  double a_area = 0.0, b_area = 0.0;          ///< world units^2
  double a_saliency = 0.0, b_saliency = 0.0;  ///< area-weighted mean normalised saliency
  /// 1 - area-weighted mean matching cost of A's cells in the region, in [0, 1]: 1 when
  /// every cell found a B cell with the same descriptor at the same place.
  double score = 0.0;
  /// Fraction of A's area in the region whose matched B cell is labelled with the same
  /// region (the A→B and B→A matches agree).
  double consistency = 0.0;
  Vec3f a_centroid = Vec3f::Zero(), b_centroid = Vec3f::Zero();  ///< normalised frames
};

struct Correspondence {
  int grid_resolution = 0;
  std::vector<std::int32_t> region_a;  ///< per vertex of A: region id
  std::vector<std::int32_t> region_b;  ///< per vertex of B: region id (-1: cell unmatched)
  std::vector<std::int32_t> match_a;   ///< per vertex of A: its corresponding B vertex
  /// Per grid cell (G^3, x fastest): the matched cell of the other object, -1 when empty.
  std::vector<std::int32_t> cell_match_ab, cell_match_ba;
  std::vector<RegionPair> regions;  ///< by region id
};

/// @brief Corresponding regions of two saliency maps (same interaction, two objects).
/// @throw ConfigError on invalid settings; DataError when a map is empty or its arrays do
///        not match its mesh.
Correspondence correspond(const SaliencyMap& a, const SaliencyMap& b,
                          const CorrespondenceSettings& settings = {});

/// A categorical colour per region id (Tableau-like 10-colour cycle, lightened on each
/// further cycle); grey for -1.
std::array<std::uint8_t, 3> regionColor(std::int32_t region);

/// @brief Writes `map.mesh` as binary PLY with RGB = regionColor(region) and property
/// `scalar` = the region id.
/// @throw IoError naming the file; DataError when `regions` does not match the mesh.
void writeRegionPly(const std::filesystem::path& path, const TriangleMesh& mesh,
                    const std::vector<std::int32_t>& regions);
/// @brief Writes the matched region pairs as CSV (header line, one row per region).
/// @throw IoError naming the file.
void writeRegionCsv(const std::filesystem::path& path, const Correspondence& c);

}  // namespace il::analysis
