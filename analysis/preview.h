#pragma once
/// @file
/// @brief A picture of a run without opening a viewer: the object, the sensors that saw
/// motion and a sample of trajectories, rendered in software (no display, no GPU).

#include <vector>

#include "il/core/mesh.h"
#include "il/core/png.h"
#include "il/core/types.h"

namespace il::analysis {

/// What a preview shows, in world coordinates (z up).
struct PreviewInput {
  const TriangleMesh* object = nullptr;
  /// Sensors that saw motion, with their sample counts (the colour, viridis on a log scale).
  std::vector<Vec3f> sensorCentres;
  std::vector<float> sensorSamples;
  /// Trajectories (polylines of two or more points) and the speed at each point (m/s;
  /// blue slow to red fast, scaled to the 95th percentile so that a few splashes do not
  /// wash the rest out).
  std::vector<std::vector<Vec3f>> paths;
  std::vector<std::vector<float>> speeds;
};

/// @brief Renders `in` orthographically from above and in front (the view direction
/// (-1, 1.6, -0.9), z up), fitted to the object, sensors and paths with a margin: the object
/// shaded grey with a depth buffer, sensors as dots, trajectories as lines, both hidden
/// where the object is in front of them. Deterministic.
/// @throw ConfigError for a size under 16 pixels or mismatched speed arrays.
RgbImage renderPreview(const PreviewInput& in, int width = 960, int height = 720);

}  // namespace il::analysis
