#pragma once
/// @file
/// @brief Several motion drivers moved together and seen as one.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "il/drivers/motion_driver.h"

namespace il::drivers {

/// @brief Advances every child by the same step and concatenates their particles.
///
/// The view holds child 0's particles, then child 1's, and so on, copied into the
/// composite's own buffers once per advance (the children's views are separate arrays, and
/// one memory-bound copy per capture step is cheap next to tracking). Child k's particle
/// id `i` becomes `(k << 48) | i`, so ids of different children never collide; a child id
/// of 2^48 or more cannot be encoded and is a RuntimeFailure. At most 2^16 children.
///
/// Every child is advanced on every step, finished or not, so that all clocks agree.
/// finished() is true when every child is finished; an empty composite is finished.
class CompositeDriver : public MotionDriver {
 public:
  /// Bits of a composite id that hold the child's own id.
  static constexpr int kChildIdBits = 48;
  /// Largest number of children (the index must fit above the child id bits).
  static constexpr std::size_t kMaxChildren = std::size_t{1} << (64 - kChildIdBits);

  CompositeDriver() = default;

  /// @brief Appends a child; its particles join the view at once.
  /// @param child a driver whose clock equals this composite's (fresh drivers start at 0).
  /// @throw ConfigError when `child` is null, its time differs from timeSeconds(), or
  ///        there are already kMaxChildren children.
  /// @throw RuntimeFailure naming the child when one of its ids is 2^48 or more (the child
  ///        is then not added).
  void add(std::unique_ptr<MotionDriver> child);

  /// Number of children.
  std::size_t size() const { return children_.size(); }
  /// Child `index` (< size()).
  MotionDriver& child(std::size_t index) { return *children_.at(index); }
  const MotionDriver& child(std::size_t index) const { return *children_.at(index); }

  ParticleView particles() const override { return {ids_, positions_, velocities_}; }
  bool finished() const override;
  std::string kind() const override { return "composite"; }

  /// Composite id of child `childIndex`'s particle `childId` (< 2^48).
  static ParticleId encodeId(std::size_t childIndex, ParticleId childId) {
    return (static_cast<ParticleId>(childIndex) << kChildIdBits) | childId;
  }
  /// Index of the child a composite id belongs to.
  static std::size_t childIndexOf(ParticleId id) {
    return static_cast<std::size_t>(id >> kChildIdBits);
  }
  /// The child's own id inside a composite id.
  static ParticleId childIdOf(ParticleId id) { return id & ((ParticleId{1} << kChildIdBits) - 1); }

 protected:
  /// @throw RuntimeFailure naming the child and time when a child id is too large or a
  ///        child's view is inconsistent; errors of a child propagate.
  void onAdvance(double dtSeconds) override;

 private:
  /// Checks that child `index`'s view can be encoded; throws RuntimeFailure if not.
  void checkChild(std::size_t index, const MotionDriver& child, double timeSeconds) const;
  /// Rebuilds the concatenated view from the children.
  void gather();

  std::vector<std::unique_ptr<MotionDriver>> children_;
  std::vector<ParticleId> ids_;
  std::vector<Vec3f> positions_;
  std::vector<Vec3f> velocities_;
};

/// The drivers a run is made of: the children of a CompositeDriver (index = the scene's
/// driver index), or `root` alone.
std::vector<const MotionDriver*> driversOf(const MotionDriver& root);

}  // namespace il::drivers
