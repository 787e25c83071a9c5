#include "il/core/mesh_probes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <utility>

#include "il/core/closest_point.h"
#include "il/core/error.h"
#include "il/core/surface_sampling.h"

namespace il {

namespace {

/// Welded vertex ids: vertices at exactly the same position share one.
std::vector<std::uint32_t> weldedIds(const TriangleMesh& mesh) {
  std::vector<std::uint32_t> order(mesh.vertices.size());
  std::iota(order.begin(), order.end(), 0u);
  const auto less = [&](std::uint32_t a, std::uint32_t b) {
    const Vec3f &p = mesh.vertices[a], &q = mesh.vertices[b];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    if (p.z() != q.z()) return p.z() < q.z();
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<std::uint32_t> id(mesh.vertices.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    const bool same = k > 0 && mesh.vertices[order[k]] == mesh.vertices[order[k - 1]];
    id[order[k]] = same ? id[order[k - 1]] : order[k];
  }
  return id;
}

/// Every directed edge once and its reverse once (degenerate triangles left out).
bool closedSurface(const TriangleMesh& part) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const auto& t : part.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  if (directed.empty()) return false;
  for (const auto& [e, n] : directed) {
    if (n != 1) return false;
    const auto reverse = directed.find({e.second, e.first});
    if (reverse == directed.end() || reverse->second != 1) return false;
  }
  return true;
}

}  // namespace

std::vector<TriangleMesh> connectedParts(const TriangleMesh& mesh) {
  const std::vector<std::uint32_t> id = weldedIds(mesh);
  std::vector<std::uint32_t> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0u);
  const auto find = [&](std::uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const auto& t : mesh.triangles) {
    parent[find(id[t[1]])] = find(id[t[0]]);
    parent[find(id[t[2]])] = find(id[t[0]]);
  }
  std::vector<TriangleMesh> parts;
  std::map<std::uint32_t, std::size_t> partOfRoot;
  std::vector<std::map<std::uint32_t, std::uint32_t>> local;
  for (const auto& t : mesh.triangles) {
    const std::uint32_t root = find(id[t[0]]);
    const auto [it, added] = partOfRoot.emplace(root, parts.size());
    if (added) {
      parts.emplace_back();
      local.emplace_back();
    }
    TriangleMesh& part = parts[it->second];
    std::array<std::uint32_t, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      const auto [v, fresh] =
          local[it->second].emplace(id[t[k]], std::uint32_t(part.vertices.size()));
      if (fresh) part.vertices.push_back(mesh.vertices[t[k]]);
      tri[k] = v->second;
    }
    part.triangles.push_back(tri);
  }
  return parts;
}

std::optional<Opening> findOpening(const TriangleMesh& mesh, int resolution) {
  const Aabb box = mesh.bounds();
  if (box.isEmpty() || resolution < 4) return std::nullopt;
  const double height = double(box.sizes().z());
  const double extent = double(std::max(box.sizes().x(), box.sizes().y()));
  if (!(height > 0) || !(extent > 0)) return std::nullopt;
  const double cell = extent / resolution;
  // One cell of floor all round, so that the flood starts outside the object.
  const int nx = int(std::ceil(double(box.sizes().x()) / cell)) + 2;
  const int ny = int(std::ceil(double(box.sizes().y()) / cell)) + 2;
  const double x0 = double(box.min().x()) - cell, y0 = double(box.min().y()) - cell;
  const double floorZ = double(box.min().z());
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  std::vector<double> surface(std::size_t(nx) * std::size_t(ny), kNone);
  const auto at = [&](int i, int j) { return std::size_t(j) * std::size_t(nx) + std::size_t(i); };
  const auto raise = [&](double x, double y, double z) {
    const int i = std::clamp(int(std::floor((x - x0) / cell)), 0, nx - 1);
    const int j = std::clamp(int(std::floor((y - y0) / cell)), 0, ny - 1);
    double& s = surface[at(i, j)];
    s = std::max(s, z);
  };
  for (const auto& t : mesh.triangles) {
    const Vec3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                c = mesh.vertices[t[2]].cast<double>();
    // Edges, sampled at half a cell: walls seen edge-on cover the cells they stand in.
    for (const auto& [p, q] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
      const double len = std::hypot(q.x() - p.x(), q.y() - p.y());
      const int steps = std::max(1, int(std::ceil(2.0 * len / cell)));
      for (int s = 0; s <= steps; ++s) {
        const Vec3d r = p + (double(s) / steps) * (q - p);
        raise(r.x(), r.y(), r.z());
      }
    }
    // Interior, at the cell centres it covers (barycentric coordinates in x/y).
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (std::abs(det) < 1e-18) continue;
    const int i0 = std::max(0, int(std::floor((std::min({a.x(), b.x(), c.x()}) - x0) / cell)));
    const int i1 = std::min(nx - 1, int(std::floor((std::max({a.x(), b.x(), c.x()}) - x0) / cell)));
    const int j0 = std::max(0, int(std::floor((std::min({a.y(), b.y(), c.y()}) - y0) / cell)));
    const int j1 = std::min(ny - 1, int(std::floor((std::max({a.y(), b.y(), c.y()}) - y0) / cell)));
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const double x = x0 + (i + 0.5) * cell, y = y0 + (j + 0.5) * cell;
        const double u = ((x - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (y - a.y())) / det;
        const double v = ((b.x() - a.x()) * (y - a.y()) - (x - a.x()) * (b.y() - a.y())) / det;
        if (u < 0 || v < 0 || u + v > 1) continue;
        double& s = surface[at(i, j)];
        s = std::max(s, a.z() + u * (b.z() - a.z()) + v * (c.z() - a.z()));
      }
    }
  }
  for (double& s : surface) s = std::max(s, floorZ);

  // Priority flood from the border: each cell's water level is the lowest level at which
  // water from it can reach the border.
  std::vector<double> level(surface.size());
  std::vector<char> done(surface.size(), 0);
  using Entry = std::pair<double, std::size_t>;  // (level, cell): ties by cell, deterministic
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (i != 0 && j != 0 && i != nx - 1 && j != ny - 1) continue;
      level[at(i, j)] = surface[at(i, j)];
      done[at(i, j)] = 1;
      open.push({level[at(i, j)], at(i, j)});
    }
  }
  while (!open.empty()) {
    const auto [l, c] = open.top();
    open.pop();
    const int i = int(c % std::size_t(nx)), j = int(c / std::size_t(nx));
    for (const auto& [di, dj] :
         {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
      const int a = i + di, b = j + dj;
      if (a < 0 || b < 0 || a >= nx || b >= ny || done[at(a, b)]) continue;
      const std::size_t n = at(a, b);
      done[n] = 1;
      level[n] = std::max(surface[n], l);
      open.push({level[n], n});
    }
  }

  // The largest 4-connected group of cells under standing water.
  const double minDepth = 0.05 * height;
  std::vector<int> group(surface.size(), -1);
  Opening best;
  std::size_t bestCells = 0;
  for (std::size_t start = 0; start < surface.size(); ++start) {
    if (group[start] >= 0 || level[start] - surface[start] <= minDepth) continue;
    std::vector<std::size_t> stack{start};
    group[start] = int(start);
    std::size_t cells = 0;
    double sx = 0, sy = 0, deepest = 0;
    while (!stack.empty()) {
      const std::size_t c = stack.back();
      stack.pop_back();
      const int i = int(c % std::size_t(nx)), j = int(c / std::size_t(nx));
      ++cells;
      sx += x0 + (i + 0.5) * cell;
      sy += y0 + (j + 0.5) * cell;
      deepest = std::max(deepest, level[c] - surface[c]);
      for (const auto& [di, dj] :
           {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        const int a = i + di, b = j + dj;
        if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
        const std::size_t n = at(a, b);
        if (group[n] >= 0 || level[n] - surface[n] <= minDepth) continue;
        group[n] = int(start);
        stack.push_back(n);
      }
    }
    if (cells > bestCells) {
      bestCells = cells;
      best = {sx / double(cells), sy / double(cells), double(cells) * cell * cell, deepest};
    }
  }
  if (bestCells == 0) return std::nullopt;
  return best;
}

ThinWalls measureThinWalls(const TriangleMesh& mesh, double thickness, std::size_t samples,
                           std::uint64_t seed) {
  if (!(thickness > 0) || !std::isfinite(thickness)) {
    throw DataError("thin-wall check: the thickness " + std::to_string(thickness) +
                    " is not positive and finite");
  }
  // The closed parts, each with its own closest-point query (a probe must find the
  // opposite face of its own wall, not a part that overlaps it) and its winding.
  struct Part {
    TriangleMesh mesh;
    float outward;  // +1 when wound outwards, -1 inwards
    std::unique_ptr<SurfaceQuery> query;
  };
  std::vector<Part> parts;
  TriangleMesh closed;
  std::vector<std::uint32_t> partOfTriangle;
  for (TriangleMesh& p : connectedParts(mesh)) {
    if (!closedSurface(p) || p.area() <= 0) continue;
    const double volume = p.signedVolume();
    if (volume == 0) continue;
    closed.append(p);
    partOfTriangle.insert(partOfTriangle.end(), p.triangles.size(), std::uint32_t(parts.size()));
    auto query = std::make_unique<SurfaceQuery>(p);
    parts.push_back({std::move(p), volume > 0 ? 1.f : -1.f, std::move(query)});
  }
  ThinWalls out;
  if (parts.empty() || samples == 0) return out;
  out.checked_area = closed.area();
  const AreaSampler sampler(closed);
  Rng rng(seed);
  std::vector<double> thin;
  for (std::size_t s = 0; s < samples; ++s) {
    const SurfaceSample sample = sampler.sample(rng);
    const Part& part = parts[partOfTriangle[sample.triangle]];
    const Vec3f p = sample.position(closed);
    const Vec3f inward = -part.outward * closed.faceNormal(sample.triangle);
    // Is the nearest face, probed at depth d, one facing against this point's face?
    const auto opposite = [&](double d) {
      const SurfacePoint c = part.query->closest(p + float(d) * inward);
      return part.outward * part.mesh.faceNormal(c.triangle).dot(-inward) < -0.5f;
    };
    double hi = 0.5 * thickness;
    if (!opposite(hi)) continue;
    double lo = 0;
    for (int k = 0; k < 10; ++k) {
      const double mid = 0.5 * (lo + hi);
      (opposite(mid) ? hi : lo) = mid;
    }
    thin.push_back(lo + hi);  // T = 2 d at the switch
  }
  out.thin_fraction = double(thin.size()) / double(samples);
  out.thin_area = out.thin_fraction * out.checked_area;
  if (!thin.empty()) {
    std::nth_element(thin.begin(), thin.begin() + thin.size() / 2, thin.end());
    out.median_thin_thickness = thin[thin.size() / 2];
  }
  return out;
}

}  // namespace il
