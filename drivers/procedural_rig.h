#pragma once
/// @file
/// @brief Procedural skinned rigs (a humanoid and a right hand) with parametric actions, so
/// that human and hand interaction scenes run without downloaded characters.
///
/// Each action function returns a complete SkinnedModel (bind mesh with smooth linear-blend
/// weights, skeleton, one clip named after the action) for SkinnedMeshDriver. The clip is
/// authored in the world frame of the scene (z up, metres): the action's parameters say where
/// the seat, bed, floor path or grasped object is, so a driver needs no further placement.
///
/// Bodies are tapered capsules, one or more per bone, merged into one mesh (each capsule is
/// closed; together a closed-ish soup, like most character meshes). Weights fall off with the
/// distance to the capsule surfaces of the bone and its skeleton neighbours (<= 4 influences,
/// normalised). Bind poses have identity joint rotations, so every joint frame is parallel to
/// the model frame at rest.
///
/// Speed: every action has `speed_factor`; the clip's key times are divided by it, so a 2x
/// clip plays the same poses in half the time (the paper's speed experiment).
///
/// Humanoid (1.75 m, standing on z = 0 and facing +x at rest, left = +y): joints pelvis
/// (root), spine, chest, neck, head, shoulder/arm/forearm/hand _l/_r, thigh/shin/foot _l/_r.
/// Legs are posed by two-bone inverse kinematics towards ankle targets (planted feet, no foot
/// sliding while a foot is on the ground).
///
/// Hand (right hand, 0.19 m wrist to middle fingertip; at rest fingers along +x, palm facing
/// -z, thumb on the +y side): joints wrist (root), thumb_1..3, index_1..3, middle_1..3,
/// ring_1..3, pinky_1..3.

#include <array>
#include <string>
#include <vector>

#include "il/core/mesh.h"
#include "il/drivers/skinned_mesh.h"

namespace il::drivers {

/// @brief "sit_down": walk the last two steps towards a seat, turn, lower onto it, hold.
struct SitDownAction {
  std::array<double, 2> seat_xy{0.0, 0.0};  ///< world x, y of the seat centre (m)
  double seat_height_metres = 0.45;         ///< top of the seat above the floor z = 0 (m)
  /// Direction the seated body faces (deg about z; 0 = +x, 90 = +y). The walk comes in
  /// from that side.
  double facing_deg = 0.0;
  double speed_factor = 1.0;  ///< > 0; key times are divided by it

  /// @throw ConfigError naming `path/<field>` and the value when a value is not finite or out
  ///        of range (seat height 0.2 to 1.0 m, speed_factor 0.1 to 16).
  void validate(const std::string& path = "/action") const;
};

/// @brief "lie_down": sit on the long edge of a surface (as sit_down), then lie back along it.
struct LieDownAction {
  std::array<double, 2> surface_xy{0.0, 0.0};  ///< world x, y of the surface centre (m)
  double surface_height_metres = 0.5;          ///< top of the lying surface (m)
  double surface_length_metres = 2.0;          ///< along the axis (m)
  double surface_width_metres = 1.0;           ///< across the axis (m)
  /// Direction of the long axis (deg about z); the head ends towards +axis, the body sits
  /// down on the edge to the right of the axis (at -width/2 in the surface frame).
  double axis_deg = 0.0;
  double speed_factor = 1.0;

  /// @throw ConfigError naming the field and value (height 0.2 to 1.0 m, length 1 to 4 m,
  ///        width 0.5 to 4 m, speed_factor 0.1 to 16).
  void validate(const std::string& path = "/action") const;
};

/// @brief "walk": a gait cycle repeated over a distance along a straight line.
struct WalkAction {
  std::array<double, 2> start_xy{0.0, 0.0};  ///< world x, y of the pelvis at t = 0 (m)
  double heading_deg = 0.0;                  ///< walking direction (deg about z)
  double distance_metres = 2.0;              ///< pelvis travel; rounded up to whole steps
  double step_metres = 0.55;                 ///< foot placement to the next (other) foot
  double ground_height_metres = 0.0;         ///< height of the walked-on surface (m)
  double speed_factor = 1.0;                 ///< 1x walks a step in 0.55 s (1 m/s)

  /// @throw ConfigError naming the field and value (distance 0.1 to 50 m, step 0.2 to 0.6 m,
  ///        speed_factor 0.1 to 16).
  void validate(const std::string& path = "/action") const;
};

/// @brief "side_grasp" / "top_grasp": approach an upright object, close the fingers until
/// they meet its surface, hold.
///
/// The object is described by an upright cylinder (base centre, radius, height), e.g. its
/// bounding box; when the object mesh is given to handGrasp() each finger stops at the mesh
/// surface (il::SurfaceQuery), otherwise at the cylinder.
struct GraspAction {
  std::array<double, 3> target_base{0.0, 0.0, 0.0};  ///< world centre of the object's base (m)
  double target_radius_metres = 0.06;                ///< radius of the grasped part (m)
  double target_height_metres = 0.12;                ///< height of the object (m)
  /// side_grasp: azimuth of the hand around the object (deg about z; 180 = the hand comes
  /// from -x). top_grasp: direction the fingers point (deg about z).
  double approach_deg = 180.0;
  /// side_grasp: height of the palm centre as a fraction of target_height.
  double grasp_height_fraction = 0.5;
  double approach_metres = 0.15;  ///< distance the hand travels in before closing (m)
  double speed_factor = 1.0;

  /// @throw ConfigError naming the field and value (radius 0.01 to 0.5 m, height 0.02 to
  ///        2 m, fraction 0.05 to 0.95, approach 0 to 2 m, speed_factor 0.1 to 16).
  void validate(const std::string& path = "/action") const;
};

enum class GraspKind { Side, Top };

/// Names accepted by the scene format: "humanoid", "hand".
std::vector<std::string> proceduralRigNames();
/// Actions of a rig ("sit_down", "lie_down", "walk" / "side_grasp", "top_grasp"); empty for an
/// unknown rig.
std::vector<std::string> proceduralActionNames(const std::string& rig);

/// The humanoid at its bind pose, no clips (source "procedural:humanoid").
SkinnedModel makeHumanoid();
/// The hand at its bind pose (fingers straight), no clips (source "procedural:hand").
SkinnedModel makeHand();

/// @brief The humanoid with clip "sit_down".
/// The seated pelvis height is solved so that the lowest body vertex over the seat rests
/// 5 mm above seat_height_metres. @throw ConfigError from action.validate().
SkinnedModel humanoidSitDown(const SitDownAction& action);
/// @brief The humanoid with clip "lie_down" (ends supine on the surface, 5 mm above it).
SkinnedModel humanoidLieDown(const LieDownAction& action);
/// @brief The humanoid with clip "walk" (feet on z = 0).
SkinnedModel humanoidWalk(const WalkAction& action);
/// @brief The hand with clip "side_grasp" or "top_grasp".
/// @param object the grasped object in world coordinates, or nullptr to close onto the
///        analytic cylinder of the action.
/// @throw ConfigError from action.validate(); DataError when the object mesh has no
///        non-degenerate triangle.
SkinnedModel handGrasp(GraspKind kind, const GraspAction& action,
                       const TriangleMesh* object = nullptr);

/// @brief Highest surface of `mesh` straight below (x, y): the top of a seat or mattress.
/// Exact (every triangle tested): objects are a few thousand triangles and this runs once
/// per scene, so no acceleration structure is worth it.
/// @return the height (m), or NaN when the vertical line misses the mesh.
double topHeightAt(const TriangleMesh& mesh, double x, double y);

/// @brief Seat of an object (chair, bench, bed): centre of the bounding box in x and y, the
/// top surface there (topHeightAt), and, when `facingFromObject`, facing away from the
/// backrest (the area centroid of the surface more than 0.1 m above the seat) if there is one,
/// else `base.facing_deg`. On a deep surface (a bed) the seat then moves forward so that the
/// pelvis is 0.2 m behind the front edge and the feet reach the floor. Other fields are kept.
/// @throw DataError naming `source` when the vertical line through the centre misses the mesh.
SitDownAction sitDownFromObject(const TriangleMesh& object, SitDownAction base,
                                bool facingFromObject, const std::string& source);
/// @brief Lying surface of an object: bounding-box centre, top surface there, the longer
/// horizontal extent as length and axis (x or y), the shorter as width; the head goes towards
/// a headboard (surface more than 0.1 m above the top) when there is one.
/// @throw DataError naming `source` when the vertical line through the centre misses.
LieDownAction lieDownFromObject(const TriangleMesh& object, LieDownAction base,
                                const std::string& source);
/// @brief Grasp target of an upright object: bounding-box base centre, height, and the
/// smaller horizontal half-extent as radius (so that a handle does not widen it).
GraspAction graspFromObject(const TriangleMesh& object, GraspAction base);
/// @brief A walk across an object (floor): starts 0.3 m inside the bounding box on the side
/// opposite to `base.heading_deg` and walks through its centre to 0.3 m before the far side
/// (rounded up to whole steps), on the object's top surface at its centre (topHeightAt; the
/// bounding-box top when the centre line misses).
WalkAction walkFromObject(const TriangleMesh& object, WalkAction base);

}  // namespace il::drivers
