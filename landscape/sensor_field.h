#pragma once
/// @file
/// @brief Adaptive sensors: Poisson-disk surface samples, an octree over them, and an
/// OpenVDB index grid that maps a point to its sensor in O(1).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "il/core/mesh.h"
#include "il/landscape/interaction_space.h"

namespace il::landscape {

/// Parameters of sensor placement (scene key `landscape.sensors`).
struct SensorSettings {
  double sample_distance = 0.1;  ///< Poisson-disk minimum distance c, world units
  int max_depth = 8;             ///< deepest octree level (root = 0)
  /// Poisson-disk candidates drawn per expected sample (area / c^2). Dart throwing stops
  /// after this budget; 30 gives a near-maximal set.
  double darts_per_sample = 30.0;

  /// @throw ConfigError naming the field when a value is out of range.
  void validate(const std::string& path = "/landscape/sensors") const;
};

/// One cuboid sensor: a leaf of the octree.
struct Sensor {
  Aabb box;                  ///< world-space region, half-open [min, max)
  Vec3i origin;              ///< min corner in finest-level index coordinates
  std::int32_t cells = 1;    ///< edge length in finest-level cells, 2^(max_depth - level)
  std::int32_t level = 0;    ///< octree depth of the leaf
  std::int32_t samples = 0;  ///< surface samples inside (0 or 1 except at max_depth)

  Vec3f center() const { return box.center(); }
  Vec3f extent() const { return box.sizes(); }
  /// Edge length of the cube with the same volume; the paper's sensor size r.
  float size() const;
};

/// Size of the OpenVDB index (diagnostics: coarse cells should be tiles, not voxels).
struct SensorIndexStats {
  std::uint64_t active_voxels = 0;  ///< finest-level voxels stored in leaf nodes
  std::uint64_t active_tiles = 0;   ///< constant tiles standing for coarse cells
  std::uint64_t leaf_nodes = 0;
  std::uint64_t memory_bytes = 0;
};

/// @brief The sensors of one observed object.
///
/// Thread safety: immutable after build; every const member may be called concurrently.
class SensorField {
 public:
  /// @brief Poisson-disk samples the object's surface, builds the octree and the index.
  /// @throw ConfigError on bad settings or space; DataError on an unusable mesh.
  static SensorField build(const TriangleMesh& object, const InteractionSpace& space,
                           const SensorSettings& settings, std::uint64_t seed);
  /// @brief Builds the octree and index from given samples. Samples outside the space (or
  /// not finite) are dropped and counted in droppedSamples().
  /// @throw ConfigError on a bad space or maxDepth outside [1, 12].
  static SensorField fromSamples(std::vector<Vec3f> samples, const InteractionSpace& space,
                                 int maxDepth);

  ~SensorField();
  SensorField(SensorField&&) noexcept;
  SensorField& operator=(SensorField&&) noexcept;

  /// Every octree leaf, empty ones too, depth first with children in z-y-x bit order
  /// (child = x | y<<1 | z<<2); a sensor's index is its position here. The boxes tile U.
  const std::vector<Sensor>& sensors() const;
  /// Surface samples inside the interaction space (those outside are dropped).
  const std::vector<Vec3f>& surfaceSamples() const;
  /// Number of given samples that lay outside the interaction space and were dropped.
  std::size_t droppedSamples() const;
  const InteractionSpace& space() const;
  int maxDepth() const;
  /// Poisson-disk distance c the surface samples were drawn with (build), or 0 when the
  /// caller gave the samples (fromSamples). Recorded in every signature made from the field.
  double sampleDistance() const;
  /// World size of one finest-level index cell, per axis.
  Vec3f finestCellSize() const;

  /// Node and tile counts of the index grid.
  SensorIndexStats indexStats() const;

  /// Sensor index containing p, or -1 when p is outside the interaction space
  /// (half-open: min <= p < max per axis; NaN is outside).
  std::int32_t find(const Vec3f& p) const;
  /// Batched lookup, TBB-parallel: out[i] = find(points[i]). Each task uses its own VDB
  /// accessor. @throw DataError unless out.size() == points.size().
  void findAll(std::span<const Vec3f> points, std::span<std::int32_t> out) const;
  /// Reference lookup by scanning every sensor box: the paper's O(mn). Tests and benchmarks.
  std::int32_t findBruteForce(const Vec3f& p) const;

  /// @brief Writes the index as an OpenVDB Int32Grid named "sensor_index" (voxel = finest
  /// cell, background -1), atomically. Voxel (i,j,k) is centred in the world cell
  /// [min + i h, min + (i+1) h) per axis; grid metadata: max_depth, sensor_count,
  /// surface_samples, interaction_space_min/max.
  /// @throw IoError naming the file when it cannot be written.
  void writeVdb(const std::filesystem::path& path) const;

 private:
  SensorField();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace il::landscape
