#include "il/sph/boundary.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "il/core/error.h"
#include "il/sph/neighbor_grid.h"

namespace il::sph {

namespace {

// Greedy merge of points closer than `minDist`, in input order (setup only, sequential).
class PointMerger {
 public:
  explicit PointMerger(float minDist) : d_(minDist), inv_(1.f / minDist) {}

  void offer(const Vec3f& p) {
    const Eigen::Vector3i c = (p * inv_).array().floor().cast<int>();
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (std::uint32_t k : it->second)
            if ((points_[k] - p).squaredNorm() < d_ * d_) return;
        }
    cells_[key(c)].push_back(static_cast<std::uint32_t>(points_.size()));
    points_.push_back(p);
  }
  std::vector<Vec3f> take() { return std::move(points_); }

 private:
  static std::uint64_t key(const Eigen::Vector3i& c) {
    return (std::uint64_t(std::uint32_t(c.x()) & 0x1fffff)) |
           (std::uint64_t(std::uint32_t(c.y()) & 0x1fffff) << 21) |
           (std::uint64_t(std::uint32_t(c.z()) & 0x1fffff) << 42);
  }
  float d_, inv_;
  std::vector<Vec3f> points_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

}  // namespace

TriangleMesh makeBoxMesh(const Aabb& box, bool flipWinding) {
  TriangleMesh m;
  const Vec3f lo = box.min(), hi = box.max();
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back(
        Vec3f(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z()));
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  if (flipWinding)
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
  return m;
}

std::vector<Vec3f> sampleBoundaryParticles(const TriangleMesh& mesh, float spacingMetres) {
  if (!(spacingMetres > 0.f) || !std::isfinite(spacingMetres))
    throw ConfigError("boundary sampling: spacing must be positive");
  const float s = spacingMetres;
  PointMerger merger(0.5f * s);
  // Vertices and edges first: they carry the sharp features (cup rims, box corners) that
  // must not be lost to merging with interior grid points.
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) merger.offer(mesh.vertices[t[k]]);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const Vec3f a = mesh.vertices[t[k]], b = mesh.vertices[t[(k + 1) % 3]];
      const int segs = std::max(1, int(std::ceil((b - a).norm() / s)));
      for (int i = 1; i < segs; ++i) merger.offer(a + (b - a) * (float(i) / float(segs)));
    }
  for (std::size_t ti = 0; ti < mesh.triangles.size(); ++ti) {
    const auto& t = mesh.triangles[ti];
    Vec3f p[3] = {mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]};
    const Vec3f n = (p[1] - p[0]).cross(p[2] - p[0]);
    if (n.norm() < 1e-12f) continue;
    int longest = 0;
    float best = -1.f;
    for (int k = 0; k < 3; ++k) {
      const float l = (p[(k + 1) % 3] - p[k]).squaredNorm();
      if (l > best) best = l, longest = k;
    }
    const Vec3f o = p[longest], e = p[(longest + 1) % 3] - o, apex = p[(longest + 2) % 3] - o;
    const Vec3f u = e.normalized();
    Vec3f w = apex - apex.dot(u) * u;
    const float height = w.norm();
    if (height < 1e-9f) continue;
    w /= height;
    const float len = e.norm(), apexU = apex.dot(u);
    // Rows parallel to the longest edge, starting one spacing inside it (the edge itself
    // is already sampled); each row spans the triangle's width at that height.
    for (int row = 1; row * s < height; ++row) {
      const float hgt = row * s, f = hgt / height;
      const float ua = f * apexU, ub = len + f * (apexU - len);
      const float lo = std::min(ua, ub), hi = std::max(ua, ub);
      const int first = int(std::ceil(lo / s + 1e-4f)), last = int(std::floor(hi / s - 1e-4f));
      for (int c = first; c <= last; ++c) merger.offer(o + u * (c * s) + w * hgt);
    }
  }
  return merger.take();
}

std::vector<float> computeBoundaryVolumes(std::span<const Vec3f> points, const Kernel& kernel) {
  NeighborGrid grid;
  grid.build(points, kernel.supportRadius());
  NeighborLists nl;
  grid.query(points, kernel.supportRadius(), nl, /*excludeSelf=*/true);
  std::vector<float> vol(points.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size()),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i) {
                        double sum = kernel.W0();
                        for (std::uint32_t j : nl.of(i))
                          sum += kernel.W((points[i] - points[j]).norm());
                        vol[i] = float(1.0 / sum);
                      }
                    });
  return vol;
}

BoundaryObject::BoundaryObject(std::string name, const TriangleMesh& meshInObject,
                               float spacingMetres, const Kernel& kernel, bool withParticles)
    : name_(std::move(name)), mesh_(meshInObject) {
  mesh_.validate("boundary '" + name_ + "'");
  surface_ = std::make_unique<SurfaceQuery>(mesh_);
  bounds_ = mesh_.bounds();
  if (!withParticles) return;
  local_ = sampleBoundaryParticles(mesh_, spacingMetres);
  volume_ = computeBoundaryVolumes(local_, kernel);
  triangle_.resize(local_.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, local_.size()),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t i = r.begin(); i != r.end(); ++i)
                        triangle_[i] = surface_->closest(local_[i]).triangle;
                    });
}

void BoundaryObject::setMotion(const Affine3f& worldFromObject,
                               const Vec3f& linearVelocityMetresPerSecond,
                               const Vec3f& angularVelocityRadiansPerSecond) {
  worldFromObject_ = worldFromObject;
  linear_ = linearVelocityMetresPerSecond;
  angular_ = angularVelocityRadiansPerSecond;
  moving_ =
      !worldFromObject_.isApprox(Affine3f::Identity()) || !linear_.isZero() || !angular_.isZero();
}

}  // namespace il::sph
