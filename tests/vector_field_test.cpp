// Analytic flows through the attribute pipeline: each flow excites the attribute the
// Appendix says it should, with the value computed by hand.
#include "il/landscape/vector_field.h"

#include <gtest/gtest.h>

#include <cmath>

#include "il/core/closest_point.h"
#include "il/landscape/encoder.h"
#include "il/scenes/procedural.h"
#include "landscape_test_util.h"

namespace il::landscape {
namespace {

constexpr float kTol = 1e-4f;

/// Encodes a single-sensor field over [-1, 1]^3 filled with `flow` at every cell centre and
/// returns the raw attributes of every active cell.
SensorCellData encodeFlow(const std::function<Vec3f(const Vec3f&)>& flow,
                          FieldMode mode = FieldMode::TimeVariant, int res = 8) {
  InteractionSpace space;
  space.box = Aabb(Vec3f::Constant(-1.f), Vec3f::Constant(1.f));
  const SensorField field = SensorField::fromSamples({}, space, 4);  // one sensor: U itself
  EXPECT_EQ(field.sensors().size(), 1u);
  const SurfaceQuery surface(scenes::makeBox(Vec3f::Constant(0.2f)));
  Recorder recorder(field, {.max_samples = 1'000'000});
  recorder.record(0.0, il::testing::gridParticles(space.box, res, flow).view());
  EncoderSettings settings;
  settings.field_resolution = res;
  settings.field_mode = mode;
  settings.time_spans = 1;
  EncodeResult result = encode(recorder, surface, settings, {"test", "", 0}, /*keepFields=*/true);
  EXPECT_EQ(result.fields.size(), 1u);
  EXPECT_EQ(result.fields[0].cells.size(), static_cast<std::size_t>(res * res * res));
  return result.fields[0];
}

float attr(const SensorCellData& d, std::size_t cell, Attribute a) {
  return d.attributes[cell][static_cast<int>(a)];
}

// The sensor is [-1, 1]^3, so r = 2 and attributes are r times the world gradient's.
constexpr float kR = 2.f;

TEST(AnalyticFlow, RigidRotationIsVorticityOnly) {
  const float omega = 1.5f;
  const auto d =
      encodeFlow([&](const Vec3f& x) { return Vec3f(-omega * x.y(), omega * x.x(), 0); });
  for (std::size_t c = 0; c < d.cells.size(); ++c) {
    EXPECT_NEAR(attr(d, c, Attribute::Vorticity), omega * kR, kTol);
    EXPECT_NEAR(attr(d, c, Attribute::Dilatation), 0.f, kTol);
    EXPECT_NEAR(attr(d, c, Attribute::ShearStrainRate), 0.f, kTol);
    EXPECT_NEAR(attr(d, c, Attribute::TensorMagnitude), omega * kR, kTol);  // sqrt(1/2 * 2Ω²)
  }
}

TEST(AnalyticFlow, RadialExpansionIsDilatationOnly) {
  const float a = 0.7f;
  const auto d = encodeFlow([&](const Vec3f& x) { return Vec3f(a * x); });
  for (std::size_t c = 0; c < d.cells.size(); ++c) {
    EXPECT_NEAR(attr(d, c, Attribute::Dilatation), std::sqrt(3.f) * a * kR, kTol);
    EXPECT_NEAR(attr(d, c, Attribute::Vorticity), 0.f, kTol);
    EXPECT_NEAR(attr(d, c, Attribute::ShearStrainRate), 0.f, kTol);
  }
}

TEST(AnalyticFlow, PureShearIsShearOnly) {
  const float g = 0.4f;
  const auto d = encodeFlow([&](const Vec3f& x) { return Vec3f(g * x.y(), g * x.x(), 0); });
  for (std::size_t c = 0; c < d.cells.size(); ++c) {
    EXPECT_NEAR(attr(d, c, Attribute::ShearStrainRate), 2.f * g * kR, kTol);  // θ3 = 2γ
    EXPECT_NEAR(attr(d, c, Attribute::Vorticity), 0.f, kTol);
    EXPECT_NEAR(attr(d, c, Attribute::Dilatation), 0.f, kTol);
  }
}

TEST(AnalyticFlow, SimpleShearSplitsIntoShearAndRotation) {
  // u = (γ y, 0, 0): θ3 = γ, ω3 = -γ/2 — the textbook decomposition.
  const float g = 0.8f;
  const auto d = encodeFlow([&](const Vec3f& x) { return Vec3f(g * x.y(), 0, 0); });
  for (std::size_t c = 0; c < d.cells.size(); ++c) {
    EXPECT_NEAR(attr(d, c, Attribute::ShearStrainRate), g * kR, kTol);
    EXPECT_NEAR(attr(d, c, Attribute::Vorticity), 0.5f * g * kR, kTol);
    EXPECT_NEAR(attr(d, c, Attribute::Dilatation), 0.f, kTol);
  }
}

TEST(AnalyticFlow, UniformFlowHasZeroGradient) {
  const Vec3f u(0.3f, -0.2f, 0.6f);
  const auto d = encodeFlow([&](const Vec3f&) { return u; });
  for (std::size_t c = 0; c < d.cells.size(); ++c) {
    EXPECT_NEAR(attr(d, c, Attribute::TensorMagnitude), 0.f, kTol);
    EXPECT_NEAR(attr(d, c, Attribute::VectorMagnitude), u.norm(), kTol);
  }
}

TEST(AnalyticFlow, NormalizedModeKeepsDirectionOnly) {
  const Vec3f u(3.f, 0.f, 4.f);
  const auto d = encodeFlow([&](const Vec3f&) { return u; }, FieldMode::Normalized);
  for (std::size_t c = 0; c < d.cells.size(); ++c) {
    EXPECT_NEAR(attr(d, c, Attribute::VectorMagnitude), 1.f, kTol);
    EXPECT_NEAR(d.vectors[c].dot(u / 5.f), 1.f, kTol);
  }
}

TEST(AnalyticFlow, ResolutionDoesNotChangeValuesOfALinearFlow) {
  const float omega = 0.9f;
  auto flow = [&](const Vec3f& x) { return Vec3f(-omega * x.y(), omega * x.x(), 0); };
  for (int res : {4, 16}) {
    const auto d = encodeFlow(flow, FieldMode::TimeVariant, res);
    EXPECT_NEAR(attr(d, 0, Attribute::Vorticity), omega * kR, kTol) << "res " << res;
  }
}

TEST(CellField, EmptyNeighboursGiveOneSidedOrZeroDerivatives) {
  CellField f(4);
  const Vec3f h = Vec3f::Constant(1.f);
  f.setVector(f.index(1, 1, 1), Vec3f(1, 0, 0));
  // Alone: no neighbour along any axis, so no information, zero gradient.
  EXPECT_NEAR(f.gradient(f.index(1, 1, 1), h).norm(), 0.f, 0.f);
  // One neighbour in +x: one-sided difference along x only.
  f.setVector(f.index(2, 1, 1), Vec3f(3, 0, 0));
  const Mat3f t = f.gradient(f.index(1, 1, 1), h);
  EXPECT_FLOAT_EQ(t(0, 0), 2.f);
  EXPECT_FLOAT_EQ(t.col(1).norm() + t.col(2).norm(), 0.f);
  // Both neighbours: central difference.
  f.setVector(f.index(0, 1, 1), Vec3f(-1, 0, 0));
  EXPECT_FLOAT_EQ(f.gradient(f.index(1, 1, 1), h)(0, 0), 2.f);
  f.clear();
  EXPECT_TRUE(f.activeCells().empty());
  EXPECT_FALSE(f.isActive(f.index(1, 1, 1)));
}

TEST(FlowAttributes, MatchHandComputedValues) {
  Mat3f t;
  t << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  const FlowAttributes a = flowAttributes(t);
  EXPECT_NEAR(a.tensor, std::sqrt(0.5f * 285.f), 1e-5f);
  EXPECT_NEAR(a.dilatation, std::sqrt(1.f + 25.f + 81.f), 1e-5f);
  // θ = (T32+T23, T13+T31, T21+T12) = (14, 10, 6); ω = ½(T32−T23, T13−T31, T21−T12) = (1, −2, 1)
  EXPECT_NEAR(a.shear, std::sqrt(196.f + 100.f + 36.f), 1e-4f);
  EXPECT_NEAR(a.vorticity, std::sqrt(1.f + 4.f + 1.f), 1e-5f);
}

}  // namespace
}  // namespace il::landscape
