#pragma once
/// @file
/// @brief Interaction saliency on the observed object (paper, "Applications: Saliency
/// Estimation"): the captured flow's attributes mapped back onto the object's vertices.
///
/// ## Method (documented choices; docs/saliency.md has the long form)
/// - Every active cell c of the full capture (landscape::encode with keepFields) gets a
///   score S_c = Σ_a w_a m_a(c) / Σ_a w_a, m_a = mapAttribute of its raw attribute a and
///   w_a the AttributeWeights, so S_c lies in [0, 1]. Cells are located in space through
///   the sensor boxes: sensor box split into res^3 cells, x fastest, as the encoder does.
/// - The saliency of a vertex v is the volume mean of the cell scores over a ball around v:
///   raw(v) = Σ_{c : |x_c - v| <= R_v} V_c S_c / (4/3 π R_v^3), x_c the cell centre and V_c
///   its volume. Space that no particle visited counts 0, so a vertex beside a narrow
///   stream is less salient than one in the middle of a broad flow; a plain (box-kernel)
///   mean rather than a distance-weighted one, because it is what the paper describes
///   ("include all adjacent cells with a distance smaller than the radius").
///   The paper centres the sphere on the cell that holds the vertex; we centre it on the
///   vertex, which gives the same neighbourhood up to half a cell and a smooth map instead
///   of one constant per cell. So that the cell holding the vertex is always included, the
///   radius at v is R_v = max(R, half the diagonal of that cell).
/// - Vertices with no active cell within R_v get 0. The map is normalised per object:
///   saliency(v) = min(1, raw(v) / N), N = max_u raw(u) by default (all 0 when nothing
///   was seen), so that the colour scale uses the whole range. A splash can make a few
///   vertices far more salient than the rest; `saturate_fraction` = f then takes N at
///   rank 1 - f among the salient vertices, and those above it show as 1. `raw` keeps the
///   unnormalised values for comparisons between objects.
/// - Neighbours come from a nanoflann kd-tree over the active cell centres (the O(V × C)
///   scan is kept as a reference for tests); each vertex sums its cells in cell order, so
///   the result is bit-identical at any thread count.
/// - Objects with few vertices (a 12-triangle box) are refined first by midpoint
///   subdivision until every edge is at most `target_edge` (subdivideToEdgeLength).

#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "il/core/mesh.h"
#include "il/landscape/encoder.h"
#include "il/landscape/sensor_field.h"
#include "il/landscape/signature.h"

namespace il::analysis {

/// Parameters of the saliency map (CLI: --radius, --weights, --edge).
struct SaliencySettings {
  /// Ball radius R, world units; 0 = automatic: the mean size r of the sensors that hold
  /// a surface sample (the finest sensors, about the Poisson distance c), so that a flow
  /// passing within about one sensor of the surface counts.
  double radius = 0.0;
  /// Output mesh refinement: edges longer than this are split (world units); 0 = r / 2,
  /// half a surface sensor, finer than the sensors resolve the flow near the surface;
  /// negative = no subdivision.
  double target_edge = 0.0;
  /// Subdivision refuses to produce more triangles than this (DataError, not a silent stop).
  std::size_t max_triangles = 4'000'000;
  /// Fraction of the salient vertices allowed to saturate at 1, in [0, 1); 0 = normalise
  /// by the maximum.
  double saturate_fraction = 0.0;
  landscape::AttributeWeights weights;

  /// @throw ConfigError naming `<path>/<field>` and the value.
  void validate(const std::string& path = "saliency") const;
};

/// Per-vertex saliency of an (optionally subdivided) object mesh.
struct SaliencyMap {
  TriangleMesh mesh;            ///< the evaluated mesh (subdivided object)
  std::vector<float> saliency;  ///< per vertex, normalised per object into [0, 1]
  std::vector<float> raw;       ///< per vertex, the unnormalised ball mean of S_c, in [0, 1]
  /// Per vertex, the ball mean of each mapped attribute m_a (Attribute order), in [0, 1]:
  /// the descriptor correspondence matches.
  std::vector<std::array<float, landscape::kAttributeCount>> attributes;
  double radius = 0.0;       ///< R used, world units
  double target_edge = 0.0;  ///< subdivision target used (<= 0: none)
  float normalizer = 0.f;    ///< raw value that maps to saliency 1 (0: nothing seen)
  std::size_t active_cells = 0;
};

/// @brief Computes the saliency of every vertex of `object` (subdivided first, see
/// SaliencySettings::target_edge).
/// @param field the sensors the fields index (SensorField::sensors order).
/// @param fields full-capture cells of the active sensors (EncodeResult::fields).
/// @param encoder the encoder settings of the capture: field resolution and the scales
///        that mapAttribute uses.
/// @throw ConfigError on invalid settings; DataError when a field names a sensor or cell
///        that does not exist, or subdivision would exceed max_triangles.
SaliencyMap computeSaliency(const TriangleMesh& object, const landscape::SensorField& field,
                            std::span<const landscape::SensorCellData> fields,
                            const landscape::EncoderSettings& encoder,
                            const SaliencySettings& settings = {});

/// @brief Reference of computeSaliency that scans every active cell for every vertex
/// (O(V × C)); tests only. Same inputs give the same bits as computeSaliency.
SaliencyMap computeSaliencyBruteForce(const TriangleMesh& object,
                                      const landscape::SensorField& field,
                                      std::span<const landscape::SensorCellData> fields,
                                      const landscape::EncoderSettings& encoder,
                                      const SaliencySettings& settings = {});

/// @brief Midpoint subdivision until no edge is longer than `targetEdge`.
///
/// Each pass splits every edge longer than the target at its midpoint (a midpoint is shared
/// by both triangles of the edge, so a closed mesh stays closed); a triangle with 1, 2 or 3
/// split edges becomes 2, 3 or 4 triangles (the quad of the 2-split case is cut along its
/// shorter diagonal). Vertices of the input keep their indices; winding is kept.
/// @throw DataError when the result would exceed `maxTriangles` triangles;
///        ConfigError when targetEdge is not positive and finite.
TriangleMesh subdivideToEdgeLength(const TriangleMesh& mesh, float targetEdge,
                                   std::size_t maxTriangles = 4'000'000);

/// Viridis colour map (perceptually uniform, colour-blind safe) at t in [0, 1] (clamped).
std::array<std::uint8_t, 3> viridis(float t);

/// @brief Writes the map as binary PLY: vertex property `saliency`, RGB = viridis(saliency).
/// @throw IoError naming the file.
void writeSaliencyPly(const std::filesystem::path& path, const SaliencyMap& map);
/// @brief Writes the map as VTK POLYDATA with point fields `saliency`, `raw` and one per
/// mapped attribute (`m_<attribute name>`), for ParaView.
/// @throw IoError naming the file.
void writeSaliencyVtk(const std::filesystem::path& path, const SaliencyMap& map);

}  // namespace il::analysis
