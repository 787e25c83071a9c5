#include "il/drivers/composite_driver.h"

#include <gtest/gtest.h>

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "il/core/error.h"
#include "il/drivers/rigid_driver.h"

namespace il::drivers {
namespace {

/// n particles with ids firstId..firstId+n-1 moving at unit speed along x; finishes at
/// `endSeconds`. Position x encodes the time, so a missed advance shows.
class LineDriver : public MotionDriver {
 public:
  LineDriver(std::size_t n, ParticleId firstId, double endSeconds) : end_(endSeconds) {
    for (std::size_t i = 0; i < n; ++i) {
      ids_.push_back(firstId + i);
      positions_.emplace_back(0.f, static_cast<float>(i), 0.f);
      velocities_.emplace_back(1.f, 0.f, 0.f);
    }
  }
  ParticleView particles() const override { return {ids_, positions_, velocities_}; }
  bool finished() const override { return timeSeconds() >= end_; }
  std::string kind() const override { return "line"; }
  std::size_t advances = 0;

 protected:
  void onAdvance(double dt) override {
    ++advances;
    for (Vec3f& p : positions_) p.x() += static_cast<float>(dt);
  }

 private:
  double end_;
  std::vector<ParticleId> ids_;
  std::vector<Vec3f> positions_, velocities_;
};

TEST(CompositeDriver, EmptyCompositeIsFinishedAndEmpty) {
  CompositeDriver composite;
  EXPECT_EQ(composite.size(), 0u);
  EXPECT_TRUE(composite.finished());
  EXPECT_TRUE(composite.particles().empty());
  composite.advance(0.025);
  EXPECT_TRUE(composite.particles().empty());
  EXPECT_EQ(composite.kind(), "composite");
}

TEST(CompositeDriver, SizesAddAndIdsEncodeTheChild) {
  CompositeDriver composite;
  composite.add(std::make_unique<LineDriver>(3, 0, 1.0));
  composite.add(std::make_unique<LineDriver>(5, 0, 1.0));  // same ids as child 0
  EXPECT_EQ(composite.size(), 2u);
  const ParticleView view = composite.particles();
  ASSERT_EQ(view.size(), 8u);
  ASSERT_TRUE(view.consistent());
  std::set<ParticleId> distinct(view.ids.begin(), view.ids.end());
  EXPECT_EQ(distinct.size(), 8u);
  for (std::size_t i = 0; i < view.size(); ++i) {
    const std::size_t child = i < 3 ? 0 : 1;
    const ParticleId own = child == 0 ? i : i - 3;
    EXPECT_EQ(view.ids[i], (static_cast<ParticleId>(child) << 48) | own);
    EXPECT_EQ(CompositeDriver::childIndexOf(view.ids[i]), child);
    EXPECT_EQ(CompositeDriver::childIdOf(view.ids[i]), own);
    EXPECT_EQ(view.positions[i], Vec3f(0.f, static_cast<float>(own), 0.f));
  }
}

TEST(CompositeDriver, AdvanceReachesEveryChild) {
  CompositeDriver composite;
  auto first = std::make_unique<LineDriver>(2, 10, 1.0);
  auto second = std::make_unique<LineDriver>(4, 20, 1.0);
  LineDriver* a = first.get();
  LineDriver* b = second.get();
  composite.add(std::move(first));
  composite.add(std::move(second));
  composite.advance(0.25);
  composite.advance(0.25);
  EXPECT_EQ(a->advances, 2u);
  EXPECT_EQ(b->advances, 2u);
  EXPECT_DOUBLE_EQ(a->timeSeconds(), 0.5);
  EXPECT_DOUBLE_EQ(b->timeSeconds(), composite.timeSeconds());
  // The composite's view shows the children's state after the advance.
  for (const Vec3f& p : composite.particles().positions) EXPECT_FLOAT_EQ(p.x(), 0.5f);
  for (const Vec3f& v : composite.particles().velocities) EXPECT_EQ(v, Vec3f(1.f, 0.f, 0.f));
}

TEST(CompositeDriver, FinishedWhenAllChildrenAreFinished) {
  CompositeDriver composite;
  composite.add(std::make_unique<LineDriver>(1, 0, 0.5));
  composite.add(std::make_unique<LineDriver>(1, 0, 1.0));
  EXPECT_FALSE(composite.finished());
  composite.advance(0.5);
  EXPECT_TRUE(composite.child(0).finished());
  EXPECT_FALSE(composite.finished());
  composite.advance(0.5);
  EXPECT_TRUE(composite.finished());
  // A finished child is still advanced, so clocks stay together.
  EXPECT_DOUBLE_EQ(composite.child(0).timeSeconds(), 1.0);
}

TEST(CompositeDriver, WorksWithRealDrivers) {
  TriangleMesh tri;
  tri.vertices = {Vec3f::Zero(), Vec3f::UnitX(), Vec3f::UnitY()};
  tri.triangles = {{0, 1, 2}};
  RigidDriverSettings s;
  s.particle_count = 40;
  RigidKeyframe k0, k1;
  k1.time_seconds = 1.0;
  k1.translation = Vec3f(0.f, 0.f, 1.f);
  s.keyframes = {k0, k1};
  CompositeDriver composite;
  composite.add(std::make_unique<RigidDriver>(tri, s));
  composite.add(std::make_unique<LineDriver>(7, 0, 0.0));
  EXPECT_EQ(composite.particles().size(), 47u);
  composite.advance(0.5);
  const ParticleView view = composite.particles();
  EXPECT_FLOAT_EQ(view.positions[0].z(), 0.5f);
  EXPECT_FLOAT_EQ(view.velocities[0].z(), 1.f);
  EXPECT_EQ(CompositeDriver::childIndexOf(view.ids[46]), 1u);
}

TEST(CompositeDriver, IdTooLargeIsARuntimeFailureNamingTheChild) {
  CompositeDriver composite;
  composite.add(std::make_unique<LineDriver>(1, 0, 1.0));
  const ParticleId tooLarge = ParticleId{1} << 48;
  try {
    composite.add(std::make_unique<LineDriver>(1, tooLarge, 1.0));
    FAIL() << "expected RuntimeFailure";
  } catch (const RuntimeFailure& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("child 1"), std::string::npos) << what;
    EXPECT_NE(what.find(std::to_string(tooLarge)), std::string::npos) << what;
  }
  EXPECT_EQ(composite.size(), 1u);  // the rejected child was not added
  composite.add(std::make_unique<LineDriver>(1, tooLarge - 1, 1.0));  // the largest that fits
  EXPECT_EQ(composite.particles().ids[1], (ParticleId{1} << 48) | (tooLarge - 1));
}

TEST(CompositeDriver, RejectsNullAndOutOfStepChildren) {
  CompositeDriver composite;
  EXPECT_THROW(composite.add(nullptr), ConfigError);
  auto late = std::make_unique<LineDriver>(1, 0, 1.0);
  late->advance(0.1);
  EXPECT_THROW(composite.add(std::move(late)), ConfigError);
  EXPECT_EQ(composite.size(), 0u);
}

}  // namespace
}  // namespace il::drivers
