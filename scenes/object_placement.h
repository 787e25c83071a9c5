#pragma once
/// @file
/// @brief Canonical placement of a collection object into a scene template's frame, and the
/// arrangement variants of the paper's orientation experiment (T1/T2/T3).
///
/// The rule (docs/dataset_format.md, "Placement"): the object file is turned so that its up
/// axis becomes +z, scaled uniformly so that its bounding box matches the template object's
/// by the fit rule, centred in x/y on the template object's bounding-box centre and stood on
/// the template object's floor (its min z); with the opening anchor, the object's opening is
/// centred on the template object's opening instead. A variant then turns the placed object about
/// the centre of its placed bounding box: about the vertical axis (`rot_`), or about the world x or
/// y axis (`tilt_x_`, `tilt_y_`), after which it is stood on the floor again; or it moves the
/// drivers around the vertical axis through that centre (`orbit_`).

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "il/core/mesh.h"
#include "il/scenes/scene.h"

namespace il::scenes {

/// Which axis of an object file points up ("files often are y-up").
enum class UpAxis { X, Y, Z };
std::string_view upAxisName(UpAxis a);
/// @throw ConfigError naming `where` and the value (valid: x, y, z).
UpAxis upAxisFromName(std::string_view name, const std::string& where);
/// @brief Turns `up` onto +z with a right-handed quarter turn (y-up: +90 degrees about x;
/// x-up: -90 degrees about y), so that the other two axes stay horizontal.
Eigen::Matrix3d upRotation(UpAxis up);

/// How the uniform scale is chosen.
enum class FitRule {
  LargestExtent,  ///< largest bounding-box edge equals the template object's largest edge
  Height,         ///< bounding-box height (z, after turning up to +z) equals the template's
  None            ///< keep the file's size (after the unit conversion)
};
std::string_view fitRuleName(FitRule f);
/// @throw ConfigError naming `where` and the value (valid: largest_extent, height, none).
FitRule fitRuleFromName(std::string_view name, const std::string& where);

/// Which point of an object goes where the template's object had the same point (x/y).
enum class Anchor {
  Bounds,  ///< the bounding box's centre
  /// The centre of the opening seen from above (findOpening, core/mesh_probes.h): a pour
  /// keeps a mug's cavity under the nozzle, wherever its handle puts the bounding box.
  /// An object without an opening (a closed box, a dome) uses its bounding box's centre.
  Opening
};
std::string_view anchorName(Anchor a);
/// @throw ConfigError naming `where` and the value (valid: bounds, opening).
Anchor anchorFromName(std::string_view name, const std::string& where);
/// @brief The x/y point of `mesh` (z up) that `anchor` names.
Eigen::Vector2d anchorPoint(const TriangleMesh& mesh, Anchor anchor);

/// How collection objects are put into the template's frame.
struct PlacementSettings {
  UpAxis up = UpAxis::Z;
  FitRule fit = FitRule::LargestExtent;
  Anchor anchor = Anchor::Bounds;
  /// Unit of the object files' coordinates: "m", "cm", "mm", "in", "ft" (matters for fit none).
  std::string units = "m";

  /// @throw ConfigError naming `path`/units and the value when the unit is unknown.
  void validate(const std::string& path) const;
};

/// @brief One arrangement variant: object turned about the up axis, tilted, drivers orbited.
///
/// Angles are whole degrees in [0, 360). The name is `rot_DDD`, `tilt_x_DDD`, `tilt_y_DDD`,
/// `orbit_DDD`, or several joined by '+' in that order (`rot_090+orbit_045`); all zero is the
/// canonical arrangement, named "" (a name such as `rot_000` keeps its name but places the
/// object canonically).
struct Arrangement {
  int rotate_deg = 0;  ///< object about the vertical axis (T1)
  int tilt_x_deg = 0;  ///< object about the world x axis, after rotate (T2)
  int tilt_y_deg = 0;  ///< object about the world y axis, after tilt_x (T2)
  int orbit_deg = 0;   ///< every driver about the object's vertical axis (T3)
  /// The name as given (kept so that `rot_000` stays `rot_000`); empty = canonical.
  std::string label;

  /// The variant's name: `label` when set, else the canonical name built from the angles.
  std::string name() const;
  /// @brief Parses a variant name ("" = canonical).
  /// @throw ConfigError naming `where` and the name when it is not of the form above or an
  ///        angle is outside [0, 360).
  static Arrangement parse(std::string_view name, const std::string& where);
  /// Builds the arrangement for one angle of a generator key ("rotate_deg", "tilt_x_deg",
  /// "tilt_y_deg", "orbit_deg"). @throw ConfigError for another key or angle.
  static Arrangement fromKey(std::string_view key, int degrees, const std::string& where);
};

/// @brief The transform that places `fileMesh` (as loaded, in file units) canonically into the
/// frame of a template object with bounds `templateBounds`, then applies `arrangement`'s
/// rotate and tilts (orbit moves the drivers, see orbitDrivers).
///
/// The object's anchor point (settings.anchor) goes to `templateAnchor` in x/y, which is
/// anchorPoint() of the template's object; by default the centre of `templateBounds`. The
/// variants turn about the vertical line through it.
/// @throw DataError when either box is empty or degenerate for the fit rule (zero extent).
TransformSpec placementTransform(const TriangleMesh& fileMesh, const Aabb& templateBounds,
                                 const PlacementSettings& settings, const Arrangement& arrangement,
                                 std::optional<Eigen::Vector2d> templateAnchor = std::nullopt);

/// @brief Rotates every driver by `degrees` about the vertical axis through (`axis_x`, `axis_y`).
///
/// Moved: rigid keyframes (translation and rotation; the driver's own mesh transform is in
/// its object frame and stays); sph fluid blocks and box emitters (centre turned, extents of
/// the nearest quarter turn so the volume is kept, velocity turned), nozzles (centre and
/// direction), sinks, kill box and box boundaries (the axis-aligned bounds of the turned box:
/// exact at quarter turns, otherwise they contain the turned box), boundary meshes (their
/// transform composed with the turn), the stirrer keyframes, and gravity; skinned drivers
/// loaded from an animation file (their placement transform).
/// @throw ConfigError naming `where`/drivers/k when a driver cannot be moved: a wind tunnel at
///        an angle other than 0 (its inlet is fixed along +x: turn the object with rot_
///        instead), a replay driver (its trajectories are fixed in world space), a skinned
///        rig action (placed from the object or by its own keys), or an unknown type.
void orbitDrivers(std::vector<DriverSpec>& drivers, int degrees, double axis_x, double axis_y,
                  const std::string& where);

/// @brief Moves every driver by `shift` (world, m): what orbitDrivers moves, by a translation
/// instead of a turn, plus skinned rig actions placed by their own keys (the seat, lying
/// surface, walk start or grasp target; their heights with shift.z).
/// @throw ConfigError naming `where`/drivers/k for a rig action still placed from the object
///        (scenes/transfer.h: freezeObjectPlacements gives it explicit keys), a wind tunnel
///        (its inlet and walls are the scene's frame), a replay driver or an unknown type.
void shiftDrivers(std::vector<DriverSpec>& drivers, const Vec3d& shift, const std::string& where);

/// The rotation as the scene format's x-then-y-then-z degrees (inverse of rotationFromDegrees).
std::array<double, 3> degreesFromRotation(const Eigen::Matrix3d& rotation);

}  // namespace il::scenes
