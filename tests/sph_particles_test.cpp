#include <gtest/gtest.h>

#include <map>

#include "il/core/random.h"
#include "il/sph/particles.h"

namespace il::sph {
namespace {

TEST(FluidParticles, MortonSortKeepsIdStateAssociation) {
  FluidParticles p;
  Rng rng(7);
  std::map<ParticleId, std::pair<Vec3f, Vec3f>> expected;
  auto meanStep = [&] {
    double sum = 0;
    for (std::size_t i = 1; i < p.size(); ++i)
      sum += (p.positions()[i] - p.positions()[i - 1]).norm();
    return sum / double(p.size() - 1);
  };
  for (int i = 0; i < 5000; ++i) {
    const Vec3f x(float(rng.uniform(0, 2)), float(rng.uniform(0, 1)), float(rng.uniform(0, 1)));
    const Vec3f v(float(rng.uniform()), float(rng.uniform()), float(i));
    const ParticleId id = p.add(x, v, 1.f + float(i));
    expected[id] = {x, v};
    p.densities()[p.size() - 1] = float(i);
  }
  const double before = meanStep();
  const auto order = p.sortMorton(0.05f);
  ASSERT_EQ(order.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const ParticleId id = p.ids()[i];
    EXPECT_EQ(p.positions()[i], expected.at(id).first);
    EXPECT_EQ(p.velocities()[i], expected.at(id).second);
    EXPECT_EQ(p.densities()[i], float(id));  // id i was added i-th
    EXPECT_EQ(p.masses()[i], 1.f + float(id));
    EXPECT_EQ(order[i], id);  // ids equal the original indices here
  }
  // Memory order follows the curve: consecutive particles are close in space.
  EXPECT_LT(meanStep(), 0.2 * before);
}

TEST(FluidParticles, IdsAreNeverReused) {
  FluidParticles p;
  for (int i = 0; i < 10; ++i) p.add(Vec3f::Constant(float(i)), Vec3f::Zero(), 1.f);
  std::vector<std::uint8_t> keep(10, 1);
  keep[3] = keep[9] = 0;
  const auto map = p.compact(keep);
  EXPECT_EQ(p.size(), 8u);
  EXPECT_EQ(map[3], 4u);
  EXPECT_EQ(p.ids()[3], 4u);
  EXPECT_EQ(p.positions()[3], Vec3f::Constant(4.f));
  EXPECT_EQ(p.add(Vec3f::Zero(), Vec3f::Zero(), 1.f), 10u);
  EXPECT_EQ(p.nextId(), 11u);
}

TEST(Morton, InterleavesBits) {
  EXPECT_EQ(mortonCode(1, 0, 0), 1u);
  EXPECT_EQ(mortonCode(0, 1, 0), 2u);
  EXPECT_EQ(mortonCode(0, 0, 1), 4u);
  EXPECT_EQ(mortonCode(3, 3, 3), 63u);
  EXPECT_LT(mortonCode(1, 1, 1), mortonCode(2, 0, 0));
}

}  // namespace
}  // namespace il::sph
