#include "il/drivers/motion_sampling.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

#include "il/core/error.h"
#include "il/core/random.h"
#include "il/drivers/local_feature_size.h"

namespace il::drivers {

namespace {

// Salts of the independent random streams derived from MotionSamplingSettings::seed.
constexpr std::uint64_t kSaltCandidates = 1;
constexpr std::uint64_t kSaltVertexSubset = 2;
constexpr std::uint64_t kSaltFirstPick = 3;
constexpr std::uint64_t kSaltLfsSubset = 4;

/// Auto candidate count: at least this many candidates per particle. Farthest point sampling
/// can only be as even as its candidates; 10 per particle keeps the candidate spacing about
/// sqrt(10) ~ 3x finer than the particle spacing of a uniform sampling.
constexpr std::size_t kCandidatesPerParticle = 10;

/// lfs floor as a fraction of the uniform particle spacing sqrt(area / particle_count). At a
/// sharp edge the true lfs goes to 0 (the medial axis reaches the edge), which with
/// rho = 1/lfs^2 would pile every particle onto edges; the paper likewise ignores "edges
/// smaller than a certain threshold". Features thinner than this share one density.
constexpr double kLfsFloorFraction = 0.5;

/// Shrinking balls are computed on a random subset of this many candidates per particle
/// (LocalFeatureSizeOptions::max_ball_points), the others take their nearest subset point's
/// lfs. Its spacing, sqrt(area / (4 N)) = 0.5 sqrt(area / N), equals the lfs floor
/// (kLfsFloorFraction): lfs is resolved down to the finest value the sampling distinguishes.
/// Measured on the 50k bumpy sphere of the benchmark: 8,000 ball points give the median lfs within
/// 2 % of all 50k points at about a tenth of the time.
constexpr std::size_t kBallPointsPerParticle = 4;

/// Triangles meeting at a vertex at more than this angle are not smoothed across (a crease,
/// like a box edge); below it they are one smooth surface (a tessellated sphere's facets).
constexpr float kCreaseDegrees = 45.f;

/// Candidates per block of farthestPointSampling()'s pruning, and blocks per TBB task.
constexpr std::size_t kBlock = 128;
constexpr std::size_t kBlocksPerTask = 32;

/// Squared bilateral distance between a candidate (x, rho) and a picked point. One function
/// for the fast path and the brute-force reference, so both compute bit-identical values.
/// Squared so that no sqrt is needed: the order of D^2 is the order of D.
inline float bilateralDistance2(float dx, float dy, float dz, float rhoS, float rhoP) {
  const float d2 = dx * dx + dy * dy + dz * dz;
  const float w = 0.5f * (rhoS + rhoP);
  return d2 * (w * w);
}

struct Best {
  float value = -1.f;
  std::uint32_t index = std::numeric_limits<std::uint32_t>::max();
};

/// Larger value wins, ties go to the lower index: a total order, so the reduction gives the
/// same answer for any split of the range (thread-count independent).
inline Best better(const Best& a, const Best& b) {
  if (a.value > b.value) return a;
  if (b.value > a.value) return b;
  return a.index < b.index ? a : b;
}

/// Interior angles of triangle t at its corners, radians (zeros for a degenerate one).
/// Normals are angle-weighted (Thuermer & Wuethrich 1998): unlike area weights they do not
/// depend on how a surface is split into triangles, which matters at the skinny fans of a UV
/// sphere's poles where area weights tilt the normal by a degree and the shrinking ball,
/// being sensitive to normal error, then shrinks by 10 %.
std::array<float, 3> cornerAngles(const TriangleMesh& mesh, std::size_t t) {
  const auto& tri = mesh.triangles[t];
  std::array<float, 3> out{};
  for (int k = 0; k < 3; ++k) {
    const Vec3f& p = mesh.vertices[tri[k]];
    const Vec3f e1 = mesh.vertices[tri[(k + 1) % 3]] - p, e2 = mesh.vertices[tri[(k + 2) % 3]] - p;
    out[k] = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
  }
  return out;
}

/// Unit normal of vertex v: angle-weighted sum of its triangles' normals. When the sum nearly
/// cancels (a two-sided sheet in a soup, opposite windings) the largest triangle's normal is
/// used; lfs looks both ways, so the sign never matters.
struct VertexFrame {
  Vec3f normalSum = Vec3f::Zero();  // sum of angle * unit face normal
  float angleSum = 0.f;
  float largestArea = 0.f;
  Vec3f largestNormal = Vec3f::Zero();
  std::uint32_t triangle = 0;
  std::uint8_t corner = 0;
  bool used = false;
};

/// @brief Per-corner normals smoothed over the corner's vertex but not across creases.
///
/// A random surface point gets the barycentric blend of its triangle's corner normals (Phong
/// normals), so that on a tessellated smooth surface its normal is the smooth surface's and
/// the shrinking ball sees the curved surface, not the flat facet (whose polyhedral medial
/// axis reaches every facet edge). A triangle soup shares no vertices: face normals.
std::vector<std::array<Vec3f, 3>> creaseCornerNormals(const TriangleMesh& mesh) {
  const std::size_t nt = mesh.triangleCount(), nv = mesh.vertexCount();
  std::vector<Vec3f> unit(nt);
  std::vector<std::array<float, 3>> angles(nt);
  std::vector<std::uint32_t> offsets(nv + 1, 0);
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3f& a = mesh.vertices[tri[0]];
    const Vec3f cross = (mesh.vertices[tri[1]] - a).cross(mesh.vertices[tri[2]] - a);
    const float len = cross.norm();
    unit[t] = len > 0.f ? Vec3f(cross / len) : Vec3f::Zero();
    angles[t] = cornerAngles(mesh, t);
    if (len > 0.f)
      for (std::uint32_t v : tri) ++offsets[v + 1];
  }
  for (std::size_t v = 0; v < nv; ++v) offsets[v + 1] += offsets[v];
  // Vertex -> incident non-degenerate (triangle, corner) pairs (CSR), in triangle order.
  std::vector<std::pair<std::uint32_t, int>> incident(offsets[nv]);
  std::vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
  for (std::size_t t = 0; t < nt; ++t)
    if (unit[t] != Vec3f::Zero())
      for (int k = 0; k < 3; ++k)
        incident[fill[mesh.triangles[t][k]]++] = {static_cast<std::uint32_t>(t), k};

  const float creaseCos = std::cos(kCreaseDegrees * std::numbers::pi_v<float> / 180.f);
  std::vector<std::array<Vec3f, 3>> corners(nt);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt), [&](const auto& r) {
    for (std::size_t t = r.begin(); t != r.end(); ++t) {
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = mesh.triangles[t][k];
        Vec3f sum = Vec3f::Zero();
        for (std::uint32_t j = offsets[v]; j < offsets[v + 1]; ++j) {
          const auto [tj, kj] = incident[j];
          if (unit[tj].dot(unit[t]) >= creaseCos) sum += angles[tj][kj] * unit[tj];
        }
        const float len = sum.norm();
        corners[t][k] = len > 0.f ? Vec3f(sum / len) : unit[t];
      }
    }
  });
  return corners;
}

}  // namespace

void MotionSamplingSettings::validate(const std::string& path) const {
  if (particle_count == 0) throw ConfigError(path + "/particle_count: must be >= 1, got 0");
  if (particle_count > std::numeric_limits<std::uint32_t>::max())
    throw ConfigError(path + "/particle_count: must be < 2^32, got " +
                      std::to_string(particle_count));
  if (candidate_count != 0 && candidate_count < particle_count)
    throw ConfigError(path + "/candidate_count: must be 0 (auto) or >= particle_count (" +
                      std::to_string(particle_count) + "), got " + std::to_string(candidate_count));
  if (candidate_count > std::numeric_limits<std::uint32_t>::max())
    throw ConfigError(path + "/candidate_count: must be < 2^32, got " +
                      std::to_string(candidate_count));
}

namespace detail {

Candidates motionSamplingCandidates(const TriangleMesh& mesh,
                                    const MotionSamplingSettings& settings) {
  std::vector<VertexFrame> frames(mesh.vertexCount());
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Vec3f& a = mesh.vertices[tri[0]];
    const Vec3f cross = (mesh.vertices[tri[1]] - a).cross(mesh.vertices[tri[2]] - a);
    const float area2 = cross.norm();
    if (!(area2 > 0.f)) continue;  // degenerate: no normal, no area
    const std::array<float, 3> angles = cornerAngles(mesh, t);
    for (std::uint8_t k = 0; k < 3; ++k) {
      VertexFrame& f = frames[tri[k]];
      if (!f.used) {
        f.used = true;
        f.triangle = static_cast<std::uint32_t>(t);
        f.corner = k;
      }
      f.normalSum += angles[k] * (cross / area2);
      f.angleSum += angles[k];
      if (area2 > f.largestArea) {
        f.largestArea = area2;
        f.largestNormal = cross / area2;
      }
    }
  }
  std::vector<std::uint32_t> vertices;
  for (std::size_t v = 0; v < frames.size(); ++v)
    if (frames[v].used) vertices.push_back(static_cast<std::uint32_t>(v));

  std::size_t randomCount = 0;
  if (settings.candidate_count == 0) {
    const std::size_t wanted = kCandidatesPerParticle * settings.particle_count;
    randomCount = vertices.size() < wanted ? wanted - vertices.size() : 0;
  } else if (settings.candidate_count >= vertices.size()) {
    randomCount = settings.candidate_count - vertices.size();
  } else {
    // Seeded subset by a partial Fisher-Yates shuffle, kept in vertex order.
    Rng rng(Rng::mix(settings.seed, kSaltVertexSubset));
    for (std::size_t i = 0; i < settings.candidate_count; ++i)
      std::swap(vertices[i], vertices[i + rng.below(vertices.size() - i)]);
    vertices.resize(settings.candidate_count);
    std::sort(vertices.begin(), vertices.end());
  }

  Candidates c;
  c.samples.reserve(vertices.size() + randomCount);
  for (std::uint32_t v : vertices) {
    const VertexFrame& f = frames[v];
    SurfaceSample s;
    s.triangle = f.triangle;
    s.wa = f.corner == 0 ? 1.f : 0.f;
    s.wb = f.corner == 1 ? 1.f : 0.f;
    s.wc = f.corner == 2 ? 1.f : 0.f;
    c.samples.push_back(s);
    c.positions.push_back(mesh.vertices[v]);
    const float len = f.normalSum.norm();
    c.normals.push_back(len > 1e-3f * f.angleSum ? Vec3f(f.normalSum / len) : f.largestNormal);
  }
  if (randomCount > 0) {
    const std::vector<std::array<Vec3f, 3>> cornerNormals = creaseCornerNormals(mesh);
    AreaSampler sampler(mesh);
    Rng rng(Rng::mix(settings.seed, kSaltCandidates));
    for (std::size_t i = 0; i < randomCount; ++i) {
      const SurfaceSample s = sampler.sample(rng);
      c.samples.push_back(s);
      c.positions.push_back(s.position(mesh));
      const auto& corner = cornerNormals[s.triangle];
      const Vec3f n = s.wa * corner[0] + s.wb * corner[1] + s.wc * corner[2];
      const float len = n.norm();
      c.normals.push_back(len > 1e-3f ? Vec3f(n / len) : mesh.faceNormal(s.triangle));
    }
  }
  return c;
}

std::vector<float> bilateralDensity(const TriangleMesh& mesh, const Candidates& c,
                                    const MotionSamplingSettings& settings) {
  const std::size_t n = c.positions.size();
  std::vector<float> rho(n, 1.f);
  if (n == 0) return rho;
  LocalFeatureSizeOptions options;
  options.max_ball_points = kBallPointsPerParticle * settings.particle_count;
  options.seed = Rng::mix(settings.seed, kSaltLfsSubset);
  const std::vector<float> lfs = localFeatureSize(c.positions, c.normals, options);
  const double cap = *std::max_element(lfs.begin(), lfs.end());
  if (!(cap > 0.0)) return rho;  // every candidate coincides: no feature to weight
  const double floor =
      std::min(cap, kLfsFloorFraction *
                        std::sqrt(mesh.area() / static_cast<double>(settings.particle_count)));
  // rho = (cap / lfs)^2: the paper's 1/lfs^2 up to a constant factor, which leaves every
  // comparison unchanged and keeps values near 1 whatever the mesh's units.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const double l = std::clamp(static_cast<double>(lfs[i]), floor, cap);
      rho[i] = static_cast<float>((cap / l) * (cap / l));
    }
  });
  return rho;
}

std::vector<std::uint32_t> farthestPointSampling(const std::vector<Vec3f>& positions,
                                                 const std::vector<float>& rho, std::size_t count,
                                                 std::uint32_t first) {
  const std::size_t n = positions.size();
  std::vector<std::uint32_t> picks;
  if (n == 0 || count == 0) return picks;
  count = std::min(count, n);
  picks.reserve(count);

  // Candidates in Morton order (ties by index), cut into blocks of kBlock. After the first
  // picks a new pick can only lower the distances of candidates near it, so a block whose
  // lower bound (box distance to the pick, smallest rho in the block) is not below its
  // largest distance is skipped without touching its candidates. Late picks touch a few
  // blocks out of hundreds; that, not the O(n) pass, is what makes 2,000 picks cheap.
  Aabb box;
  for (const Vec3f& p : positions) box.extend(p);
  const Vec3f lo = box.min();
  const Vec3f scale = (1023.f / box.diagonal().array().max(1e-30f)).matrix();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> keyed(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Vec3f q = (positions[i] - lo).cwiseProduct(scale);
      std::uint32_t code = 0;
      const auto cell = [&](int a) {
        return static_cast<std::uint32_t>(std::clamp(q[a], 0.f, 1023.f));
      };
      const std::uint32_t cx = cell(0), cy = cell(1), cz = cell(2);
      for (int bit = 9; bit >= 0; --bit)
        code = (code << 3) | (((cx >> bit) & 1u) << 2) | (((cy >> bit) & 1u) << 1) |
               ((cz >> bit) & 1u);
      keyed[i] = {code, static_cast<std::uint32_t>(i)};
    }
  });
  std::sort(keyed.begin(), keyed.end());

  // Structure of arrays in Morton order so that the update loop vectorises.
  std::vector<float> xs(n), ys(n), zs(n), rs(n);
  std::vector<std::uint32_t> original(n);
  for (std::size_t j = 0; j < n; ++j) {
    const std::uint32_t i = keyed[j].second;
    original[j] = i;
    xs[j] = positions[i].x();
    ys[j] = positions[i].y();
    zs[j] = positions[i].z();
    rs[j] = rho[i];
  }
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  struct Block {
    Vec3f lo, hi;
    float rhoMin;
    Best best;  // largest distance in the block, lowest original index among equals
  };
  std::vector<Block> block(blocks);
  for (std::size_t b = 0; b < blocks; ++b) {
    Block& k = block[b];
    k.lo = Vec3f::Constant(std::numeric_limits<float>::infinity());
    k.hi = -k.lo;
    k.rhoMin = std::numeric_limits<float>::infinity();
    for (std::size_t j = b * kBlock; j < std::min(n, (b + 1) * kBlock); ++j) {
      k.lo = k.lo.cwiseMin(Vec3f(xs[j], ys[j], zs[j]));
      k.hi = k.hi.cwiseMax(Vec3f(xs[j], ys[j], zs[j]));
      k.rhoMin = std::min(k.rhoMin, rs[j]);
    }
    k.best = Best{std::numeric_limits<float>::infinity(), 0};
  }
  // Squared bilateral distance of each candidate (Morton order) to the picked set.
  std::vector<float> dist2(n, std::numeric_limits<float>::infinity());

  std::uint32_t pick = first;
  while (true) {
    picks.push_back(pick);
    if (picks.size() == count) break;
    const Vec3f p = positions[pick];
    const float pr = rho[pick];
    const Best best = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, blocks, kBlocksPerTask), Best{},
        [&](const tbb::blocked_range<std::size_t>& r, Best acc) {
          for (std::size_t b = r.begin(); b != r.end(); ++b) {
            Block& k = block[b];
            // Same operations as bilateralDistance2 on values that are each <= the block's
            // (rounding is monotone), so the bound is exact: no candidate can go below it.
            const Vec3f gap = (k.lo - p).cwiseMax(p - k.hi).cwiseMax(0.f);
            const float bound = bilateralDistance2(gap.x(), gap.y(), gap.z(), k.rhoMin, pr);
            if (bound >= k.best.value) {
              acc = better(acc, k.best);
              continue;
            }
            const std::size_t e = std::min(n, (b + 1) * kBlock);
            float blockMax = -1.f;
            float* d = dist2.data();
            for (std::size_t j = b * kBlock; j < e; ++j) {
              const float v =
                  bilateralDistance2(xs[j] - p.x(), ys[j] - p.y(), zs[j] - p.z(), rs[j], pr);
              const float m = std::min(d[j], v);
              d[j] = m;
              blockMax = std::max(blockMax, m);  // value only: vectorises
            }
            Best local{blockMax, std::numeric_limits<std::uint32_t>::max()};
            for (std::size_t j = b * kBlock; j < e; ++j)
              if (d[j] == blockMax) local.index = std::min(local.index, original[j]);
            k.best = local;
            acc = better(acc, local);
          }
          return acc;
        },
        better);
    if (!(best.value > 0.f)) break;  // every remaining candidate coincides with a pick
    pick = best.index;
  }
  return picks;
}

std::vector<std::uint32_t> farthestPointSamplingBruteForce(const std::vector<Vec3f>& positions,
                                                           const std::vector<float>& rho,
                                                           std::size_t count, std::uint32_t first) {
  const std::size_t n = positions.size();
  std::vector<std::uint32_t> picks;
  if (n == 0 || count == 0) return picks;
  count = std::min(count, n);
  picks.push_back(first);
  while (picks.size() < count) {
    Best best;
    for (std::size_t i = 0; i < n; ++i) {
      float d = std::numeric_limits<float>::infinity();
      for (std::uint32_t p : picks) {
        const Vec3f& a = positions[i];
        const Vec3f& b = positions[p];
        d = std::min(
            d, bilateralDistance2(a.x() - b.x(), a.y() - b.y(), a.z() - b.z(), rho[i], rho[p]));
      }
      best = better(best, Best{d, static_cast<std::uint32_t>(i)});
    }
    if (!(best.value > 0.f)) break;
    picks.push_back(best.index);
  }
  return picks;
}

}  // namespace detail

std::vector<SurfaceSample> sampleMotionParticles(const TriangleMesh& mesh,
                                                 const MotionSamplingSettings& settings) {
  settings.validate();
  mesh.validate("motion particle sampling");
  const detail::Candidates c = detail::motionSamplingCandidates(mesh, settings);
  const std::size_t n = c.positions.size();

  const std::vector<float> rho =
      settings.bilateral ? detail::bilateralDensity(mesh, c, settings) : std::vector<float>(n, 1.f);

  Rng rng(Rng::mix(settings.seed, kSaltFirstPick));
  const auto first = static_cast<std::uint32_t>(rng.below(n));
  const std::vector<std::uint32_t> picks =
      detail::farthestPointSampling(c.positions, rho, settings.particle_count, first);
  if (picks.size() < settings.particle_count)
    throw DataError("motion particle sampling: the mesh gives only " +
                    std::to_string(picks.size()) + " distinct candidate points, " +
                    std::to_string(settings.particle_count) + " particles requested");
  std::vector<SurfaceSample> out;
  out.reserve(picks.size());
  for (std::uint32_t i : picks) out.push_back(c.samples[i]);
  return out;
}

}  // namespace il::drivers
