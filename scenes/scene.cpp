#include "il/scenes/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/hash.h"
#include "il/core/json.h"
#include "il/core/mesh_io.h"
#include "il/scenes/json_reader.h"
#include "il/scenes/procedural.h"
#include "il/scenes/scene_readers.h"

namespace il::scenes {
namespace detail {

double unitScale(const std::string& units, const std::string& where) {
  if (units == "m") return 1.0;
  if (units == "cm") return 0.01;
  if (units == "mm") return 0.001;
  if (units == "in") return 0.0254;
  if (units == "ft") return 0.3048;
  throw ConfigError(where + " is '" + units + "' (valid: m, cm, mm, in, ft)");
}

void readTransform(ObjectReader r, TransformSpec& t) {
  r.optional("translate", t.translate);
  r.optional("rotate_deg", t.rotate_deg);
  r.optional("scale", t.scale);
  if (!std::isfinite(t.scale) || t.scale <= 0.0) r.fail("scale", "must be finite and > 0");
  for (double v : t.translate) {
    if (!std::isfinite(v)) r.fail("translate", "must be finite");
  }
  for (double v : t.rotate_deg) {
    if (!std::isfinite(v)) r.fail("rotate_deg", "must be finite");
  }
  r.finish();
}

void readParticleSeed(ObjectReader& r, DriverSpec& d) {
  if (!r.has("particle_seed")) return;
  std::uint64_t seed = 0;
  r.optional("particle_seed", seed);
  d.particle_seed = seed;
}

}  // namespace detail

namespace {

using detail::readParticleSeed;
using detail::readTransform;
using detail::unitScale;
using nlohmann::json;

constexpr std::string_view kBuiltinPrefix = "builtin:";

/// Reads `mesh`, `units` and `transform` of an object or rigid driver.
void readMesh(ObjectReader& r, MeshSpec& m, const std::filesystem::path& sceneDir,
              const std::string& file) {
  m.mesh = r.required<std::string>("mesh");
  r.optional("units", m.units);
  unitScale(m.units, file + ": " + r.childPath("units"));
  readTransform(r.object("transform"), m.transform);
  if (m.mesh.starts_with(kBuiltinPrefix)) {
    const auto names = builtinMeshNames();
    // "builtin:<name>[?seed=<n>][&key=value...]" (docs/objects.md).
    const std::string spec = m.mesh.substr(kBuiltinPrefix.size());
    const std::string name = spec.substr(0, spec.find('?'));
    if (std::find(names.begin(), names.end(), name) == names.end()) {
      std::string valid;
      for (const auto& n : names) valid += (valid.empty() ? "" : ", ") + n;
      r.fail("mesh", "names unknown builtin '" + name + "' (valid: " + valid + ")");
    }
    try {
      parseBuiltinSpec(spec);
    } catch (const ConfigError& e) {
      r.fail("mesh", std::string("has a bad parameter: ") + e.what());
    }
  } else {
    m.resolved = std::filesystem::absolute(sceneDir / m.mesh).lexically_normal();
    // Checked here, where the JSON path is known (a boundary's or stirrer's mesh would
    // otherwise fail later, named by its file alone). The error_code overload: a path the
    // system refuses (a name longer than NAME_MAX) is a missing file, not a filesystem_error.
    std::error_code ec;
    if (!std::filesystem::is_regular_file(m.resolved, ec))
      throw IoError(file + ": " + r.childPath("mesh") + ": " + m.resolved.string() +
                    ": no such file");
  }
}

Vec3d toVec(const std::array<double, 3>& a) {
  return Vec3d(a[0], a[1], a[2]);
}

/// Reads an optional 3-vector key into an Eigen vector.
void optionalVec(ObjectReader& r, const std::string& key, Vec3d& out) {
  std::array<double, 3> a{out.x(), out.y(), out.z()};
  r.optional(key, a);
  out = toVec(a);
}

void readSolver(ObjectReader r, sph::SolverSettings& s) {
  r.optional("particle_radius", s.particle_radius);
  r.optional("rest_density", s.rest_density);
  r.optional("particle_volume_factor", s.particle_volume_factor);
  r.optional("kernel", s.kernel);
  r.optional("support_factor", s.support_factor);
  r.optional("pressure_solver", s.pressure_solver);
  r.optional("density_error_percent", s.density_error_percent);
  r.optional("divergence_error_percent", s.divergence_error_percent);
  r.optional("min_iterations", s.min_iterations);
  r.optional("max_iterations", s.max_iterations);
  r.optional("divergence_solve", s.divergence_solve);
  r.optional("warm_start", s.warm_start);
  r.optional("wcsph_stiffness", s.wcsph_stiffness);
  r.optional("wcsph_exponent", s.wcsph_exponent);
  r.optional("viscosity_model", s.viscosity_model);
  r.optional("viscosity", s.viscosity);
  r.optional("boundary_viscosity", s.boundary_viscosity);
  optionalVec(r, "gravity", s.gravity);
  r.optional("cfl_factor", s.cfl_factor);
  r.optional("min_time_step_seconds", s.min_time_step_seconds);
  r.optional("max_time_step_seconds", s.max_time_step_seconds);
  r.optional("sort_interval", s.sort_interval);
  r.optional("boundary_model", s.boundary_model);
  r.optional("boundary_correction", s.boundary_correction);
  r.optional("boundary_min_distance_factor", s.boundary_min_distance_factor);
  r.optional("boundary_rest_distance_factor", s.boundary_rest_distance_factor);
  r.optional("max_pressure_displacement_factor", s.max_pressure_displacement_factor);
  r.optional("max_time_step_growth", s.max_time_step_growth);
  r.optional("memory_limit_gib", s.memory_limit_gib);
  r.finish();
}

sph::RegionBox readRegion(ObjectReader r) {
  sph::RegionBox b;
  b.min = toVec(r.required<std::array<double, 3>>("min"));
  b.max = toVec(r.required<std::array<double, 3>>("max"));
  r.finish();
  return b;
}

void readTiming(ObjectReader& r, sph::EmissionTiming& t) {
  r.optional("start_seconds", t.start_seconds);
  r.optional("stop_seconds", t.stop_seconds);
  r.optional("lifetime_seconds", t.lifetime_seconds);
}

drivers::SphEmitterSettings readEmitter(ObjectReader r) {
  const auto type = r.required<std::string>("type");
  if (type == "box") {
    sph::BoxEmitterSettings e;
    e.min = toVec(r.required<std::array<double, 3>>("min"));
    e.max = toVec(r.required<std::array<double, 3>>("max"));
    optionalVec(r, "velocity", e.velocity);
    r.optional("rate_per_second", e.rate_per_second);
    r.optional("volume_flow_m3_per_second", e.volume_flow_m3_per_second);
    readTiming(r, e.timing);
    r.finish();
    return e;
  }
  if (type == "nozzle") {
    sph::NozzleEmitterSettings e;
    e.centre = toVec(r.required<std::array<double, 3>>("centre"));
    optionalVec(r, "direction", e.direction);
    r.optional("radius_metres", e.radius_metres);
    r.optional("speed_metres_per_second", e.speed_metres_per_second);
    r.optional("volume_flow_m3_per_second", e.volume_flow_m3_per_second);
    readTiming(r, e.timing);
    r.finish();
    return e;
  }
  r.fail("type", "is '" + type + "' (valid: box, nozzle)");
}

std::vector<KeyframeSpec> readKeyframes(ObjectReader& r, const std::string& file) {
  std::vector<KeyframeSpec> out;
  const auto keys = r.array("keyframes");
  if (keys.empty()) r.fail("keyframes", "must hold at least one keyframe");
  for (std::size_t i = 0; i < keys.size(); ++i) {
    ObjectReader k(*keys[i], r.childPath("keyframes") + "/" + std::to_string(i), file);
    KeyframeSpec key;
    key.time_seconds = k.required<double>("time_seconds");
    k.optional("translate", key.translate);
    k.optional("rotate_deg", key.rotate_deg);
    k.finish();
    if (i > 0 && !(key.time_seconds > out.back().time_seconds)) {
      k.fail("time_seconds", "must be greater than the previous keyframe's");
    }
    out.push_back(key);
  }
  return out;
}

void readSphDriver(ObjectReader& r, DriverSpec& d, const std::filesystem::path& sceneDir,
                   const std::string& file) {
  drivers::SphDriverSettings& s = d.sph;
  readSolver(r.object("solver"), s.solver);
  const auto blocks = r.array("fluid_blocks");
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    ObjectReader b(*blocks[i], r.childPath("fluid_blocks") + "/" + std::to_string(i), file);
    drivers::SphFluidBlock block;
    block.min = toVec(b.required<std::array<double, 3>>("min"));
    block.max = toVec(b.required<std::array<double, 3>>("max"));
    optionalVec(b, "velocity", block.velocity);
    b.finish();
    s.fluid_blocks.push_back(block);
  }
  const auto boundaries = r.array("boundaries");
  for (std::size_t i = 0; i < boundaries.size(); ++i) {
    ObjectReader b(*boundaries[i], r.childPath("boundaries") + "/" + std::to_string(i), file);
    SphBoundarySpec spec;
    if (b.has("box")) {
      spec.box = readRegion(b.object("box"));
    } else {
      readMesh(b, spec.shape, sceneDir, file);
    }
    b.optional("container", spec.container);
    b.finish();
    d.boundaries.push_back(spec);
  }
  r.optional("object_is_boundary", d.object_is_boundary);
  const auto emitters = r.array("emitters");
  for (std::size_t i = 0; i < emitters.size(); ++i) {
    s.emitters.push_back(readEmitter(
        ObjectReader(*emitters[i], r.childPath("emitters") + "/" + std::to_string(i), file)));
  }
  const auto sinks = r.array("sinks");
  for (std::size_t i = 0; i < sinks.size(); ++i) {
    s.sinks.push_back(
        readRegion(ObjectReader(*sinks[i], r.childPath("sinks") + "/" + std::to_string(i), file)));
  }
  if (r.has("kill_box")) s.kill_box = readRegion(r.object("kill_box"));
  if (r.has("wind_tunnel")) {
    ObjectReader w = r.object("wind_tunnel");
    sph::WindTunnelSettings t;
    t.min = toVec(w.required<std::array<double, 3>>("min"));
    t.max = toVec(w.required<std::array<double, 3>>("max"));
    w.optional("speed_metres_per_second", t.speed_metres_per_second);
    w.optional("buffer_layers", t.buffer_layers);
    w.optional("fill", t.fill);
    w.optional("walls", t.walls);
    w.finish();
    s.wind_tunnel = t;
  }
  if (r.has("stirrer")) {
    ObjectReader st = r.object("stirrer");
    d.stirrer.emplace();
    readMesh(st, *d.stirrer, sceneDir, file);
    d.keyframes = readKeyframes(st, file);
    st.finish();
    s.stirrer_keyframes = rigidKeyframes(d.keyframes);
  }
  r.optional("tracked_particle_count", s.tracked_particle_count);
  r.optional("duration_seconds", s.duration_seconds);
}

DriverSpec readDriver(ObjectReader r, const std::filesystem::path& sceneDir,
                      const std::string& file, const DriverRegistry& registry,
                      std::vector<std::filesystem::path>& customFiles) {
  DriverSpec d;
  d.type = r.required<std::string>("type");
  if (d.type == "rigid") {
    readMesh(r, d.shape, sceneDir, file);
    r.optional("particle_count", d.particle_count);
    if (d.particle_count == 0) r.fail("particle_count", "must be > 0");
    readParticleSeed(r, d);
    d.keyframes = readKeyframes(r, file);
  } else if (d.type == "replay") {
    d.file =
        std::filesystem::absolute(sceneDir / r.required<std::string>("file")).lexically_normal();
    r.optional("time_offset_seconds", d.time_offset_seconds);
  } else if (d.type == "sph") {
    readSphDriver(r, d, sceneDir, file);
  } else if (d.type == "skinned") {
    detail::readSkinnedDriver(r, d, sceneDir, file);
  } else if (const DriverReader* reader = registry.find(d.type)) {
    d.custom = (*reader)(r, DriverLoadContext{sceneDir, &customFiles});
    if (!d.custom) r.fail("type", "'" + d.type + "': the registered reader returned no factory");
  } else {
    std::string valid;
    for (const std::string& t : registry.types()) valid += (valid.empty() ? "" : ", ") + t;
    r.fail("type", "is '" + d.type + "' (valid: " + valid + ")");
  }
  r.finish();
  return d;
}

/// Runs a settings struct's own validate() and prefixes the file name to its message.
template <typename Settings>
void validateIn(const Settings& s, const std::string& path, const std::string& file) {
  try {
    s.validate(path);
  } catch (const ConfigError& e) {
    throw ConfigError(file + ": " + e.what());
  }
}

}  // namespace

Quatf rotationFromDegrees(const std::array<double, 3>& deg) {
  const double k = std::numbers::pi / 180.0;
  const Eigen::Quaterniond q = Eigen::AngleAxisd(deg[2] * k, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(deg[1] * k, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(deg[0] * k, Eigen::Vector3d::UnitX());
  return q.cast<float>();
}

std::vector<drivers::RigidKeyframe> rigidKeyframes(const std::vector<KeyframeSpec>& keys) {
  std::vector<drivers::RigidKeyframe> out;
  out.reserve(keys.size());
  for (const KeyframeSpec& k : keys) {
    drivers::RigidKeyframe key;
    key.time_seconds = k.time_seconds;
    key.translation = toVec(k.translate).cast<float>();
    key.rotation = rotationFromDegrees(k.rotate_deg);
    out.push_back(key);
  }
  return out;
}

Affine3f TransformSpec::matrix() const {
  Affine3f m = Affine3f::Identity();
  m.translate(Vec3f(static_cast<float>(translate[0]), static_cast<float>(translate[1]),
                    static_cast<float>(translate[2])));
  m.rotate(rotationFromDegrees(rotate_deg));
  m.scale(static_cast<float>(scale));
  return m;
}

TriangleMesh MeshSpec::load() const {
  TriangleMesh m;
  if (mesh.starts_with(kBuiltinPrefix)) {
    m = builtinMesh(mesh.substr(kBuiltinPrefix.size()));
  } else {
    m = loadMesh(resolved);
  }
  Affine3f placement = transform.matrix();
  placement.scale(static_cast<float>(unitScale(units, "units")));
  m.transform(placement);
  m.validate(mesh);
  return m;
}

Scene parseScene(const std::string& text, const std::filesystem::path& source,
                 const DriverRegistry& registry) {
  const std::string file = source.string();
  const json j = parseJson(text, file);
  if (const std::string kind = jsonDocumentKind(j);
      kind == "a dataset spec" || kind == "a signature") {
    throw ConfigError(
        file + ": " + kind + ", not a scene (" +
        (kind == "a signature" ? "`landscape info` reads it" : "`landscape dataset` runs it") +
        ")");
  }
  const std::filesystem::path dir = std::filesystem::absolute(source).parent_path();
  Scene s;
  s.source = source;
  ObjectReader root(j, "", file);
  s.name = source.stem().string();
  root.optional("name", s.name);
  root.optional("description", s.description);
  root.optional("seed", s.seed);
  if (root.has("driver_seed")) {
    const nlohmann::json& v = root.raw("driver_seed");
    if (v.is_string()) {
      if (v != "run")
        root.fail("driver_seed", "is " + v.dump() + " (valid: an integer >= 0 or \"run\")");
      s.driver_seed_from_run = true;
    } else {
      std::uint64_t seed = 0;
      root.optional("driver_seed", seed);
      s.driver_seed = seed;
    }
  }

  ObjectReader object = root.object("object");
  readMesh(object, s.object, dir, file);
  object.finish();

  ObjectReader space = root.object("interaction_space");
  space.optional("margin", s.interaction_space.margin);
  if (space.has("min") != space.has("max")) {
    space.fail(space.has("min") ? "max" : "min", "is required when the other corner is given");
  }
  if (space.has("min")) {
    s.interaction_space.min.emplace();
    s.interaction_space.max.emplace();
    space.optional("min", *s.interaction_space.min);
    space.optional("max", *s.interaction_space.max);
  }
  if (!std::isfinite(s.interaction_space.margin) || s.interaction_space.margin < 0.0) {
    space.fail("margin", "must be finite and >= 0");
  }
  space.finish();

  const auto drivers = root.array("drivers");
  if (drivers.empty()) root.fail("drivers", "must hold at least one driver");
  std::vector<std::filesystem::path> customFiles;  // read by custom drivers: hashed
  for (std::size_t i = 0; i < drivers.size(); ++i) {
    s.drivers.push_back(readDriver(ObjectReader(*drivers[i], "/drivers/" + std::to_string(i), file),
                                   dir, file, registry, customFiles));
    if (s.drivers.back().type == "sph") {
      validateIn(s.drivers.back().sph, "/drivers/" + std::to_string(i), file);
    }
    if (s.drivers.back().type == "skinned") {
      validateIn(skinnedDriverSettings(s.drivers.back()), "/drivers/" + std::to_string(i), file);
    }
  }

  ObjectReader capture = root.object("capture");
  capture.optional("dt_seconds", s.capture.dt_seconds);
  capture.optional("duration_seconds", s.capture.duration_seconds);
  capture.optional("max_samples", s.capture.max_samples);
  capture.optional("allow_empty", s.capture.allow_empty);
  capture.finish();
  validateIn(s.capture, "/capture", file);

  ObjectReader landscape = root.object("landscape");
  ObjectReader sensors = landscape.object("sensors");
  sensors.optional("sample_distance", s.sensors.sample_distance);
  sensors.optional("max_depth", s.sensors.max_depth);
  sensors.optional("darts_per_sample", s.sensors.darts_per_sample);
  sensors.finish();
  validateIn(s.sensors, "/landscape/sensors", file);

  ObjectReader encoder = landscape.object("encoder");
  encoder.optional("field_resolution", s.encoder.field_resolution);
  std::string mode(landscape::fieldModeName(s.encoder.field_mode));
  encoder.optional("field_mode", mode);
  try {
    s.encoder.field_mode = landscape::fieldModeFromName(mode);
  } catch (const ConfigError& e) {
    encoder.fail("field_mode", e.what());
  }
  encoder.optional("bins", s.encoder.bins);
  encoder.optional("time_spans", s.encoder.time_spans);
  ObjectReader scales = encoder.object("scales");
  for (int a = 0; a < landscape::kScaledAttributeCount; ++a) {
    scales.optional(std::string(landscape::attributeName(landscape::Attribute(a))),
                    s.encoder.scales[a]);
  }
  scales.finish();
  encoder.finish();
  landscape.finish();
  validateIn(s.encoder, "/landscape/encoder", file);

  ObjectReader output = root.object("output");
  output.optional("object_vtk", s.output.object_vtk);
  output.optional("sensors_vtk", s.output.sensors_vtk);
  output.optional("trajectories_vtk", s.output.trajectories_vtk);
  output.optional("preview_png", s.output.preview_png);
  output.optional("fields_vdb", s.output.fields_vdb);
  output.optional("fields_vtk", s.output.fields_vtk);
  output.optional("sensor_index_vdb", s.output.sensor_index_vdb);
  output.optional("particles_vtk_fps", s.output.particles_vtk_fps);
  if (!std::isfinite(s.output.particles_vtk_fps) || s.output.particles_vtk_fps < 0.0) {
    output.fail("particles_vtk_fps", "must be finite and >= 0");
  }
  output.finish();
  root.finish();

  // Identity of the inputs: canonical JSON (sorted keys, no whitespace) plus every file read.
  Hasher hasher;
  hasher.update(j.dump());
  if (!s.object.resolved.empty()) hasher.updateFile(s.object.resolved);
  for (const DriverSpec& d : s.drivers) {
    if (!d.shape.resolved.empty()) hasher.updateFile(d.shape.resolved);
    if (!d.file.empty()) hasher.updateFile(d.file);
    for (const SphBoundarySpec& b : d.boundaries) {
      if (!b.shape.resolved.empty()) hasher.updateFile(b.shape.resolved);
    }
    if (d.stirrer && !d.stirrer->resolved.empty()) hasher.updateFile(d.stirrer->resolved);
  }
  for (const auto& f : customFiles) hasher.updateFile(f);
  s.hash = hasher.hex();
  return s;
}

std::string applyOverrides(const std::string& text, const std::vector<std::string>& overrides,
                           const std::string& source) {
  if (overrides.empty()) return text;
  nlohmann::ordered_json doc = parseJson<nlohmann::ordered_json>(text, source);
  for (const std::string& item : overrides) {
    const std::string where = "--set '" + item + "'";
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw ConfigError(where + ": expected pointer=value, e.g. capture/duration_seconds=1");
    }
    std::string pointer(item, 0, eq);
    if (pointer[0] != '/') pointer = std::string(1, '/').append(pointer);
    const std::string valueText = item.substr(eq + 1);
    nlohmann::ordered_json value;
    try {
      value = parseJson<nlohmann::ordered_json>(valueText, where);
    } catch (const IoError&) {
      value = valueText;  // not JSON: the text itself, e.g. a mesh name
    }
    // Walked by hand rather than with json_pointer: nlohmann would fill a skipped array
    // index with nulls and turn a number into an object without a word.
    nlohmann::ordered_json* node = &doc;
    std::string walked;
    std::size_t pos = 1;
    while (pos <= pointer.size()) {
      const std::size_t next = std::min(pointer.find('/', pos), pointer.size());
      std::string token;  // with RFC 6901's escapes ~1 = '/' and ~0 = '~' undone
      for (std::size_t k = pos; k < next; ++k) {
        if (pointer[k] == '~' && k + 1 < next && (pointer[k + 1] == '0' || pointer[k + 1] == '1')) {
          token += pointer[++k] == '1' ? '/' : '~';
        } else {
          token += pointer[k];
        }
      }
      if (token.empty()) throw ConfigError(where + ": empty key in " + pointer);
      if (node->is_array()) {
        const bool digits = token.find_first_not_of("0123456789") == std::string::npos;
        if (!digits || token.size() > 18 || std::stoull(token) >= node->size()) {
          throw ConfigError(where + ": " + (walked.empty() ? "/" : walked) + " has " +
                            std::to_string(node->size()) + " elements; no element '" + token + "'");
        }
        node = &(*node)[std::stoull(token)];
      } else if (node->is_object() || node->is_null()) {
        node = &(*node)[token];
      } else {
        throw ConfigError(where + ": " + walked + " is " + node->type_name() +
                          ", not an object or array");
      }
      walked += "/" + token;
      pos = next + 1;
    }
    *node = std::move(value);
  }
  return doc.dump(2);
}

Scene loadScene(const std::filesystem::path& path, const DriverRegistry& drivers) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw IoError(path.string() + ": no such scene file");
  return parseScene(readFile(path), path, drivers);
}

std::filesystem::path sceneLibraryDir() {
  if (const char* env = std::getenv("IL_SCENE_LIBRARY")) return env;
  // An installed program (<prefix>/bin/landscape) finds the installed library beside it,
  // wherever the tree was installed to (`cmake --install --prefix` decides after the build).
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto installed =
        exe.parent_path().parent_path() / "share/interaction_landscapes/scenes/library";
    if (std::filesystem::is_directory(installed, ec)) return installed;
  }
  return IL_SCENE_LIBRARY_DIR;
}

std::filesystem::path datasetLibraryDir() {
  return sceneLibraryDir().parent_path() / "datasets";
}

std::filesystem::path resolveScenePath(const std::string& nameOrPath) {
  std::error_code ec;  // a name the system refuses (too long) is no scene, not a throw
  if (std::filesystem::exists(nameOrPath, ec)) return nameOrPath;
  const auto library = sceneLibraryDir() / (nameOrPath + ".json");
  if (!nameOrPath.ends_with(".json") && std::filesystem::exists(library, ec)) return library;
  throw IoError(nameOrPath + ": no such scene file or library scene (library: " +
                sceneLibraryDir().string() + ")");
}

}  // namespace il::scenes
