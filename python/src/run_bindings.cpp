// run_scene, run_pipeline and DriverRegistry: `landscape run` (apps/cmd_run.cpp) and the one
// pipeline entry (scenes::runPipeline) from Python, with the GIL released while C++ runs.
#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <nlohmann/json.hpp>

#include "bindings.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/scenes/runner.h"
#include "il/scenes/scene.h"
#include "py_driver.h"

namespace il::python {
namespace {

using nlohmann::json;

/// What a Python factory of a scene-file driver type gets besides the driver's settings.
struct DriverContext {
  std::uint64_t seed = 0;
  py::object object;  ///< (vertices float32 (n, 3), triangles uint32 (m, 3)), world frame
  std::string where;
  std::string frames_dir;
  double frames_per_second = 0.0;
};

/// The Python DriverRegistry: type name -> factory(settings: dict, context) -> driver.
struct PyDriverRegistry {
  py::dict factories;
};

py::object meshArrays(const TriangleMesh& mesh) {
  const auto nv = static_cast<py::ssize_t>(mesh.vertices.size());
  const auto nt = static_cast<py::ssize_t>(mesh.triangles.size());
  py::array_t<float> vertices({nv, py::ssize_t{3}});
  py::array_t<std::uint32_t> triangles({nt, py::ssize_t{3}});
  std::memcpy(vertices.mutable_data(), mesh.vertices.data(), mesh.vertices.size() * sizeof(Vec3f));
  std::memcpy(triangles.mutable_data(), mesh.triangles.data(),
              mesh.triangles.size() * sizeof(mesh.triangles[0]));
  return py::make_tuple(vertices, triangles);
}

/// A JSON value as Python objects (json.loads of its text: numbers round-trip exactly).
py::object toPython(const json& value) {
  return py::module_::import("json").attr("loads")(value.dump());
}

/// JSON text of a dict (numpy scalars and arrays allowed; NaN and inf are not JSON).
std::string dictToJson(py::handle dict) {
  py::cpp_function fallback([](py::handle o) -> py::object {
    if (py::hasattr(o, "tolist")) return o.attr("tolist")();
    if (py::hasattr(o, "__fspath__")) return py::module_::import("os").attr("fspath")(o);
    throw py::type_error("scene dict: " + std::string(py::str(py::type::of(o).attr("__name__"))) +
                         " is not JSON serialisable");
  });
  return py::module_::import("json")
      .attr("dumps")(dict, py::arg("allow_nan") = false, py::arg("default") = fallback)
      .cast<std::string>();
}

/// @brief The C++ registry for one scene parse: every Python type with a reader that hands
/// the driver's keys to its factory as a dict. `doc` is the same scene text parsed here, so
/// that the reader knows which keys the driver object holds (ObjectReader lists none).
scenes::DriverRegistry registryFor(py::handle drivers, const json* doc) {
  scenes::DriverRegistry registry;
  if (drivers.is_none()) return registry;
  if (!py::isinstance<PyDriverRegistry>(drivers)) {
    throw py::type_error("drivers must be an interaction_landscapes.DriverRegistry");
  }
  for (const auto& [type, factory] : drivers.cast<const PyDriverRegistry&>().factories) {
    SharedObject shared(py::reinterpret_borrow<py::object>(factory));
    registry.add(
        py::str(type), [shared, doc](scenes::ObjectReader& r, const scenes::DriverLoadContext&) {
          // Called by parseScene, which runs with the GIL held.
          py::dict settings;
          const json& node = doc->at(json::json_pointer(r.path()));
          for (const auto& [key, unused] : node.items()) {
            if (key != "type") settings[py::str(key)] = toPython(r.raw(key));
          }
          SharedObject keys(std::move(settings));
          return scenes::DriverFactory([shared, keys](const scenes::DriverBuildContext& built)
                                           -> std::unique_ptr<drivers::MotionDriver> {
            py::gil_scoped_acquire gil;
            DriverContext context{built.seed, meshArrays(*built.object), built.where,
                                  built.frames_dir.string(), built.frames_per_second};
            py::object made = shared.get()(py::module_::import("copy").attr("deepcopy")(keys.get()),
                                           py::cast(std::move(context)));
            if (made.is_none()) return nullptr;  // the runner reports "built no driver"
            return adoptDriver(std::move(made), built.where);
          });
        });
  }
  return registry;
}

/// The scene text and its source path of run_scene's first argument.
std::pair<std::string, std::filesystem::path> sceneText(py::handle scene) {
  if (py::isinstance<py::dict>(scene)) {
    // Relative paths resolve against the current folder (parseScene uses the source's).
    return {dictToJson(scene), std::filesystem::path("<dict>")};
  }
  if (!isPathLike(scene)) {
    throw py::type_error("run_scene: expected a scene file, a library scene name or a dict");
  }
  const std::filesystem::path path = scenes::resolveScenePath(toPath(scene).string());
  return {readFile(path), path};
}

json parseOrNull(const std::string& text) {
  // Invalid JSON is parseScene's to report (IoError naming the file); no reader runs then.
  return json::parse(text, nullptr, /*allow_exceptions=*/false);
}

PySignature runScene(py::handle scene, std::optional<std::size_t> threads,
                     std::optional<std::uint64_t> seed, py::handle out, bool visuals,
                     py::object progress, py::handle drivers) {
  const auto [text, source] = sceneText(scene);
  const json doc = parseOrNull(text);
  const scenes::Scene parsed = scenes::parseScene(text, source, registryFor(drivers, &doc));
  scenes::RunOptions options;
  if (!out.is_none()) options.output_dir = toPath(out);
  options.seed = seed;
  options.write_visuals = visuals;
  options.progress = progressFrom(std::move(progress));
  const ThreadLimit limit(threads);
  scenes::RunResult result;
  {
    py::gil_scoped_release release;
    result = scenes::runScene(parsed, options);
  }
  return PySignature{std::move(result.signature),
                     RunInfo{result.timings, result.samples, result.recorder_bytes}};
}

TriangleMesh meshFrom(py::handle object) {
  if (isPathLike(object)) {
    scenes::MeshSpec spec;
    spec.mesh = toPath(object).string();
    if (!spec.mesh.starts_with("builtin:")) spec.resolved = std::filesystem::absolute(spec.mesh);
    return spec.load();
  }
  if (!py::isinstance<py::sequence>(object) || py::len(object) != 2) {
    throw py::type_error(
        "object: expected a mesh file, a 'builtin:<name>' spec or (vertices, triangles)");
  }
  const auto items = py::reinterpret_borrow<py::sequence>(object);
  const auto vertices =
      py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(items[0]);
  const auto triangles =
      py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(items[1]);
  if (!vertices || !triangles) throw py::error_already_set();
  if (vertices.ndim() != 2 || vertices.shape(1) != 3 || triangles.ndim() != 2 ||
      triangles.shape(1) != 3) {
    throw DataError("object arrays: vertices must be (n, 3) and triangles (m, 3)");
  }
  TriangleMesh mesh;
  const auto v = vertices.unchecked<2>();
  for (py::ssize_t i = 0; i < v.shape(0); ++i)
    mesh.vertices.emplace_back(v(i, 0), v(i, 1), v(i, 2));
  const auto t = triangles.unchecked<2>();
  mesh.triangles.resize(static_cast<std::size_t>(triangles.shape(0)));
  for (py::ssize_t i = 0; i < t.shape(0); ++i) {
    for (int c = 0; c < 3; ++c) {
      const std::int64_t index = t(i, c);
      if (index < 0 || index >= vertices.shape(0)) {
        throw DataError("object arrays: triangle " + std::to_string(i) + " names vertex " +
                        std::to_string(index) + " of " + std::to_string(vertices.shape(0)));
      }
      mesh.triangles[i][c] = static_cast<std::uint32_t>(index);
    }
  }
  mesh.validate("object arrays");
  return mesh;
}

/// @brief Landscape settings from None (defaults), a dict with a scene's `interaction_space`,
/// `capture` and `landscape` keys, or a scene file / library name (those keys of it).
///
/// Read by parseScene itself, on a scene made of those keys plus a placeholder object and
/// driver, so that every default, check and message is the scene format's.
scenes::LandscapeSettings settingsFrom(py::handle settings) {
  static const std::vector<std::string> kKeys{"interaction_space", "capture", "landscape"};
  if (settings.is_none()) return {};
  json given;
  std::filesystem::path source;
  if (py::isinstance<py::dict>(settings)) {
    source = "settings";
    given = json::parse(dictToJson(settings));
    for (const auto& [key, unused] : given.items()) {
      if (std::find(kKeys.begin(), kKeys.end(), key) == kKeys.end()) {
        throw ConfigError("settings: /" + key +
                          ": unknown key (known here: capture, interaction_space, landscape)");
      }
    }
  } else if (isPathLike(settings)) {
    source = scenes::resolveScenePath(toPath(settings).string());
    given = parseOrNull(readFile(source));
    if (given.is_discarded()) (void)scenes::loadScene(source);  // throws the file's JSON error
    if (!given.is_object()) throw ConfigError(source.string() + ": / must be an object");
  } else {
    throw py::type_error("settings: expected None, a dict or a scene file");
  }
  constexpr const char* kPlaceholder = "python-settings-placeholder";
  json scene = {{"object", {{"mesh", "builtin:sphere"}}},
                {"drivers", json::array({{{"type", kPlaceholder}}})}};
  for (const std::string& key : kKeys) {
    if (given.contains(key)) scene[key] = given[key];
  }
  scenes::DriverRegistry registry;
  registry.add(kPlaceholder, [](scenes::ObjectReader&, const scenes::DriverLoadContext&) {
    return scenes::DriverFactory([](const scenes::DriverBuildContext&) { return nullptr; });
  });
  return scenes::parseScene(scene.dump(), source, registry).landscapeSettings();
}

PySignature runPipeline(py::handle object, py::object driver, py::handle settings,
                        std::optional<std::string> name, std::uint64_t seed,
                        std::optional<std::size_t> threads, py::object progress) {
  const TriangleMesh mesh = meshFrom(object);
  const scenes::LandscapeSettings landscape = settingsFrom(settings);
  std::unique_ptr<drivers::MotionDriver> adapted;
  drivers::MotionDriver* run = nullptr;
  if (py::isinstance<drivers::MotionDriver>(driver)) {
    run = &driver.cast<drivers::MotionDriver&>();  // kept alive by the argument
  } else {
    adapted = std::make_unique<PyDriver>(driver, "");
    run = adapted.get();
  }
  landscape::SignatureIdentity identity{name.value_or(run->kind()), "", seed};
  scenes::PipelineOptions options;
  options.progress = progressFrom(std::move(progress));
  const ThreadLimit limit(threads);
  scenes::PipelineResult result;
  {
    py::gil_scoped_release release;
    result = scenes::runPipeline(mesh, landscape, *run, identity, options);
  }
  return PySignature{
      std::move(result.signature),
      RunInfo{result.timings, result.recorder->samples().size(), result.recorder->memoryBytes()}};
}

}  // namespace

void bindRun(py::module_& m) {
  py::class_<DriverContext>(m, "DriverContext",
                            "What a scene-file driver factory gets besides its settings.")
      .def_readonly("seed", &DriverContext::seed,
                    "This driver's seed, derived from the run seed and the driver's index.")
      .def_readonly("object", &DriverContext::object,
                    "The placed scene object: (vertices float32 (n, 3), triangles uint32 (m, 3)).")
      .def_readonly("where", &DriverContext::where, "'scene.json: /drivers/0', for messages.")
      .def_readonly("frames_dir", &DriverContext::frames_dir,
                    "Folder for the driver's own visual frames, '' when the run writes none.")
      .def_readonly("frames_per_second", &DriverContext::frames_per_second);

  py::class_<PyDriverRegistry>(m, "DriverRegistry",
                               "Driver types that scene files may name besides the built-in "
                               "ones (rigid, replay, sph, skinned).")
      .def(py::init<>())
      .def(
          "add",
          [](PyDriverRegistry& self, const std::string& type, py::object factory) {
            if (!PyCallable_Check(factory.ptr())) {
              throw py::type_error("DriverRegistry.add: the factory of '" + type +
                                   "' is not callable");
            }
            // The library's checks and messages (empty, built-in or repeated names).
            scenes::DriverRegistry check;
            for (const auto& [known, unused] : self.factories) {
              check.add(py::str(known),
                        [](scenes::ObjectReader&, const scenes::DriverLoadContext&) {
                          return scenes::DriverFactory();
                        });
            }
            check.add(type, [](scenes::ObjectReader&, const scenes::DriverLoadContext&) {
              return scenes::DriverFactory();
            });
            self.factories[py::str(type)] = factory;
            return &self;
          },
          py::arg("type"), py::arg("factory"), py::return_value_policy::reference,
          "Adds a type: factory(settings: dict, context: DriverContext) returns the driver "
          "(a Python driver or a native one) for one run.")
      .def_property_readonly("types",
                             [](const PyDriverRegistry& self) {
                               std::vector<std::string> out;
                               for (const auto& [type, unused] : self.factories) {
                                 out.push_back(py::str(type));
                               }
                               std::sort(out.begin(), out.end());
                               return out;
                             })
      .def("__contains__", [](const PyDriverRegistry& self, const std::string& type) {
        return self.factories.contains(type);
      });

  m.def("run_scene", &runScene, py::arg("scene"), py::kw_only(), py::arg("threads") = py::none(),
        py::arg("seed") = py::none(), py::arg("out") = py::none(), py::arg("visuals") = true,
        py::arg("progress") = py::none(), py::arg("drivers") = py::none(),
        "Runs a scene as `landscape run` does and returns its Signature. scene: a file, a "
        "library scene name or a dict of the scene format. out: folder for the signature "
        "files, run.json and (visuals=True) the visual files; None writes nothing.");
  m.def("run_pipeline", &runPipeline, py::arg("object"), py::arg("driver"), py::kw_only(),
        py::arg("settings") = py::none(), py::arg("name") = py::none(), py::arg("seed") = 0,
        py::arg("threads") = py::none(), py::arg("progress") = py::none(),
        "Captures `driver` around `object` (a mesh file, 'builtin:<name>' or (vertices, "
        "triangles)) with scenes::runPipeline and returns the Signature.");
  m.def("driver_seed", &scenes::driverSeed, py::arg("run_seed"), py::arg("driver_index"),
        "The seed a scene run with `run_seed` gives its driver number `driver_index` "
        "(DriverContext.seed), so that a driver built by hand reproduces a scene run.");
  m.def(
      "scene_library_dir", [] { return scenes::sceneLibraryDir().string(); },
      "The folder of the library scenes ($IL_SCENE_LIBRARY when set).");
  m.def(
      "resolve_scene", [](const std::string& s) { return scenes::resolveScenePath(s).string(); },
      py::arg("name_or_path"), "The file of a scene argument (a path or a library scene name).");
}

}  // namespace il::python
