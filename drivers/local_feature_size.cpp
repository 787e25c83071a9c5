#include "il/drivers/local_feature_size.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <nanoflann.hpp>
#include <numbers>
#include <numeric>

#include "il/core/error.h"
#include "il/core/random.h"

namespace il::drivers {

namespace {

/// nanoflann dataset adaptor over a caller-owned point vector (outlives the tree).
struct PointCloud {
  const std::vector<Vec3f>* points;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*points)[i][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointCloud>,
                                                   PointCloud, 3, std::uint32_t>;

/// Radius of the empty ball tangent at p whose centre lies along -dir (Ma et al. 2012, Alg. 1).
/// Arithmetic in double so that points exactly on the final sphere (a tessellated sphere's
/// vertices) are not judged "inside" by float rounding of the centre.
double shrinkBall(const KdTree& tree, const std::vector<Vec3f>& pts, const Vec3d& p,
                  const Vec3d& dir, double maxRadius, int maxIterations, double maxSeparationCos) {
  // Below this distance a point counts as p itself (duplicated vertices of a soup).
  const double coincident2 = (1e-6 * maxRadius) * (1e-6 * maxRadius);
  double r = maxRadius;
  for (int it = 0; it < maxIterations; ++it) {
    const Vec3d c = p - r * dir;
    const float query[3] = {static_cast<float>(c.x()), static_cast<float>(c.y()),
                            static_cast<float>(c.z())};
    std::uint32_t index = 0;
    float dist2f = 0.f;
    nanoflann::KNNResultSet<float, std::uint32_t> result(1);
    result.init(&index, &dist2f);
    // Only a point strictly inside the ball matters: bounding the search by the ball prunes
    // every kd-tree cell outside it.
    dist2f = static_cast<float>(r * r * (1.0 - 1e-6));
    tree.findNeighbors(result, query, nanoflann::SearchParams());
    if (result.size() == 0) break;  // the ball is empty
    const Vec3d q = pts[index].cast<double>();
    const Vec3d pq = p - q;
    const double pq2 = pq.squaredNorm();
    if (pq2 <= coincident2) break;  // the nearest point is p: the ball is empty
    // Relative slack: a point on the sphere up to rounding is not inside.
    if ((c - q).squaredNorm() >= r * r * (1.0 - 1e-6)) break;
    const double denom = 2.0 * dir.dot(pq);
    if (!(denom > 0.0)) break;  // q is not on the ball's side; only rounding gets here
    const double next = pq2 / denom;
    if (!(next < r)) break;
    const Vec3d cNext = p - next * dir;
    const double sepCos = (p - cNext).dot(q - cNext) / (next * (q - cNext).norm());
    if (sepCos > maxSeparationCos) break;  // q is p's neighbour across a facet: keep r
    r = next;
  }
  return r;
}

}  // namespace

void LocalFeatureSizeOptions::validate(const std::string& path) const {
  if (!std::isfinite(max_radius))
    throw ConfigError(path + "/max_radius: must be finite, got " + std::to_string(max_radius));
  if (!(min_separation_degrees >= 0.f && min_separation_degrees < 90.f))
    throw ConfigError(path + "/min_separation_degrees: must be in [0, 90), got " +
                      std::to_string(min_separation_degrees));
  if (max_iterations < 1)
    throw ConfigError(path + "/max_iterations: must be >= 1, got " +
                      std::to_string(max_iterations));
}

std::vector<float> localFeatureSize(const std::vector<Vec3f>& points,
                                    const std::vector<Vec3f>& normals,
                                    const LocalFeatureSizeOptions& options) {
  options.validate();
  if (points.size() != normals.size())
    throw DataError("localFeatureSize: " + std::to_string(points.size()) + " points but " +
                    std::to_string(normals.size()) + " normals");
  std::vector<float> lfs(points.size());
  if (points.empty()) return lfs;

  double maxRadius = options.max_radius;
  if (!(maxRadius > 0.0)) {
    Aabb box;
    for (const Vec3f& p : points) box.extend(p);
    maxRadius = box.diagonal().norm();
  }
  if (!(maxRadius > 0.0)) {  // a single point, or all points coincide: no feature at all
    std::fill(lfs.begin(), lfs.end(), 0.f);
    return lfs;
  }

  // The ball points: all, or a seeded random subset (partial Fisher-Yates), in index order.
  std::vector<std::uint32_t> subset;
  const bool subsample = options.max_ball_points > 0 && points.size() > options.max_ball_points;
  std::vector<Vec3f> subsetPoints;
  if (subsample) {
    std::vector<std::uint32_t> order(points.size());
    std::iota(order.begin(), order.end(), 0u);
    Rng rng(options.seed);
    for (std::size_t i = 0; i < options.max_ball_points; ++i)
      std::swap(order[i], order[i + rng.below(order.size() - i)]);
    order.resize(options.max_ball_points);
    std::sort(order.begin(), order.end());
    subset = std::move(order);
    subsetPoints.reserve(subset.size());
    for (std::uint32_t i : subset) subsetPoints.push_back(points[i]);
  }
  const std::vector<Vec3f>& ballPoints = subsample ? subsetPoints : points;
  const std::size_t ballCount = ballPoints.size();

  PointCloud cloud{&ballPoints};
  // Leaf size 10: nanoflann's default trade-off; only nearest-neighbour queries are made.
  KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();

  const double maxSeparationCos =
      std::cos(options.min_separation_degrees * std::numbers::pi / 180.0);
  std::vector<float> ballLfs(ballCount);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ballCount), [&](const auto& range) {
    for (std::size_t b = range.begin(); b != range.end(); ++b) {
      const std::size_t i = subsample ? subset[b] : b;
      const Vec3d n = normals[i].cast<double>();
      const double len = n.norm();
      if (!(len > 0.0)) {
        ballLfs[b] = static_cast<float>(maxRadius);
        continue;
      }
      const Vec3d dir = n / len;
      const Vec3d p = points[i].cast<double>();
      const double inner =
          shrinkBall(tree, ballPoints, p, dir, maxRadius, options.max_iterations, maxSeparationCos);
      const double outer = shrinkBall(tree, ballPoints, p, -dir, maxRadius, options.max_iterations,
                                      maxSeparationCos);
      ballLfs[b] = static_cast<float>(std::min(inner, outer));
    }
  });
  if (!subsample) return ballLfs;

  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size()), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      std::uint32_t index = 0;
      float dist2 = 0.f;
      nanoflann::KNNResultSet<float, std::uint32_t> result(1);
      result.init(&index, &dist2);
      tree.findNeighbors(result, points[i].data(), nanoflann::SearchParams());
      lfs[i] = ballLfs[index];
    }
  });
  return lfs;
}

}  // namespace il::drivers
