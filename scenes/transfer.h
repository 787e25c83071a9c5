#pragma once
/// @file
/// @brief Interaction transfer (the paper's correspondence figure, bottom row): an
/// interaction captured on object A is placed on object B so that it meets B where B
/// corresponds to the part of A it met, found by the correspondence application.
///
/// ## Method (docs/saliency.md, "Transfer")
/// 1. The drivers of A's scene are *frozen* (freezeObjectPlacements): a rig action placed
///    from the object (seat_from_object, ...) gets the placement it derives on A as explicit
///    keys, so that it does the same on any object.
/// 2. B is placed into A's frame as a dataset item would be (itemScene), and both scenes run
///    with A's frozen drivers, keeping their cell fields: the saliency of each object under
///    the same interaction, and their correspondence (analysis::correspond).
/// 3. The interaction point of A is the saliency-weighted centroid of A's vertices; its
///    counterpart on B is the same weighting applied to the B vertices A's vertices
///    correspond to (Correspondence::match_a). The drivers move by the difference
///    (shiftDrivers), and B runs again: the transferred interaction.

#include <optional>
#include <string>

#include "il/analysis/correspondence.h"
#include "il/scenes/scene.h"

namespace il::scenes {

/// @brief Replaces every skinned rig action placed from the object by the placement it
/// derives on `object` (sit_down: seat and facing; lie_down: surface; walk: path and ground;
/// grasps: target), so that the drivers do on any object what they did on this one.
/// @throw DataError as the derivations do (e.g. no seat under the object's centre).
void freezeObjectPlacements(Scene& scene, const TriangleMesh& object);

/// @brief The point a skinned rig action is placed by (sit_down: the seat centre on its top;
/// lie_down: the surface centre on its top; walk: the start on the ground; grasps: the
/// target's base centre), in world metres; nothing for other drivers or a placement still
/// derived from the object.
std::optional<Vec3d> placementPoint(const DriverSpec& driver);

/// Where an interaction met object A, and where it corresponds on B (world, m).
struct TransferPoints {
  Vec3d a = Vec3d::Zero(), b = Vec3d::Zero();
  double weight = 0.0;  ///< total saliency behind the points (0: A saw nothing)
  /// Where the drivers move: in x/y from a to b; in z by the difference of the objects' top
  /// surfaces at a's and b's x/y (what a body that rests on the object meets), or b - a
  /// where a vertical line there misses either object.
  Vec3d shift = Vec3d::Zero();
};

/// @brief The saliency-weighted centroid of `a`'s vertices whose saliency is at least
/// `min_saliency` (of 1, the most salient), and the same weights applied to the vertices of
/// `b` they correspond to (c.match_a); and the shift (see TransferPoints).
/// @throw DataError when the correspondence does not belong to the maps, or A has no
///        salient vertex.
TransferPoints transferPoints(const analysis::SaliencyMap& a, const analysis::SaliencyMap& b,
                              const analysis::Correspondence& c, double min_saliency = 0.0);

/// @brief Moves every driver of `scene` by `shift` (world, m; shiftDrivers) and gives the
/// scene a new hash over the old one and the shift.
/// @throw ConfigError naming the driver when it cannot be moved (see shiftDrivers).
void transferScene(Scene& scene, const Vec3d& shift);

}  // namespace il::scenes
