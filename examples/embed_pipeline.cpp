// Using the library without a scene file: a mesh, landscape settings and a driver go
// through scenes::runPipeline (sensors, capture, encoding), and two interactions are compared.
//
//   example_embed_pipeline [mesh.obj|.ply|.off|.stl]     (default: the built-in chair)
//
// It captures the same rigid sweep at 1x and 2x speed and prints their distance in both
// field modes: time-variant signatures tell the speeds apart, normalized ones much less.
#include <iostream>

#include "il/core/error.h"
#include "il/core/mesh_io.h"
#include "il/drivers/rigid_driver.h"
#include "il/landscape/signature_io.h"
#include "il/scenes/pipeline.h"
#include "il/scenes/procedural.h"

using namespace il;

landscape::Signature sweep(const TriangleMesh& object, double speedFactor,
                           landscape::FieldMode mode) {
  // A ball passes over the object from +x to -x in 3 s (at 1x), spinning about z.
  const Aabb bounds = object.bounds();
  drivers::RigidDriverSettings settings;
  const float r = bounds.sizes().maxCoeff();
  const Vec3f top(0, 0, bounds.max().z() + 0.1f * r);
  settings.keyframes = {
      {0.0, top + Vec3f(r, 0, 0), Quatf::Identity()},
      {3.0 / speedFactor, top - Vec3f(r, 0, 0), Quatf(Eigen::AngleAxisf(3.f, Vec3f::UnitZ()))}};
  drivers::RigidDriver driver(scenes::makeSphere(0.15f * r), settings);

  // The paper's defaults (25 ms frames, 8^3 fields), with sensors for this object's size.
  scenes::LandscapeSettings landscape;
  landscape.interaction_space.margin = 0.5 * r;
  landscape.sensors.sample_distance = 0.02 * 2.0 * r;  // ~1 % of U's extent (paper)
  landscape.capture.duration_seconds = 3.0 / speedFactor;
  landscape.encoder.field_mode = mode;
  // The signature records all of this, the seed and the name (`landscape info` shows it);
  // an empty hash is computed from the object, the settings and the driver's kind.
  const landscape::SignatureIdentity identity{.scene_name = "sweep", .scene_hash = {}, .seed = 1};
  return scenes::runPipeline(object, landscape, driver, identity).signature;
}

int main(int argc, char** argv) {
  try {
    const TriangleMesh object = argc > 1 ? loadMesh(argv[1]) : scenes::makeChair();
    for (auto mode : {landscape::FieldMode::TimeVariant, landscape::FieldMode::Normalized}) {
      const auto slow = sweep(object, 1.0, mode);
      const auto fast = sweep(object, 2.0, mode);
      std::cout << landscape::fieldModeName(mode) << ": " << slow.stats.sensors << " sensors, "
                << slow.stats.particles
                << " particles seen; distance(1x, 2x) = " << landscape::distance(slow, fast)
                << "\n";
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
