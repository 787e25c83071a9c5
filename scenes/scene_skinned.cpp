#include "il/scenes/scene.h"

// The "skinned" driver of the scene format: reading its JSON object (a procedural rig and
// action, or an animation file) and turning the spec into the driver's settings and model.
// Split from scene.cpp, which reads everything else; the readers both need live in
// scene_readers.h.

#include <algorithm>
#include <array>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>

#include "il/core/error.h"
#include "il/drivers/animation_loader.h"
#include "il/scenes/json_reader.h"
#include "il/scenes/object_placement.h"
#include "il/scenes/scene_readers.h"

namespace il::scenes {
namespace {

using detail::readParticleSeed;
using detail::readTransform;
using detail::unitScale;
using nlohmann::json;

/// The frame of a "skinned" driver's file: its explicit `units` and `up`, or for "auto" the
/// model's own (SkinnedModel::file_*), metres and y where there is no model or the file
/// records none. Rigs are built in metres, +z up.
struct FileFrame {
  double metres_per_unit = 1.0;
  UpAxis up = UpAxis::Y;
};

FileFrame fileFrame(const SkinnedSpec& s, const drivers::SkinnedModel* model) {
  FileFrame f;
  if (s.units != "auto") {
    f.metres_per_unit = unitScale(s.units, "units");
  } else if (model != nullptr && model->file_metres_per_unit > 0.0) {
    f.metres_per_unit = model->file_metres_per_unit;
  }
  if (s.up != "auto") {
    f.up = upAxisFromName(s.up, "up");
  } else if (model != nullptr && model->file_up_axis != 0) {
    f.up = upAxisFromName(std::string(1, model->file_up_axis), "up");
  }
  return f;
}

/// Reads an optional [x, y] key.
void optionalXY(ObjectReader& r, const std::string& key, std::array<double, 2>& out) {
  if (!r.has(key)) {
    r.optional(key, out[0]);  // marks the key as known for finish()
    return;
  }
  const json& v = r.raw(key);
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
    r.fail(key, "must be an array of 2 numbers");
  }
  out = {v[0].get<double>(), v[1].get<double>()};
}

/// Fails when any of `keys` is given together with the derive-from-object switch `flag`.
void exclusiveWith(ObjectReader& r, const std::string& flag,
                   std::initializer_list<const char*> keys) {
  for (const char* k : keys) {
    if (r.has(k)) r.fail(k, "cannot be given with " + flag + " (it derives it from the object)");
  }
}

/// The action parameters of a procedural rig (keys = the action struct's field names).
void readRigAction(ObjectReader& r, SkinnedSpec& s) {
  if (s.action == "sit_down") {
    drivers::SitDownAction& a = s.sit_down;
    r.optional("seat_from_object", s.from_object);
    if (s.from_object) exclusiveWith(r, "seat_from_object", {"seat_xy", "seat_height_metres"});
    optionalXY(r, "seat_xy", a.seat_xy);
    r.optional("seat_height_metres", a.seat_height_metres);
    s.facing_given = r.has("facing_deg");
    r.optional("facing_deg", a.facing_deg);
    a.validate(r.path());
  } else if (s.action == "lie_down") {
    drivers::LieDownAction& a = s.lie_down;
    r.optional("surface_from_object", s.from_object);
    if (s.from_object) {
      exclusiveWith(r, "surface_from_object",
                    {"surface_xy", "surface_height_metres", "surface_length_metres",
                     "surface_width_metres", "axis_deg"});
    }
    optionalXY(r, "surface_xy", a.surface_xy);
    r.optional("surface_height_metres", a.surface_height_metres);
    r.optional("surface_length_metres", a.surface_length_metres);
    r.optional("surface_width_metres", a.surface_width_metres);
    r.optional("axis_deg", a.axis_deg);
    a.validate(r.path());
  } else if (s.action == "walk") {
    drivers::WalkAction& a = s.walk;
    r.optional("path_from_object", s.from_object);
    if (s.from_object) exclusiveWith(r, "path_from_object", {"start_xy", "distance_metres"});
    optionalXY(r, "start_xy", a.start_xy);
    r.optional("heading_deg", a.heading_deg);
    r.optional("distance_metres", a.distance_metres);
    r.optional("step_metres", a.step_metres);
    if (s.from_object) exclusiveWith(r, "path_from_object", {"ground_height_metres"});
    r.optional("ground_height_metres", a.ground_height_metres);
    a.validate(r.path());
  } else {  // side_grasp, top_grasp
    drivers::GraspAction& a = s.grasp;
    r.optional("target_from_object", s.from_object);
    if (s.from_object) {
      exclusiveWith(r, "target_from_object",
                    {"target_base", "target_radius_metres", "target_height_metres"});
    }
    r.optional("target_base", a.target_base);
    r.optional("target_radius_metres", a.target_radius_metres);
    r.optional("target_height_metres", a.target_height_metres);
    r.optional("approach_deg", a.approach_deg);
    r.optional("grasp_height_fraction", a.grasp_height_fraction);
    r.optional("approach_metres", a.approach_metres);
    a.validate(r.path());
  }
}

}  // namespace

namespace detail {

void readSkinnedDriver(ObjectReader& r, DriverSpec& d, const std::filesystem::path& sceneDir,
                       const std::string& file) {
  SkinnedSpec& s = d.skinned;
  if (r.has("rig") && r.has("file")) r.fail("file", "cannot be given with rig (give one)");
  if (!r.has("rig") && !r.has("file")) r.fail("rig", "or file is required");
  if (r.has("file")) {
    d.file =
        std::filesystem::absolute(sceneDir / r.required<std::string>("file")).lexically_normal();
    std::error_code ec;  // a name the system refuses (too long) is a missing file
    if (!std::filesystem::is_regular_file(d.file, ec)) {
      r.fail("file", "names a missing file '" + d.file.string() + "'");
    }
    if (r.has("clip")) {
      const json& c = r.raw("clip");
      if (c.is_string()) {
        s.clip = c.get<std::string>();
      } else if (c.is_number_unsigned()) {
        s.clip_index = c.get<std::size_t>();
      } else {
        r.fail("clip", "must be a clip name or a clip index (integer >= 0)");
      }
    }
    r.optional("units", s.units);
    if (s.units != "auto") unitScale(s.units, file + ": " + r.childPath("units"));
    r.optional("up", s.up);
    if (s.up != "auto") upAxisFromName(s.up, file + ": " + r.childPath("up"));
  } else {
    s.rig = r.required<std::string>("rig");
    const auto rigs = drivers::proceduralRigNames();
    if (std::find(rigs.begin(), rigs.end(), s.rig) == rigs.end()) {
      r.fail("rig", "is '" + s.rig + "' (valid: humanoid, hand)");
    }
    s.action = r.required<std::string>("action");
    const auto actions = drivers::proceduralActionNames(s.rig);
    if (std::find(actions.begin(), actions.end(), s.action) == actions.end()) {
      std::string valid;
      for (const auto& a : actions) valid += (valid.empty() ? "" : ", ") + a;
      r.fail("action",
             "is '" + s.action + "', not an action of rig '" + s.rig + "' (valid: " + valid + ")");
    }
    try {
      readRigAction(r, s);
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      if (what.starts_with(file + ": ")) throw;
      throw ConfigError(file + ": " + what);
    }
  }
  readTransform(r.object("transform"), s.transform);
  r.optional("speed_factor", s.speed_factor);
  const auto optionalSeconds = [&r](const char* key, std::optional<double>& out) {
    double v = 0.0;
    const bool given = r.has(key);
    r.optional(key, v);  // also lists the key among the known ones in messages
    if (given) out = v;
  };
  optionalSeconds("start_seconds", s.start_seconds);
  optionalSeconds("end_seconds", s.end_seconds);
  r.optional("loop", s.loop);
  r.optional("bilateral", s.bilateral);
  r.optional("particle_count", d.particle_count);
  readParticleSeed(r, d);
}

}  // namespace detail

drivers::SkinnedDriverSettings skinnedDriverSettings(const DriverSpec& spec,
                                                     const drivers::SkinnedModel* model) {
  const SkinnedSpec& s = spec.skinned;
  drivers::SkinnedDriverSettings out;
  out.clip = s.clip;
  out.clip_index = s.clip_index;
  out.speed_factor = s.speed_factor;
  out.start_seconds = s.start_seconds;
  out.end_seconds = s.end_seconds;
  out.world_from_model = s.transform.matrix();
  if (!s.rig.empty()) {
    out.world_from_model.scale(static_cast<float>(fileFrame(s, nullptr).metres_per_unit));
  } else {  // a file: its units to metres and its up axis to +z, then the placement
    const FileFrame frame = fileFrame(s, model);
    out.world_from_model.rotate(upRotation(frame.up).cast<float>());
    out.world_from_model.scale(static_cast<float>(frame.metres_per_unit));
  }
  out.particle_count = spec.particle_count;
  out.bilateral = s.bilateral;
  out.loop = s.loop;
  return out;
}

drivers::SkinnedModel skinnedModel(const DriverSpec& spec, const TriangleMesh& object,
                                   const std::string& where) {
  const SkinnedSpec& s = spec.skinned;
  // Messages of the loader and the placement helpers name neither the scene nor the driver.
  const auto within = [&where](const std::string& what) {
    return what.starts_with(where) ? what : where + ": " + what;
  };
  const auto check = [&](const auto& action) {
    try {
      action.validate(where);
    } catch (const ConfigError& e) {
      throw ConfigError(std::string(e.what()) +
                        (s.from_object ? " (derived from the object)" : ""));
    }
  };
  try {
    if (s.rig.empty()) return drivers::loadSkinnedModel(spec.file.string());
    // Rig clips are authored at 1x: the driver's speed_factor plays them faster, which gives
    // the same poses as an action authored with that speed factor (procedural_rig_test).
    // Derived parameters are validated with `where` as their path: "file: /drivers/1/...".
    if (s.action == "sit_down") {
      const auto a = s.from_object
                         ? drivers::sitDownFromObject(object, s.sit_down, !s.facing_given, "object")
                         : s.sit_down;
      check(a);
      return drivers::humanoidSitDown(a);
    }
    if (s.action == "lie_down") {
      const auto a =
          s.from_object ? drivers::lieDownFromObject(object, s.lie_down, "object") : s.lie_down;
      check(a);
      return drivers::humanoidLieDown(a);
    }
    if (s.action == "walk") {
      const auto a = s.from_object ? drivers::walkFromObject(object, s.walk) : s.walk;
      check(a);
      return drivers::humanoidWalk(a);
    }
    const auto a = s.from_object ? drivers::graspFromObject(object, s.grasp) : s.grasp;
    check(a);
    // Fingers always stop at the object's real surface.
    return drivers::handGrasp(
        s.action == "top_grasp" ? drivers::GraspKind::Top : drivers::GraspKind::Side, a, &object);
  } catch (const ConfigError& e) {
    throw ConfigError(within(e.what()));
  } catch (const DataError& e) {
    throw DataError(within(e.what()));
  } catch (const IoError& e) {
    throw IoError(within(e.what()));
  }
}

}  // namespace il::scenes
