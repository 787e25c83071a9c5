#pragma once
// Shared fixtures for skinning tests: tubes of square rings, the simplest surface whose
// vertices a test can bind ring by ring to a joint chain.

#include <cstdint>
#include <numbers>
#include <string>
#include <utility>

#include "il/core/mesh.h"
#include "il/drivers/skinned_mesh.h"

namespace il::testing {

constexpr float kPi = std::numbers::pi_v<float>;

/// @brief A tube of `rings` square rings joined by side walls (ends left open).
/// Ring r holds vertices 4r..4r+3: the corners centreOf(r) + (-u-v), (u-v), (u+v), (-u+v),
/// counter-clockwise about u x v; each pair of neighbouring rings is joined by 8 triangles.
/// @param centreOf callable int -> Vec3f; the caller computes centres, so that their bits
///        are the ones its expectations use.
template <typename CentreOf>
TriangleMesh squareTube(std::uint32_t rings, CentreOf centreOf, const Vec3f& u, const Vec3f& v) {
  TriangleMesh mesh;
  for (std::uint32_t r = 0; r < rings; ++r) {
    const Vec3f c = centreOf(static_cast<int>(r));
    mesh.vertices.push_back(c - u - v);
    mesh.vertices.push_back(c + u - v);
    mesh.vertices.push_back(c + u + v);
    mesh.vertices.push_back(c - u + v);
  }
  for (std::uint32_t r = 0; r + 1 < rings; ++r) {
    for (std::uint32_t k = 0; k < 4; ++k) {
      const std::uint32_t a = 4 * r + k, b = 4 * r + (k + 1) % 4;
      mesh.triangles.push_back({a, b, b + 4});
      mesh.triangles.push_back({a, b + 4, a + 4});
    }
  }
  return mesh;
}

/// @brief A model named `source` whose bind mesh is squareTube(rings, centreOf, u, v); the
/// caller adds the skeleton, the skin weights and the clips.
template <typename CentreOf>
drivers::SkinnedModel tubeModel(std::string source, std::uint32_t rings, CentreOf centreOf,
                                const Vec3f& u, const Vec3f& v) {
  drivers::SkinnedModel m;
  m.source = std::move(source);
  m.bind_mesh = squareTube(rings, centreOf, u, v);
  return m;
}

}  // namespace il::testing
