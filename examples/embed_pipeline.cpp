// Using the library without a scene file: sensors around a mesh, a driver, the capture loop,
// encoding, and comparing two interactions.
//
//   example_embed_pipeline [mesh.obj|.ply|.off|.stl]     (default: the built-in chair)
//
// It captures the same rigid sweep at 1x and 2x speed and prints their distance in both
// field modes: time-variant signatures tell the speeds apart, normalized ones much less.
#include <iostream>

#include "core/closest_point.h"
#include "core/error.h"
#include "core/mesh_io.h"
#include "drivers/rigid_driver.h"
#include "landscape/encoder.h"
#include "landscape/signature_io.h"
#include "scenes/procedural.h"
#include "scenes/runner.h"

using namespace il;

landscape::Signature sweep(const landscape::SensorField& field, const SurfaceQuery& surface,
                           const Aabb& bounds, double speedFactor, landscape::FieldMode mode) {
  // A ball passes over the object from +x to -x in 3 s (at 1x), spinning about z.
  drivers::RigidDriverSettings settings;
  const float r = bounds.sizes().maxCoeff();
  const Vec3f top(0, 0, bounds.max().z() + 0.1f * r);
  settings.keyframes = {
      {0.0, top + Vec3f(r, 0, 0), Quatf::Identity()},
      {3.0 / speedFactor, top - Vec3f(r, 0, 0), Quatf(Eigen::AngleAxisf(3.f, Vec3f::UnitZ()))}};
  TriangleMesh ball = scenes::makeSphere(0.15f * r);
  drivers::RigidDriver driver(ball, settings);

  landscape::CaptureSettings capture;  // 25 ms frames, as in the paper
  capture.duration_seconds = 3.0 / speedFactor;
  landscape::Recorder recorder(field, capture.max_samples);
  scenes::capture(driver, recorder, capture);

  landscape::EncoderSettings encoder;
  encoder.field_mode = mode;
  return landscape::encode(recorder, surface, encoder).signature;
}

int main(int argc, char** argv) {
  try {
    TriangleMesh object = argc > 1 ? loadMesh(argv[1]) : scenes::makeChair();
    const auto space = landscape::InteractionSpace::around(
        object.bounds(), 0.5f * object.bounds().sizes().maxCoeff());
    landscape::SensorSettings sensorSettings;
    sensorSettings.sample_distance = 0.02 * space.box.sizes().maxCoeff();  // ~1 % of U (paper)
    const auto field = landscape::SensorField::build(object, space, sensorSettings, 1);
    const SurfaceQuery surface(object);
    std::cout << field.sensors().size() << " sensors from " << field.surfaceSamples().size()
              << " surface samples\n";

    for (auto mode : {landscape::FieldMode::TimeVariant, landscape::FieldMode::Normalized}) {
      const auto slow = sweep(field, surface, object.bounds(), 1.0, mode);
      const auto fast = sweep(field, surface, object.bounds(), 2.0, mode);
      std::cout << landscape::fieldModeName(mode)
                << ": distance(1x, 2x) = " << landscape::distance(slow, fast) << "\n";
      landscape::writeSignatureJson(
          std::string("sweep_1x_") + std::string(landscape::fieldModeName(mode)) + ".sig.json",
          slow);
    }
  } catch (const il::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
