#include "il/analysis/saliency.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <nanoflann.hpp>

#include "il/core/error.h"
#include "il/core/mesh_io.h"
#include "il/core/vtk.h"

namespace il::analysis {
namespace {

/// The active cells of a capture, flattened in (field, cell) order: that order is the
/// summation order of every vertex, which makes the result independent of the search.
struct CellCloud {
  std::vector<Vec3f> centre;
  std::vector<float> volume;
  std::vector<float> score;  // S_c
  std::vector<std::array<float, landscape::kAttributeCount>> mapped;

  // nanoflann dataset adaptor.
  std::size_t kdtree_get_point_count() const { return centre.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return centre[i][d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

CellCloud flattenCells(const landscape::SensorField& field,
                       std::span<const landscape::SensorCellData> fields,
                       const landscape::EncoderSettings& encoder,
                       const landscape::AttributeWeights& weights) {
  const int res = encoder.field_resolution;
  const auto& sensors = field.sensors();
  double weightSum = 0.0;
  for (double w : weights.w) weightSum += w;

  CellCloud cloud;
  for (std::size_t f = 0; f < fields.size(); ++f) {
    const landscape::SensorCellData& data = fields[f];
    if (data.sensor < 0 || static_cast<std::size_t>(data.sensor) >= sensors.size()) {
      throw DataError("saliency: field " + std::to_string(f) + " names sensor " +
                      std::to_string(data.sensor) + ", but there are " +
                      std::to_string(sensors.size()) + " sensors");
    }
    if (data.attributes.size() != data.cells.size()) {
      throw DataError("saliency: field " + std::to_string(f) + " has " +
                      std::to_string(data.cells.size()) + " cells but " +
                      std::to_string(data.attributes.size()) + " attribute rows");
    }
    const landscape::Sensor& sensor = sensors[data.sensor];
    const Vec3f cellSize = sensor.extent() / static_cast<float>(res);
    const float volume = cellSize.prod();
    for (std::size_t k = 0; k < data.cells.size(); ++k) {
      const int c = data.cells[k];
      if (c < 0 || c >= res * res * res) {
        throw DataError("saliency: field " + std::to_string(f) + " has cell " + std::to_string(c) +
                        " outside a " + std::to_string(res) + "^3 field");
      }
      // Same centre as the encoder computes (x fastest).
      const int i = c % res, j = (c / res) % res, l = c / (res * res);
      cloud.centre.push_back(sensor.box.min() +
                             cellSize.cwiseProduct(Vec3f(i + 0.5f, j + 0.5f, l + 0.5f)));
      cloud.volume.push_back(volume);
      std::array<float, landscape::kAttributeCount> m{};
      double s = 0.0;
      for (int a = 0; a < landscape::kAttributeCount; ++a) {
        m[a] = landscape::mapAttribute(static_cast<landscape::Attribute>(a), data.attributes[k][a],
                                       encoder);
        s += weights.w[a] * m[a];
      }
      cloud.mapped.push_back(m);
      cloud.score.push_back(static_cast<float>(s / weightSum));
    }
  }
  return cloud;
}

/// Mean size r of the sensors that hold a surface sample (the finest ones, about the
/// Poisson distance c); the mean over all sensors when none does (fromSamples with none).
double surfaceSensorSize(const landscape::SensorField& field) {
  double sum = 0.0, all = 0.0;
  std::size_t n = 0;
  for (const landscape::Sensor& s : field.sensors()) {
    all += s.size();
    if (s.samples > 0) {
      sum += s.size();
      ++n;
    }
  }
  if (n > 0) return sum / static_cast<double>(n);
  return all / static_cast<double>(std::max<std::size_t>(1, field.sensors().size()));
}

/// Shared evaluation; `neighbours(v, radius, out)` fills `out` with the indices of the
/// cells with |x_c - v|^2 <= radius^2 (tested exactly like that), in increasing order.
template <class Neighbours>
SaliencyMap evaluate(const TriangleMesh& object, const landscape::SensorField& field,
                     std::span<const landscape::SensorCellData> fields,
                     const landscape::EncoderSettings& encoder, const SaliencySettings& settings,
                     const Neighbours& makeNeighbours) {
  settings.validate();
  encoder.validate();
  SaliencyMap map;
  const double sensorSize = surfaceSensorSize(field);
  map.radius = settings.radius > 0.0 ? settings.radius : sensorSize;
  map.target_edge = settings.target_edge == 0.0 ? 0.5 * sensorSize : settings.target_edge;
  map.mesh = map.target_edge > 0.0
                 ? subdivideToEdgeLength(object, static_cast<float>(map.target_edge),
                                         settings.max_triangles)
                 : object;

  const CellCloud cloud = flattenCells(field, fields, encoder, settings.weights);
  map.active_cells = cloud.centre.size();
  const auto neighbours = makeNeighbours(cloud);

  const std::size_t n = map.mesh.vertexCount();
  map.raw.assign(n, 0.f);
  map.attributes.assign(n, {});
  const int res = encoder.field_resolution;
  const auto& sensors = field.sensors();
  const float radius = static_cast<float>(map.radius);

  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n), [&](const auto& range) {
    std::vector<std::uint32_t> found;
    for (std::size_t v = range.begin(); v < range.end(); ++v) {
      const Vec3f& p = map.mesh.vertices[v];
      float r = radius;
      const std::int32_t s = field.find(p);
      if (s >= 0) {
        const float halfDiagonal = 0.5f * (sensors[s].extent() / static_cast<float>(res)).norm();
        r = std::max(r, halfDiagonal);
      }
      found.clear();
      neighbours(p, r, found);
      if (found.empty()) continue;
      double sum = 0.0;
      std::array<double, landscape::kAttributeCount> attr{};
      for (std::uint32_t c : found) {
        const double vol = cloud.volume[c];
        sum += vol * cloud.score[c];
        for (int a = 0; a < landscape::kAttributeCount; ++a) attr[a] += vol * cloud.mapped[c][a];
      }
      const double ball = 4.0 / 3.0 * std::numbers::pi * static_cast<double>(r) * r * r;
      // A coarse cell can hold more volume than the ball; the mean is still at most 1.
      map.raw[v] = static_cast<float>(std::min(1.0, sum / ball));
      for (int a = 0; a < landscape::kAttributeCount; ++a) {
        map.attributes[v][a] = static_cast<float>(std::min(1.0, attr[a] / ball));
      }
    }
  });

  // Normaliser: the raw value at rank (1 - f) among the salient (raw > 0) vertices, f the
  // saturate fraction; f = 0 is the maximum. nth_element on a copy: the result does not
  // depend on the order of equal values, so it is deterministic.
  std::vector<float> salient;
  for (float r : map.raw) {
    if (r > 0.f) salient.push_back(r);
  }
  map.normalizer = 0.f;
  if (!salient.empty()) {
    const auto k = static_cast<std::size_t>(
        std::floor((1.0 - settings.saturate_fraction) * static_cast<double>(salient.size() - 1)));
    std::nth_element(salient.begin(), salient.begin() + k, salient.end());
    map.normalizer = salient[k];
  }
  // A map that is zero everywhere says nothing about the object: the motion never came
  // within the radius of its surface (or no cell saw motion at all). Saying so beats
  // writing a blank PLY that reads as "nothing is salient".
  if (!(map.normalizer > 0.f)) {
    throw RuntimeFailure("saliency: no vertex of the object (" + std::to_string(n) +
                         " vertices) lies within " + std::to_string(map.radius) +
                         " m of a cell that saw motion (" + std::to_string(map.active_cells) +
                         " such cells): the interaction does not reach the object's surface");
  }
  map.saliency.assign(n, 0.f);
  for (std::size_t v = 0; v < n; ++v) map.saliency[v] = std::min(1.f, map.raw[v] / map.normalizer);
  return map;
}

bool within(const Vec3f& a, const Vec3f& b, float r) {
  return (a - b).squaredNorm() <= r * r;
}

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CellCloud>,
                                                   CellCloud, 3, std::uint32_t>;

std::uint64_t edgeKey(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

}  // namespace

void SaliencySettings::validate(const std::string& path) const {
  if (!std::isfinite(radius) || radius < 0.0) {
    throw ConfigError(path + "/radius must be >= 0 (0 = automatic), got " + std::to_string(radius));
  }
  if (!std::isfinite(target_edge)) {
    throw ConfigError(path + "/target_edge must be finite, got " + std::to_string(target_edge));
  }
  if (max_triangles == 0) throw ConfigError(path + "/max_triangles must be positive, got 0");
  if (!(saturate_fraction >= 0.0 && saturate_fraction < 1.0)) {
    throw ConfigError(path + "/saturate_fraction must be in [0, 1), got " +
                      std::to_string(saturate_fraction));
  }
  weights.validate(path + "/weights");
}

SaliencyMap computeSaliency(const TriangleMesh& object, const landscape::SensorField& field,
                            std::span<const landscape::SensorCellData> fields,
                            const landscape::EncoderSettings& encoder,
                            const SaliencySettings& settings) {
  struct Search {
    std::unique_ptr<KdTree> tree;
    const CellCloud* cloud;
    void operator()(const Vec3f& p, float r, std::vector<std::uint32_t>& out) const {
      if (cloud->centre.empty()) return;
      // The tree's distance test may round differently from ours: search a little wider
      // and decide membership with the same test as the brute-force reference.
      const float wide = r * 1.001f + 1e-7f;
      std::vector<std::pair<std::uint32_t, float>> matches;
      tree->radiusSearch(p.data(), wide * wide, matches, nanoflann::SearchParams(32, 0.f, false));
      for (const auto& m : matches) {
        if (within(cloud->centre[m.first], p, r)) out.push_back(m.first);
      }
      std::sort(out.begin(), out.end());
    }
  };
  return evaluate(object, field, fields, encoder, settings, [](const CellCloud& cloud) {
    return Search{std::make_unique<KdTree>(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16)),
                  &cloud};
  });
}

SaliencyMap computeSaliencyBruteForce(const TriangleMesh& object,
                                      const landscape::SensorField& field,
                                      std::span<const landscape::SensorCellData> fields,
                                      const landscape::EncoderSettings& encoder,
                                      const SaliencySettings& settings) {
  return evaluate(object, field, fields, encoder, settings, [](const CellCloud& cloud) {
    return [&cloud](const Vec3f& p, float r, std::vector<std::uint32_t>& out) {
      for (std::uint32_t c = 0; c < cloud.centre.size(); ++c) {
        if (within(cloud.centre[c], p, r)) out.push_back(c);
      }
    };
  });
}

TriangleMesh subdivideToEdgeLength(const TriangleMesh& mesh, float targetEdge,
                                   std::size_t maxTriangles) {
  if (!std::isfinite(targetEdge) || targetEdge <= 0.f) {
    throw ConfigError("subdivision target edge must be positive, got " +
                      std::to_string(targetEdge));
  }
  // By hand rather than OpenMesh's subdividers: those refine every face uniformly and need
  // a manifold half-edge mesh, while objects here are often triangle soups (the chair) and
  // only long edges should split.
  const float limit2 = targetEdge * targetEdge;
  TriangleMesh out = mesh;
  // Every pass halves each long edge; interior edges it creates are shorter than the longest
  // edge of their triangle, so the passes end. The cap only guards against a logic error.
  for (int pass = 0; pass < 200; ++pass) {
    auto longEdge = [&](std::uint32_t a, std::uint32_t b) {
      return (out.vertices[a] - out.vertices[b]).squaredNorm() > limit2;
    };
    std::size_t count = 0;
    bool any = false;
    for (const auto& t : out.triangles) {
      int k = 0;
      for (int e = 0; e < 3; ++e) k += longEdge(t[e], t[(e + 1) % 3]) ? 1 : 0;
      count += 1 + k;
      any = any || k > 0;
    }
    if (!any) return out;
    if (count > maxTriangles) {
      throw DataError("subdividing to edges <= " + std::to_string(targetEdge) +
                      " needs more than " + std::to_string(maxTriangles) +
                      " triangles; raise the target edge length or the triangle limit");
    }
    std::unordered_map<std::uint64_t, std::uint32_t> midpoints;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const auto [it, inserted] =
          midpoints.try_emplace(edgeKey(a, b), static_cast<std::uint32_t>(out.vertices.size()));
      if (inserted) {
        const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
        // Copy first: push_back may reallocate.
        const Vec3f m = 0.5f * (out.vertices[lo] + out.vertices[hi]);
        out.vertices.push_back(m);
      }
      return it->second;
    };
    std::vector<std::array<std::uint32_t, 3>> next;
    next.reserve(count);
    for (const auto& t : out.triangles) {
      std::array<bool, 3> split{};
      int k = 0;
      for (int e = 0; e < 3; ++e) {
        split[e] = longEdge(t[e], t[(e + 1) % 3]);
        k += split[e] ? 1 : 0;
      }
      if (k == 0) {
        next.push_back(t);
      } else if (k == 3) {
        const std::uint32_t mab = midpoint(t[0], t[1]), mbc = midpoint(t[1], t[2]),
                            mca = midpoint(t[2], t[0]);
        next.push_back({t[0], mab, mca});
        next.push_back({mab, t[1], mbc});
        next.push_back({mca, mbc, t[2]});
        next.push_back({mab, mbc, mca});
      } else if (k == 1) {
        const int e = split[0] ? 0 : (split[1] ? 1 : 2);
        const std::uint32_t a = t[e], b = t[(e + 1) % 3], c = t[(e + 2) % 3];
        const std::uint32_t m = midpoint(a, b);
        next.push_back({a, m, c});
        next.push_back({m, b, c});
      } else {
        // Rotate so that the unsplit edge is (c, a): ab and bc are split.
        const int j = !split[0] ? 0 : (!split[1] ? 1 : 2);
        const std::uint32_t c = t[j], a = t[(j + 1) % 3], b = t[(j + 2) % 3];
        const std::uint32_t m1 = midpoint(a, b), m2 = midpoint(b, c);
        next.push_back({m1, b, m2});
        const float d1 = (out.vertices[a] - out.vertices[m2]).squaredNorm();
        const float d2 = (out.vertices[m1] - out.vertices[c]).squaredNorm();
        if (d1 <= d2) {
          next.push_back({a, m1, m2});
          next.push_back({a, m2, c});
        } else {
          next.push_back({a, m1, c});
          next.push_back({m1, m2, c});
        }
      }
    }
    out.triangles = std::move(next);
  }
  throw DataError("subdivision to edges <= " + std::to_string(targetEdge) +
                  " did not converge in 200 passes");
}

std::array<std::uint8_t, 3> viridis(float t) {
  // matplotlib's viridis sampled at 9 points (written out by hand: none of the project's
  // libraries ships a colour map); linear interpolation between them is within a few
  // levels of the full 256-entry table.
  static constexpr std::array<std::array<float, 3>, 9> kTable{{{68, 1, 84},
                                                               {71, 44, 122},
                                                               {59, 82, 139},
                                                               {44, 114, 142},
                                                               {33, 145, 140},
                                                               {39, 173, 129},
                                                               {92, 200, 99},
                                                               {170, 220, 50},
                                                               {253, 231, 37}}};
  if (!(t > 0.f)) t = 0.f;  // also NaN
  if (t > 1.f) t = 1.f;
  const float x = t * 8.f;
  const int i = std::min(7, static_cast<int>(x));
  const float f = x - static_cast<float>(i);
  std::array<std::uint8_t, 3> rgb{};
  for (int c = 0; c < 3; ++c) {
    rgb[c] = static_cast<std::uint8_t>(
        std::lround(kTable[i][c] + f * (kTable[i + 1][c] - kTable[i][c])));
  }
  return rgb;
}

void writeSaliencyPly(const std::filesystem::path& path, const SaliencyMap& map) {
  std::vector<std::array<std::uint8_t, 3>> colors(map.saliency.size());
  for (std::size_t v = 0; v < colors.size(); ++v) colors[v] = viridis(map.saliency[v]);
  savePly(path, map.mesh, map.saliency, colors, "saliency");
}

void writeSaliencyVtk(const std::filesystem::path& path, const SaliencyMap& map) {
  std::vector<vtk::Field> fields;
  fields.push_back({"saliency", 1, map.saliency});
  fields.push_back({"raw", 1, map.raw});
  for (int a = 0; a < landscape::kAttributeCount; ++a) {
    vtk::Field f{
        "m_" + std::string(landscape::attributeName(static_cast<landscape::Attribute>(a))), 1, {}};
    f.values.reserve(map.attributes.size());
    for (const auto& row : map.attributes) f.values.push_back(row[a]);
    fields.push_back(std::move(f));
  }
  vtk::writeMesh(path, map.mesh, fields);
}

}  // namespace il::analysis
