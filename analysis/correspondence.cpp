#include "il/analysis/correspondence.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/mesh_io.h"

namespace il::analysis {
namespace {

using Descriptor = std::array<double, landscape::kAttributeCount>;

/// One object's vertices binned into the shared grid over its normalised frame.
struct GridView {
  int g = 0;
  std::vector<Vec3f> unit;                  // per vertex, position in the unit cube
  std::vector<std::int32_t> vertexCell;     // per vertex
  std::vector<double> vertexArea;           // per vertex, world units^2
  std::vector<std::uint32_t> offsets, ids;  // CSR: vertices of each cell, ascending
  std::vector<Descriptor> desc;             // per cell
  std::vector<double> area, saliency;       // per cell
  std::vector<std::int32_t> occupied;       // cells holding a vertex, ascending
};

void checkMap(const SaliencyMap& m, const char* which) {
  const std::size_t n = m.mesh.vertexCount();
  if (n == 0) throw DataError(std::string("correspond: saliency map ") + which + " is empty");
  if (m.saliency.size() != n || m.attributes.size() != n) {
    throw DataError(std::string("correspond: saliency map ") + which + " has " +
                    std::to_string(m.saliency.size()) + " saliency values and " +
                    std::to_string(m.attributes.size()) + " attribute rows for " +
                    std::to_string(n) + " vertices");
  }
}

Vec3f cellCentre(int cell, int g) {
  const int i = cell % g, j = (cell / g) % g, k = cell / (g * g);
  return Vec3f(i + 0.5f, j + 0.5f, k + 0.5f) / static_cast<float>(g);
}

GridView describe(const SaliencyMap& m, int g) {
  GridView view;
  view.g = g;
  const TriangleMesh& mesh = m.mesh;
  const std::size_t n = mesh.vertexCount();
  const Aabb box = mesh.bounds();
  const Vec3f extent = box.sizes();

  view.unit.resize(n);
  view.vertexCell.resize(n);
  for (std::size_t v = 0; v < n; ++v) {
    Vec3f q;
    for (int a = 0; a < 3; ++a) {
      // A flat axis (a planar object) maps to the middle of the cube.
      q[a] = extent[a] > 0.f ? (mesh.vertices[v][a] - box.min()[a]) / extent[a] : 0.5f;
    }
    view.unit[v] = q;
    const Vec3i ijk = (q * static_cast<float>(g)).cast<int>().cwiseMax(0).cwiseMin(g - 1);
    view.vertexCell[v] = (ijk.z() * g + ijk.y()) * g + ijk.x();
  }

  view.vertexArea.assign(n, 0.0);
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const double third = mesh.triangleArea(t) / 3.0;
    for (std::uint32_t v : mesh.triangles[t]) view.vertexArea[v] += third;
  }

  // Per-object, per-attribute normalisation of the descriptor (see the header).
  Descriptor maxima{};
  for (const auto& row : m.attributes) {
    for (int a = 0; a < landscape::kAttributeCount; ++a)
      maxima[a] = std::max<double>(maxima[a], row[a]);
  }

  const std::size_t cells = static_cast<std::size_t>(g) * g * g;
  view.offsets.assign(cells + 1, 0);
  for (std::int32_t c : view.vertexCell) ++view.offsets[c + 1];
  std::partial_sum(view.offsets.begin(), view.offsets.end(), view.offsets.begin());
  view.ids.resize(n);
  std::vector<std::uint32_t> next(view.offsets.begin(), view.offsets.end() - 1);
  for (std::size_t v = 0; v < n; ++v) view.ids[next[view.vertexCell[v]]++] = v;

  view.desc.assign(cells, Descriptor{});
  view.area.assign(cells, 0.0);
  view.saliency.assign(cells, 0.0);
  for (std::size_t c = 0; c < cells; ++c) {
    const std::uint32_t begin = view.offsets[c], end = view.offsets[c + 1];
    if (begin == end) continue;
    view.occupied.push_back(static_cast<std::int32_t>(c));
    double weight = 0.0;
    for (std::uint32_t k = begin; k < end; ++k) weight += view.vertexArea[view.ids[k]];
    // Cells holding only isolated or degenerate-triangle vertices fall back to plain means.
    const bool plain = !(weight > 0.0);
    const double total = plain ? static_cast<double>(end - begin) : weight;
    for (std::uint32_t k = begin; k < end; ++k) {
      const std::uint32_t v = view.ids[k];
      const double w = (plain ? 1.0 : view.vertexArea[v]) / total;
      view.saliency[c] += w * m.saliency[v];
      for (int a = 0; a < landscape::kAttributeCount; ++a) {
        if (maxima[a] > 0.0) view.desc[c][a] += w * m.attributes[v][a] / maxima[a];
      }
    }
    view.area[c] = weight;
  }
  return view;
}

double descriptorDifference(const Descriptor& p, const Descriptor& q,
                            const landscape::AttributeWeights& w, double weightSum) {
  double d = 0.0;
  for (int a = 0; a < landscape::kAttributeCount; ++a) d += w.w[a] * std::abs(p[a] - q[a]);
  return d / weightSum;
}

/// For each occupied cell of `from`, the occupied cell of `to` of least cost (header, 3.).
std::vector<std::int32_t> matchCells(const GridView& from, const GridView& to,
                                     const CorrespondenceSettings& s, double weightSum) {
  std::vector<std::int32_t> match(from.desc.size(), -1);
  const double lambda = s.spatial_weight / std::sqrt(3.0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, from.occupied.size()), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const std::int32_t g = from.occupied[i];
      const Vec3f xg = cellCentre(g, from.g);
      double best = 0.0;
      std::int32_t bestCell = -1;
      for (std::int32_t h : to.occupied) {  // ascending: strict < keeps the lower index on ties
        const double cost = descriptorDifference(from.desc[g], to.desc[h], s.weights, weightSum) +
                            lambda * static_cast<double>((xg - cellCentre(h, to.g)).norm());
        if (bestCell < 0 || cost < best) {
          best = cost;
          bestCell = h;
        }
      }
      match[g] = bestCell;
    }
  });
  return match;
}

struct UnionFind {
  std::vector<std::int32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::int32_t find(std::int32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::int32_t a, std::int32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);  // root = lowest cell: deterministic
  }
};

/// Region id per cell of A (-1 for empty cells): 26-connected components of equal band.
std::vector<std::int32_t> regionsOf(const GridView& a, int levels) {
  const int g = a.g;
  const std::size_t cells = a.desc.size();
  // Bands of the cell saliency relative to the most salient cell: the cell means smooth
  // out single hot vertices, and the bands then span the object's own range.
  double top = 0.0;
  for (std::int32_t c : a.occupied) top = std::max(top, a.saliency[c]);
  std::vector<int> band(cells, -1);
  for (std::int32_t c : a.occupied) {
    band[c] = top > 0.0 ? std::min(levels - 1, static_cast<int>(a.saliency[c] / top * levels)) : 0;
  }
  UnionFind uf(cells);
  for (std::int32_t c : a.occupied) {
    const int i = c % g, j = (c / g) % g, k = c / (g * g);
    for (int dk = -1; dk <= 1; ++dk)
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int ni = i + di, nj = j + dj, nk = k + dk;
          if (ni < 0 || nj < 0 || nk < 0 || ni >= g || nj >= g || nk >= g) continue;
          const int n = (nk * g + nj) * g + ni;
          if (band[n] == band[c]) uf.unite(c, n);
        }
  }
  std::vector<std::int32_t> region(cells, -1), idOfRoot(cells, -1);
  std::int32_t next = 0;
  for (std::int32_t c : a.occupied) {
    const std::int32_t root = uf.find(c);
    if (idOfRoot[root] < 0) idOfRoot[root] = next++;
    region[c] = idOfRoot[root];
  }
  return region;
}

}  // namespace

void CorrespondenceSettings::validate(const std::string& path) const {
  if (grid_resolution < 1 || grid_resolution > 64) {
    throw ConfigError(path + "/grid_resolution must be in [1, 64], got " +
                      std::to_string(grid_resolution));
  }
  if (!std::isfinite(spatial_weight) || spatial_weight < 0.0) {
    throw ConfigError(path + "/spatial_weight must be >= 0, got " + std::to_string(spatial_weight));
  }
  if (saliency_levels < 1 || saliency_levels > 64) {
    throw ConfigError(path + "/saliency_levels must be in [1, 64], got " +
                      std::to_string(saliency_levels));
  }
  weights.validate(path + "/weights");
}

Correspondence correspond(const SaliencyMap& a, const SaliencyMap& b,
                          const CorrespondenceSettings& settings) {
  settings.validate();
  checkMap(a, "A");
  checkMap(b, "B");
  const int g = settings.grid_resolution;
  double weightSum = 0.0;
  for (double w : settings.weights.w) weightSum += w;

  const GridView va = describe(a, g), vb = describe(b, g);
  Correspondence out;
  out.grid_resolution = g;
  out.cell_match_ab = matchCells(va, vb, settings, weightSum);
  out.cell_match_ba = matchCells(vb, va, settings, weightSum);

  const std::vector<std::int32_t> regionCellA = regionsOf(va, settings.saliency_levels);
  std::vector<std::int32_t> regionCellB(vb.desc.size(), -1);
  for (std::int32_t h : vb.occupied) regionCellB[h] = regionCellA[out.cell_match_ba[h]];

  const std::size_t na = a.mesh.vertexCount(), nb = b.mesh.vertexCount();
  out.region_a.resize(na);
  out.region_b.resize(nb);
  for (std::size_t v = 0; v < na; ++v) out.region_a[v] = regionCellA[va.vertexCell[v]];
  for (std::size_t v = 0; v < nb; ++v) out.region_b[v] = regionCellB[vb.vertexCell[v]];

  // Vertex correspondence (header, 5.): nearest B vertex of the matched cell.
  out.match_a.assign(na, -1);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, na), [&](const auto& r) {
    for (std::size_t v = r.begin(); v < r.end(); ++v) {
      const std::int32_t cell = va.vertexCell[v], h = out.cell_match_ab[cell];
      const Vec3f target = va.unit[v] - cellCentre(cell, g) + cellCentre(h, g);
      float best = 0.f;
      for (std::uint32_t k = vb.offsets[h]; k < vb.offsets[h + 1]; ++k) {
        const std::uint32_t u = vb.ids[k];
        const float d = (vb.unit[u] - target).squaredNorm();
        if (out.match_a[v] < 0 || d < best) {
          best = d;
          out.match_a[v] = static_cast<std::int32_t>(u);
        }
      }
    }
  });

  // Region pairs.
  std::int32_t regions = 0;
  for (std::int32_t id : regionCellA) regions = std::max(regions, id + 1);
  out.regions.resize(regions);
  std::vector<double> costArea(regions, 0.0), agreeArea(regions, 0.0), cellArea(regions, 0.0);
  for (std::int32_t r = 0; r < regions; ++r) out.regions[r].region = r;
  for (std::int32_t c : va.occupied) {
    const std::int32_t r = regionCellA[c], h = out.cell_match_ab[c];
    const double w = va.area[c] > 0.0 ? va.area[c] : 1e-30;
    cellArea[r] += w;
    costArea[r] += w * descriptorDifference(va.desc[c], vb.desc[h], settings.weights, weightSum);
    if (regionCellB[h] == r) agreeArea[r] += w;
  }
  auto accumulate = [](const GridView& view, const SaliencyMap& map,
                       const std::vector<std::int32_t>& label, std::vector<RegionPair>& pairs,
                       bool isA) {
    std::vector<Vec3d> centroid(pairs.size(), Vec3d::Zero());
    for (std::size_t v = 0; v < label.size(); ++v) {
      const std::int32_t r = label[v];
      if (r < 0) continue;
      RegionPair& p = pairs[r];
      const double w = view.vertexArea[v];
      (isA ? p.a_vertices : p.b_vertices) += 1;
      (isA ? p.a_area : p.b_area) += w;
      (isA ? p.a_saliency : p.b_saliency) += w * map.saliency[v];
      centroid[r] += w * view.unit[v].cast<double>();
    }
    for (std::size_t r = 0; r < pairs.size(); ++r) {
      RegionPair& p = pairs[r];
      const double area = isA ? p.a_area : p.b_area;
      if (!(area > 0.0)) continue;
      (isA ? p.a_saliency : p.b_saliency) /= area;
      (isA ? p.a_centroid : p.b_centroid) = (centroid[r] / area).cast<float>();
    }
  };
  accumulate(va, a, out.region_a, out.regions, true);
  accumulate(vb, b, out.region_b, out.regions, false);
  for (std::int32_t r = 0; r < regions; ++r) {
    out.regions[r].score = cellArea[r] > 0.0 ? 1.0 - costArea[r] / cellArea[r] : 0.0;
    out.regions[r].consistency = cellArea[r] > 0.0 ? agreeArea[r] / cellArea[r] : 0.0;
  }
  return out;
}

std::array<std::uint8_t, 3> regionColor(std::int32_t region) {
  if (region < 0) return {90, 90, 90};
  // Tableau 10, without its grey (kept for unmatched vertices).
  static constexpr std::array<std::array<int, 3>, 9> kPalette{{{31, 119, 180},
                                                               {255, 127, 14},
                                                               {44, 160, 44},
                                                               {214, 39, 40},
                                                               {148, 103, 189},
                                                               {140, 86, 75},
                                                               {227, 119, 194},
                                                               {188, 189, 34},
                                                               {23, 190, 207}}};
  const auto& base = kPalette[region % kPalette.size()];
  const int cycle = static_cast<int>(region / kPalette.size());
  // Further cycles move towards white so that neighbouring ids stay distinguishable.
  const double lighten = 1.0 - std::pow(0.65, cycle);
  std::array<std::uint8_t, 3> rgb{};
  for (int c = 0; c < 3; ++c) {
    rgb[c] = static_cast<std::uint8_t>(std::lround(base[c] + lighten * (255 - base[c])));
  }
  return rgb;
}

void writeRegionPly(const std::filesystem::path& path, const TriangleMesh& mesh,
                    const std::vector<std::int32_t>& regions) {
  if (regions.size() != mesh.vertexCount()) {
    throw DataError(path.string() + ": " + std::to_string(regions.size()) + " region labels for " +
                    std::to_string(mesh.vertexCount()) + " vertices");
  }
  std::vector<float> scalar(regions.size());
  std::vector<std::array<std::uint8_t, 3>> colors(regions.size());
  for (std::size_t v = 0; v < regions.size(); ++v) {
    scalar[v] = static_cast<float>(regions[v]);
    colors[v] = regionColor(regions[v]);
  }
  savePly(path, mesh, scalar, colors, "region");
}

void writeRegionCsv(const std::filesystem::path& path, const Correspondence& c) {
  std::ostringstream csv;
  csv.precision(9);
  csv << "region,score,consistency,a_vertices,b_vertices,a_area,b_area,a_saliency,b_saliency,"
         "a_centroid_x,a_centroid_y,a_centroid_z,b_centroid_x,b_centroid_y,b_centroid_z\n";
  for (const RegionPair& p : c.regions) {
    csv << p.region << ',' << p.score << ',' << p.consistency << ',' << p.a_vertices << ','
        << p.b_vertices << ',' << p.a_area << ',' << p.b_area << ',' << p.a_saliency << ','
        << p.b_saliency << ',' << p.a_centroid.x() << ',' << p.a_centroid.y() << ','
        << p.a_centroid.z() << ',' << p.b_centroid.x() << ',' << p.b_centroid.y() << ','
        << p.b_centroid.z() << '\n';
  }
  writeTextAtomically(path, csv.str());
}

}  // namespace il::analysis
