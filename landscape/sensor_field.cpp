#include "il/landscape/sensor_field.h"

#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <sstream>

#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/landscape/poisson_disk.h"

namespace il::landscape {

namespace detail {

/// @brief The accessor every lookup uses: unregistered, caching only the level-2 node.
///
/// Unregistered because the tree never changes after build, so the registry a safe
/// accessor joins (a locked concurrent-map insert per construction) buys nothing. Index
/// coordinates lie in [0, 2^12)^3, inside the root's single level-2 child, so caching that
/// node skips the root's map lookup on every call. The default three-level cache measured
/// 3x slower on scattered points: its hit-or-miss tests at the leaf and level-1 nodes are
/// unpredictable branches, and particles are only partly coherent.
using ConstAccessor = openvdb::tree::ValueAccessor1<const openvdb::Int32Tree, false, 2>;

constexpr int kMinDepth = 1;
constexpr int kMaxDepth = 12;

template <typename T>
std::string toString(T value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

/// @brief World point -> finest-level index cell, the single definition that the VDB
/// lookup, the octree build and the sensor boxes all derive from.
///
/// Inside means min <= p < max per axis (half-open U; NaN is outside). The index is
/// floor((p - min) / h) clamped to n - 1, so a point a rounding error below max still lands
/// in the last cell. The map is monotone in p, which lets `corner` find exact cell borders.
struct IndexMapping {
  Vec3f min, max, invCell;
  std::int32_t n = 1;  // cells per axis, 2^maxDepth

  IndexMapping() = default;
  IndexMapping(const Aabb& box, int maxDepth)
      : min(box.min()), max(box.max()), n(std::int32_t(1) << maxDepth) {
    for (int a = 0; a < 3; ++a) invCell[a] = float(double(n) / (double(max[a]) - double(min[a])));
  }

  /// Index along axis a, or -1 below U and n at or above its max face.
  std::int32_t axis(float p, int a) const {
    if (!(p >= min[a])) return -1;
    if (!(p < max[a])) return n;
    return std::min(std::int32_t((p - min[a]) * invCell[a]), n - 1);
  }

  bool toIndex(const Vec3f& p, openvdb::Coord& ijk) const {
    for (int a = 0; a < 3; ++a) {
      const std::int32_t i = axis(p[a], a);
      if (i < 0 || i >= n) return false;
      ijk[a] = i;
    }
    return true;
  }

  /// Smallest float p with axis(p, a) >= i: the world border between cells i-1 and i.
  /// Boxes built from these borders contain exactly the points `toIndex` maps into them,
  /// so the brute-force scan and the VDB lookup agree to the last bit. Found by bisection
  /// over the floats in order (stepping with nextafter can take ~1e9 steps near zero).
  float corner(std::int32_t i, int a) const {
    if (i <= 0) return min[a];
    if (i >= n) return max[a];
    std::int64_t lo = orderedKey(min[a]);  // axis < i
    std::int64_t hi = orderedKey(max[a]);  // axis >= i
    while (hi - lo > 1) {
      const std::int64_t mid = lo + (hi - lo) / 2;
      (axis(fromOrderedKey(mid), a) >= i ? hi : lo) = mid;
    }
    return fromOrderedKey(hi);
  }

  /// Integer key that orders floats like their values (-0 just below +0).
  static std::int64_t orderedKey(float f) {
    const auto bits = std::bit_cast<std::uint32_t>(f);
    return bits & 0x80000000u ? -std::int64_t(bits & 0x7FFFFFFFu) - 1 : std::int64_t(bits);
  }
  static float fromOrderedKey(std::int64_t key) {
    return key >= 0 ? std::bit_cast<float>(std::uint32_t(key))
                    : std::bit_cast<float>(std::uint32_t(-(key + 1)) | 0x80000000u);
  }
};

/// @brief Recursive octree subdivision over samples given as finest-level index cells.
///
/// A sample within 5 % of a finest cell of a split plane counts for the children on both
/// sides of it, not only for the one that holds it. With the paper's rule alone (split
/// while a cell holds more than one sample) a surface lying on a split plane, as flat faces
/// at round coordinates do, refines only the side its samples round to, and the other side
/// keeps coarse sensors right at the surface (sit_chair's seat: 64 sensors with motion at
/// margin 0.6 against 204 at 0.55; now 205-231 for margins 0.55-0.7). The reach is kept
/// small on purpose: surfaces that merely pass near a plane refine as in the paper (half a
/// finest cell gave 53 % more sensors on a sphere and moved the correspondence tests), and
/// only (nearly) coplanar ones change (+2 % sensors on the sphere, +19 % on the chair).
/// `Sensor::samples` still counts only the samples inside the sensor.
///
/// Leaves are emitted depth first, children in z-y-x bit order (child = x | y<<1 | z<<2),
/// so the sensor order depends only on the samples.
class OctreeBuilder {
 public:
  /// One entry per sample: its finest cell, and its position in index units (the cell's
  /// coordinates plus the fraction within it).
  struct Entry {
    Vec3i cell;
    Eigen::Vector3d at;
  };

  OctreeBuilder(const IndexMapping& mapping, int maxDepth, std::vector<Entry> samples)
      : maxDepth_(maxDepth) {
    for (int a = 0; a < 3; ++a) {
      corners_[a].resize(std::size_t(mapping.n) + 1);
      for (std::int32_t i = 0; i <= mapping.n; ++i)
        corners_[a][std::size_t(i)] = mapping.corner(i, a);
    }
    levels_.resize(std::size_t(maxDepth) + 1);
    levels_[0] = std::move(samples);
  }

  std::vector<Sensor> run() {
    split(Vec3i::Zero(), 0, 0, levels_[0].size());
    return std::move(sensors_);
  }

 private:
  // The samples counting for the node at `level` are levels_[level][first, last); its
  // children's go to the end of levels_[level + 1] (a sample near a split plane goes to
  // the children on both sides).
  void split(const Vec3i& origin, int level, std::size_t first, std::size_t last) {
    const std::int32_t size = std::int32_t(1) << (maxDepth_ - level);
    const std::vector<Entry>& mine = levels_[std::size_t(level)];
    if (last - first <= 1 || level == maxDepth_) {
      Sensor s;
      s.origin = origin;
      s.cells = size;
      s.level = level;
      s.samples = 0;
      for (std::size_t k = first; k < last; ++k)
        s.samples += ((mine[k].cell.array() >= origin.array()).all() &&
                      (mine[k].cell.array() < (origin.array() + size)).all());
      Vec3f lo, hi;
      for (int a = 0; a < 3; ++a) {
        lo[a] = corners_[a][std::size_t(origin[a])];
        hi[a] = corners_[a][std::size_t(origin[a] + size)];
      }
      s.box = Aabb(lo, hi);
      sensors_.push_back(s);
      return;
    }
    const std::int32_t half = size / 2;
    std::vector<Entry>& next = levels_[std::size_t(level) + 1];
    const std::size_t base = next.size();
    // Per child, the samples that reach it, in input order (stable: the sensor order
    // depends only on the samples).
    std::array<std::size_t, 9> begin{};
    for (int c = 0; c < 8; ++c) {
      begin[std::size_t(c)] = next.size();
      for (std::size_t k = first; k < last; ++k) {
        const Entry& e = mine[k];
        bool reaches = true;
        for (int a = 0; a < 3 && reaches; ++a) {
          const std::int32_t mid = origin[a] + half;
          reaches = ((c >> a) & 1) ? e.cell[a] >= mid || e.at[a] + kPlaneReach >= mid
                                   : e.cell[a] < mid || e.at[a] - kPlaneReach < mid;
        }
        if (reaches) next.push_back(e);
      }
    }
    begin[8] = next.size();
    for (int c = 0; c < 8; ++c) {
      const Vec3i childOrigin = origin + half * Vec3i(c & 1, (c >> 1) & 1, (c >> 2) & 1);
      split(childOrigin, level + 1, begin[std::size_t(c)], begin[std::size_t(c) + 1]);
    }
    next.resize(base);  // the children are done; their samples are not needed any more
  }

  static constexpr double kPlaneReach = 0.05;  // finest cells, see the class comment
  int maxDepth_;
  std::vector<std::vector<Entry>> levels_;
  std::array<std::vector<float>, 3> corners_;
  std::vector<Sensor> sensors_;
};

/// Grid whose voxel (i,j,k) is the finest cell [min + i h, min + (i+1) h); OpenVDB puts
/// voxel centres at integer index coordinates, hence the half-cell shift.
openvdb::math::Transform::Ptr worldFromIndex(const Aabb& box, int maxDepth) {
  const double n = double(std::int32_t(1) << maxDepth);
  openvdb::Vec3d scale, translate;
  for (int a = 0; a < 3; ++a) {
    scale[a] = (double(box.max()[a]) - double(box.min()[a])) / n;
    translate[a] = double(box.min()[a]) + 0.5 * scale[a];
  }
  return std::make_shared<openvdb::math::Transform>(
      std::make_shared<openvdb::math::ScaleTranslateMap>(scale, translate));
}

void checkMaxDepth(int maxDepth, const std::string& field) {
  if (maxDepth < kMinDepth || maxDepth > kMaxDepth) {
    throw ConfigError(field + " must be in [" + toString(kMinDepth) + ", " + toString(kMaxDepth) +
                      "], got " + toString(maxDepth));
  }
}

}  // namespace detail

void SensorSettings::validate(const std::string& path) const {
  if (!(sample_distance > 0.f) || !std::isfinite(sample_distance)) {
    throw ConfigError(path + "/sample_distance must be positive and finite, got " +
                      detail::toString(sample_distance));
  }
  detail::checkMaxDepth(max_depth, path + "/max_depth");
  if (!(darts_per_sample > 0.f) || !std::isfinite(darts_per_sample)) {
    throw ConfigError(path + "/darts_per_sample must be positive and finite, got " +
                      detail::toString(darts_per_sample));
  }
}

float Sensor::size() const {
  return std::cbrt(extent().prod());
}

struct SensorField::Impl {
  InteractionSpace space;
  int maxDepth = 1;
  double sampleDistance = 0.0;
  std::vector<Sensor> sensors;
  std::vector<Vec3f> samples;
  std::size_t droppedSamples = 0;
  detail::IndexMapping mapping;
  openvdb::Int32Grid::Ptr grid;
};

SensorField::SensorField() : impl_(std::make_unique<Impl>()) {}
SensorField::~SensorField() = default;
SensorField::SensorField(SensorField&&) noexcept = default;
SensorField& SensorField::operator=(SensorField&&) noexcept = default;

SensorField SensorField::build(const TriangleMesh& object, const InteractionSpace& space,
                               const SensorSettings& settings, std::uint64_t seed) {
  settings.validate();
  space.validate();
  SensorField field = fromSamples(
      poissonDiskSamples(object, settings.sample_distance, settings.darts_per_sample, seed), space,
      settings.max_depth);
  field.impl_->sampleDistance = settings.sample_distance;
  return field;
}

SensorField SensorField::fromSamples(std::vector<Vec3f> samples, const InteractionSpace& space,
                                     int maxDepth) {
  space.validate();
  detail::checkMaxDepth(maxDepth, "SensorField::fromSamples maxDepth");

  SensorField field;
  Impl& impl = *field.impl_;
  impl.space = space;
  impl.maxDepth = maxDepth;
  impl.mapping = detail::IndexMapping(space.box, maxDepth);

  std::vector<detail::OctreeBuilder::Entry> entries;
  entries.reserve(samples.size());
  std::size_t kept = 0;
  for (const Vec3f& p : samples) {
    openvdb::Coord ijk;
    if (!impl.mapping.toIndex(p, ijk)) continue;
    const Eigen::Vector3d at = (p.cast<double>() - impl.mapping.min.cast<double>())
                                   .cwiseProduct(impl.mapping.invCell.cast<double>());
    entries.push_back({Vec3i(ijk.x(), ijk.y(), ijk.z()), at});
    samples[kept++] = p;
  }
  impl.droppedSamples = samples.size() - kept;
  samples.resize(kept);
  impl.samples = std::move(samples);

  impl.sensors = detail::OctreeBuilder(impl.mapping, maxDepth, std::move(entries)).run();

  impl.grid = openvdb::Int32Grid::create(-1);
  impl.grid->setName("sensor_index");
  impl.grid->setTransform(detail::worldFromIndex(space.box, maxDepth));
  impl.grid->insertMeta("max_depth", openvdb::Int32Metadata(maxDepth));
  impl.grid->insertMeta("sensor_count", openvdb::Int64Metadata(std::int64_t(impl.sensors.size())));
  impl.grid->insertMeta("surface_samples", openvdb::Int64Metadata(std::int64_t(kept)));
  const Vec3f& uMin = space.box.min();
  const Vec3f& uMax = space.box.max();
  impl.grid->insertMeta("interaction_space_min",
                        openvdb::Vec3DMetadata(openvdb::Vec3d(uMin.x(), uMin.y(), uMin.z())));
  impl.grid->insertMeta("interaction_space_max",
                        openvdb::Vec3DMetadata(openvdb::Vec3d(uMax.x(), uMax.y(), uMax.z())));

  openvdb::Int32Tree& tree = impl.grid->tree();
  openvdb::tree::ValueAccessor<openvdb::Int32Tree, false> acc(tree);
  for (std::size_t s = 0; s < impl.sensors.size(); ++s) {
    const Sensor& sensor = impl.sensors[s];
    const openvdb::Coord lo(sensor.origin.x(), sensor.origin.y(), sensor.origin.z());
    if (sensor.cells == 1) {
      // Finest cells are the common case near the surface; the accessor keeps the leaf hot.
      acc.setValueOn(lo, std::int32_t(s));
    } else {
      // Aligned power-of-two cells of >= 8 voxels become whole tiles, not voxels.
      tree.sparseFill(openvdb::CoordBBox(lo, lo.offsetBy(sensor.cells - 1)), std::int32_t(s), true);
      acc.clear();
    }
  }
  return field;
}

const std::vector<Sensor>& SensorField::sensors() const {
  return impl_->sensors;
}
const std::vector<Vec3f>& SensorField::surfaceSamples() const {
  return impl_->samples;
}
const InteractionSpace& SensorField::space() const {
  return impl_->space;
}
int SensorField::maxDepth() const {
  return impl_->maxDepth;
}
double SensorField::sampleDistance() const {
  return impl_->sampleDistance;
}
std::size_t SensorField::droppedSamples() const {
  return impl_->droppedSamples;
}

Vec3f SensorField::finestCellSize() const {
  return impl_->space.box.sizes() / float(std::int32_t(1) << impl_->maxDepth);
}

SensorIndexStats SensorField::indexStats() const {
  const openvdb::Int32Tree& tree = impl_->grid->tree();
  SensorIndexStats stats;
  stats.active_voxels = tree.activeLeafVoxelCount();
  stats.active_tiles = tree.activeTileCount();
  stats.leaf_nodes = tree.leafCount();
  stats.memory_bytes = tree.memUsage();
  return stats;
}

std::int32_t SensorField::find(const Vec3f& p) const {
  openvdb::Coord ijk;
  if (!impl_->mapping.toIndex(p, ijk)) return -1;
  detail::ConstAccessor acc(impl_->grid->constTree());
  return acc.getValue(ijk);
}

void SensorField::findAll(std::span<const Vec3f> points, std::span<std::int32_t> out) const {
  if (out.size() != points.size()) {
    throw DataError("SensorField::findAll: out has " + detail::toString(out.size()) +
                    " entries for " + detail::toString(points.size()) + " points");
  }
  const openvdb::Int32Tree& tree = impl_->grid->constTree();
  const Vec3f* in = points.data();
  std::int32_t* result = out.data();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 4096),
                    [&tree, in, result, this](const tbb::blocked_range<std::size_t>& range) {
                      // A local copy: stores to `result` could otherwise alias the mapping
                      // and force it to be reloaded for every point.
                      const detail::IndexMapping mapping = impl_->mapping;
                      detail::ConstAccessor acc(tree);
                      openvdb::Coord ijk;
                      for (std::size_t i = range.begin(); i != range.end(); ++i) {
                        result[i] = mapping.toIndex(in[i], ijk) ? acc.getValue(ijk) : -1;
                      }
                    });
}

std::int32_t SensorField::findBruteForce(const Vec3f& p) const {
  const std::vector<Sensor>& sensors = impl_->sensors;
  for (std::size_t s = 0; s < sensors.size(); ++s) {
    const Aabb& b = sensors[s].box;
    if ((p.array() >= b.min().array()).all() && (p.array() < b.max().array()).all()) {
      return std::int32_t(s);
    }
  }
  return -1;
}

void SensorField::writeVdb(const std::filesystem::path& path) const {
  // Registers grid and metadata types with the I/O layer; idempotent and thread-safe.
  openvdb::initialize();
  const openvdb::GridCPtrVec grids{impl_->grid};
  writeFileAtomically(path, [&](std::ostream& os) { openvdb::io::Stream(os).write(grids); });
}

}  // namespace il::landscape
