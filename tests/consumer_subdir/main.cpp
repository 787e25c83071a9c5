// Signatures without drivers or scenes: sensors around a box, a rigid rotation about z fed
// to the recorder by hand, and its signature, whose vorticity must dominate its dilatation
// (rigid rotation has no divergence). Exit code 0 when it does.
#include <cmath>
#include <cstdio>
#include <vector>

#include "il/core/closest_point.h"
#include "il/core/cpu_features.h"
#include "il/landscape/encoder.h"
#include "il/landscape/recorder.h"
#include "il/landscape/sensor_field.h"

int main() {
  using namespace il;
  requireCpuSupport();
  if (IL_TRANSLATION_UNIT_CPU_FEATURES() != libraryCpuFeatures()) {
    std::printf("flags differ: consumer '%s', library '%s'\n",
                IL_TRANSLATION_UNIT_CPU_FEATURES().c_str(), libraryCpuFeatures().c_str());
    return 1;
  }
  TriangleMesh box;
  box.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                  {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  box.triangles = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                   {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  const auto space = landscape::InteractionSpace::around(box.bounds(), 0.5f);
  landscape::SensorSettings sensors;
  sensors.sample_distance = 0.2;
  const auto field = landscape::SensorField::build(box, space, sensors, 7);
  landscape::CaptureSettings capture;
  landscape::Recorder recorder(field, capture);

  // A grid of particles turning rigidly about the box's vertical axis at 1 rad/s.
  std::vector<ParticleId> ids;
  std::vector<Vec3f> p0, x, v;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j)
      for (int k = 0; k < 5; ++k) {
        ids.push_back(ids.size());
        p0.emplace_back(-0.4f + 0.09f * i, -0.4f + 0.09f * j, 0.2f * k);
      }
  x.resize(p0.size());
  v.resize(p0.size());
  for (int frame = 0; frame < 40; ++frame) {
    const double t = frame * capture.dt_seconds;
    for (std::size_t n = 0; n < p0.size(); ++n) {
      const float dx = p0[n].x() - 0.5f, dy = p0[n].y() - 0.5f;
      const float c = std::cos(float(t)), s = std::sin(float(t));
      x[n] = {0.5f + c * dx - s * dy, 0.5f + s * dx + c * dy, p0[n].z()};
      v[n] = {-(x[n].y() - 0.5f), x[n].x() - 0.5f, 0.f};
    }
    recorder.record(t, {ids, x, v});
  }
  const SurfaceQuery surface(box);
  const landscape::Signature sig =
      landscape::encode(recorder, surface, {}, {"rotation", "", 7}).signature;
  auto mean = [&](landscape::Attribute a) {
    const auto& h = sig.full().histograms[static_cast<int>(a)];
    double m = 0;
    for (std::size_t b = 0; b < h.size(); ++b) m += h[b] * (b + 0.5) / h.size();
    return m;
  };
  const double vorticity = mean(landscape::Attribute::Vorticity);
  const double dilatation = mean(landscape::Attribute::Dilatation);
  std::printf(
      "%llu sensors, %llu particles seen, c = %g; mean mapped vorticity %.3f, dilatation %.3f\n",
      (unsigned long long)sig.stats.sensors, (unsigned long long)sig.stats.particles,
      sig.settings.sample_distance, vorticity, dilatation);
  return sig.stats.particles > 0 && sig.settings.sample_distance == 0.2 &&
                 vorticity > 2 * dilatation
             ? 0
             : 1;
}
