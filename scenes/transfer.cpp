#include "il/scenes/transfer.h"

#include <cmath>
#include <cstdio>

#include "il/core/error.h"
#include "il/core/hash.h"
#include "il/drivers/procedural_rig.h"
#include "il/scenes/object_placement.h"

namespace il::scenes {

void freezeObjectPlacements(Scene& scene, const TriangleMesh& object) {
  for (DriverSpec& d : scene.drivers) {
    SkinnedSpec& s = d.skinned;
    if (d.type != "skinned" || s.rig.empty() || !s.from_object) continue;
    // The same derivations the runner makes (scene_skinned.cpp), kept as explicit keys.
    if (s.action == "sit_down") {
      s.sit_down = drivers::sitDownFromObject(object, s.sit_down, !s.facing_given, "object");
      s.facing_given = true;
    } else if (s.action == "lie_down") {
      s.lie_down = drivers::lieDownFromObject(object, s.lie_down, "object");
    } else if (s.action == "walk") {
      s.walk = drivers::walkFromObject(object, s.walk);
    } else {
      s.grasp = drivers::graspFromObject(object, s.grasp);
    }
    s.from_object = false;
  }
}

std::optional<Vec3d> placementPoint(const DriverSpec& d) {
  const SkinnedSpec& s = d.skinned;
  if (d.type != "skinned" || s.rig.empty() || s.from_object) return std::nullopt;
  if (s.action == "sit_down")
    return Vec3d(s.sit_down.seat_xy[0], s.sit_down.seat_xy[1], s.sit_down.seat_height_metres);
  if (s.action == "lie_down") {
    return Vec3d(s.lie_down.surface_xy[0], s.lie_down.surface_xy[1],
                 s.lie_down.surface_height_metres);
  }
  if (s.action == "walk")
    return Vec3d(s.walk.start_xy[0], s.walk.start_xy[1], s.walk.ground_height_metres);
  return Vec3d(s.grasp.target_base[0], s.grasp.target_base[1], s.grasp.target_base[2]);
}

TransferPoints transferPoints(const analysis::SaliencyMap& a, const analysis::SaliencyMap& b,
                              const analysis::Correspondence& c, double min_saliency) {
  const std::size_t n = a.mesh.vertexCount();
  if (c.match_a.size() != n || a.saliency.size() != n) {
    throw DataError("transfer: the correspondence has " + std::to_string(c.match_a.size()) +
                    " matches for " + std::to_string(n) + " vertices of A");
  }
  TransferPoints p;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = a.saliency[i];
    const std::int32_t j = c.match_a[i];
    if (!(w > 0.0) || w < min_saliency || j < 0) continue;
    if (std::size_t(j) >= b.mesh.vertexCount()) {
      throw DataError("transfer: vertex " + std::to_string(i) + " of A matches vertex " +
                      std::to_string(j) + " of B, which has " +
                      std::to_string(b.mesh.vertexCount()));
    }
    p.a += w * a.mesh.vertices[i].cast<double>();
    p.b += w * b.mesh.vertices[std::size_t(j)].cast<double>();
    p.weight += w;
  }
  if (!(p.weight > 0.0)) {
    throw DataError("transfer: the interaction left no salient vertex on A (nothing to transfer)");
  }
  p.a /= p.weight;
  p.b /= p.weight;
  p.shift = p.b - p.a;
  const double topA = drivers::topHeightAt(a.mesh, p.a.x(), p.a.y());
  const double topB = drivers::topHeightAt(b.mesh, p.b.x(), p.b.y());
  if (std::isfinite(topA) && std::isfinite(topB)) p.shift.z() = topB - topA;
  return p;
}

void transferScene(Scene& scene, const Vec3d& shift) {
  shiftDrivers(scene.drivers, shift, scene.source.string() + ": ");
  Hasher h;
  h.update("il.transfer/1\n").update(scene.hash).update("\n");
  for (int k = 0; k < 3; ++k) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g ", shift[k]);
    h.update(buf);
  }
  scene.hash = h.hex();
}

}  // namespace il::scenes
