// `landscape run`, `compare` and `info`: one scene, one or two signatures.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "il/analysis/weight_fitting.h"
#include "il/apps/command.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/json.h"
#include "il/core/mesh_io.h"
#include "il/core/mesh_probes.h"
#include "il/core/mesh_topology.h"
#include "il/core/system_memory.h"
#include "il/drivers/animation_loader.h"
#include "il/landscape/signature.h"
#include "il/landscape/signature_io.h"
#include "il/scenes/runner.h"
#include "il/scenes/scene.h"

namespace il::apps {
namespace {

void printInfo(const landscape::Signature& sig, const std::string& path) {
  std::cout << path << "\n"
            << "  scene           " << sig.scene_name << " (hash " << sig.scene_hash << ")\n"
            << "  seed            " << sig.seed << "\n"
            << "  format version  " << sig.format_version << "\n"
            << "  field           " << sig.settings.field_resolution << "^3 cells, "
            << landscape::fieldModeName(sig.settings.field_mode) << "\n"
            << "  histograms      " << sig.settings.bins << " bins, " << sig.settings.time_spans
            << " time spans\n"
            << "  sensors         " << sig.stats.sensors << " (" << sig.stats.surface_samples
            << " surface samples, c = " << sig.settings.sample_distance << ", depth "
            << sig.settings.max_depth << ")\n"
            << "  capture         " << sig.stats.frames << " frames at "
            << sig.settings.capture_dt_seconds << " s, " << sig.stats.particles
            << " particles seen\n";
  std::cout << "  spans           end_time  samples  active_sensors\n";
  for (std::size_t k = 0; k < sig.spans.size(); ++k) {
    const auto& s = sig.spans[k];
    std::printf("    %3zu        %9.3f %8llu %8llu\n", k, s.end_time_seconds,
                static_cast<unsigned long long>(s.samples),
                static_cast<unsigned long long>(s.active_sensors));
  }
  std::cout << "  full-capture histograms (mean of mapped value):\n";
  for (int a = 0; a < landscape::kAttributeCount; ++a) {
    const auto& h = sig.full().histograms[a];
    double mean = 0.0;
    for (std::size_t b = 0; b < h.size(); ++b) mean += h[b] * (b + 0.5) / h.size();
    std::printf("    %-18s %.4f\n",
                std::string(landscape::attributeName(landscape::Attribute(a))).c_str(), mean);
  }
}

struct RunArgs {
  std::string scene = "pour_cup";
  std::string output = "out";
  bool no_visuals = false;
  bool dry_run = false;
  std::vector<std::string> sets;
};

/// `run --dry-run`: everything a run sets up, printed; nothing written.
void printPlan(const scenes::Scene& scene, const scenes::ScenePlan& plan) {
  const Aabb& b = plan.interaction_space;
  std::printf("scene %s (%s)\n", scene.name.c_str(), scene.source.string().c_str());
  std::printf("  object            %zu vertices, %zu triangles\n", plan.object_vertices,
              plan.object_triangles);
  std::printf("  interaction space [%.3g, %.3g] x [%.3g, %.3g] x [%.3g, %.3g] m\n", b.min().x(),
              b.max().x(), b.min().y(), b.max().y(), b.min().z(), b.max().z());
  std::printf("  sensors           %zu (%zu surface samples, c = %g, depth <= %d)\n", plan.sensors,
              plan.surface_samples, scene.sensors.sample_distance, scene.sensors.max_depth);
  std::printf("  capture           %zu frames, %g s every %g s\n", plan.frames,
              scene.capture.duration_seconds, scene.capture.dt_seconds);
  for (std::size_t i = 0; i < plan.drivers.size(); ++i) {
    const scenes::DriverPlan& d = plan.drivers[i];
    std::printf("  driver %zu          %s, %zu motion particles at t = 0", i, d.kind.c_str(),
                d.motion_particles);
    if (d.kind == "sph") {
      std::printf(
          "\n                    %zu fluid + %zu boundary particles (solver %s); inflow adds "
          "%.0f over the capture; peak memory at most about %s",
          d.fluid_particles, d.boundary_particles, formatBytes(d.solver_bytes).c_str(),
          d.inflow_particles, formatBytes(d.peak_bytes_estimate).c_str());
    }
    std::printf("\n");
  }
  std::printf(
      "  samples           at most %s (every motion particle in the space at every "
      "frame)\n",
      formatBytes(plan.sample_bytes_bound).c_str());
  for (const std::string& w : plan.warnings) std::printf("  warning: %s\n", w.c_str());
}

scenes::Scene loadRunScene(const RunArgs& args, const CommonOptions& common) {
  const std::filesystem::path path = scenes::resolveScenePath(args.scene);
  if (args.sets.empty()) return scenes::loadScene(path, common.drivers);
  if (!std::filesystem::exists(path)) throw IoError(path.string() + ": no such scene file");
  return scenes::parseScene(scenes::applyOverrides(readFile(path), args.sets, path.string()), path,
                            common.drivers);
}

void runScene(const RunArgs& args, const CommonOptions& common) {
  const scenes::Scene scene = loadRunScene(args, common);
  if (args.dry_run) {
    printPlan(scene, scenes::planScene(scene, common.seed));
    return;
  }
  scenes::RunOptions options;
  options.output_dir = args.output;
  options.seed = common.seed;
  options.write_visuals = !args.no_visuals;
  options.progress = makeProgressPrinter(common.quiet);
  options.warn = [](const std::string& w) { std::cerr << "warning: " << w << "\n"; };
  const scenes::RunResult result = scenes::runScene(scene, options);
  const auto& sig = result.signature;
  std::cout << "scene " << scene.name << ": " << sig.stats.sensors << " sensors, " << result.samples
            << " samples (" << result.recorder_bytes / (1 << 20) << " MiB), "
            << sig.full().active_sensors << " active sensors\n"
            << "timings: sensors " << result.timings.sensors << " s, capture "
            << result.timings.capture << " s, encode " << result.timings.encode << " s, write "
            << result.timings.write << " s\n"
            << "wrote " << (std::filesystem::path(args.output) / "signature.sig.json").string()
            << "\n";
}

struct CompareArgs {
  std::string a, b, weights, weights_file;
  int span = -1;
  bool detail = false;
};

void compareSignatures(const CompareArgs& args) {
  const auto a = landscape::readSignature(args.a);
  const auto b = landscape::readSignature(args.b);
  landscape::AttributeWeights w;
  if (!args.weights_file.empty()) w = analysis::readWeightsFile(args.weights_file);
  // --weights overrides single attributes of the defaults or of the file's weights.
  if (!args.weights.empty()) w = analysis::parseWeightSpec(args.weights, "--weights", w);
  const double d = landscape::distance(a, b, w, args.span);
  std::printf("%.9g\n", d);
  if (!args.detail) return;
  const auto& ha = args.span < 0 ? a.full() : a.spans[args.span];
  const auto& hb = args.span < 0 ? b.full() : b.spans[args.span];
  for (int i = 0; i < landscape::kAttributeCount; ++i) {
    std::printf("  %-18s D_B = %.6f  weight %.3f\n",
                std::string(landscape::attributeName(landscape::Attribute(i))).c_str(),
                landscape::bhattacharyyaDistance(ha.histograms[i], hb.histograms[i]), w.w[i]);
  }
}

/// `path`'s extension in lower case, for telling signatures and JSON files apart.
std::string extensionOf(const std::filesystem::path& path) {
  std::string e = path.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

void printBounds(const TriangleMesh& mesh, const char* unit) {
  const Aabb b = mesh.bounds();
  const Vec3f s = b.sizes();
  std::printf(
      "  bounds            [%.4g, %.4g] x [%.4g, %.4g] x [%.4g, %.4g] %s (size %.4g x %.4g x "
      "%.4g)\n",
      b.min().x(), b.max().x(), b.min().y(), b.max().y(), b.min().z(), b.max().z(), unit, s.x(),
      s.y(), s.z());
}

void printTopology(const TriangleMesh& mesh) {
  const MeshTopology t = analyseTopology(mesh);
  std::printf("  vertices          %zu (%zu after welding coincident ones)\n", mesh.vertexCount(),
              t.vertices);
  std::printf("  triangles         %zu, area %.4g\n", mesh.triangleCount(), mesh.area());
  if (t.closed()) {
    std::printf(
        "  surface           closed, %zu component%s: an SPH solid or container, a "
        "fluid block avoids its inside\n",
        t.components, t.components == 1 ? "" : "s");
    return;
  }
  std::printf(
      "  surface           open: %zu boundary edges, %zu non-manifold triangles, %zu "
      "non-manifold vertices, %zu degenerate triangles, %zu components\n",
      t.boundary_edges, t.non_manifold_triangles, t.non_manifold_vertices, t.degenerate_triangles,
      t.components);
  std::printf(
      "                    sensors and open SPH walls work; an SPH container (tank) "
      "must be closed, and fluid may leak through holes\n");
}

/// `landscape inspect FILE`: what a user needs before placing a file in a scene.
void inspectFile(const std::string& file) {
  const std::filesystem::path path = file;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw IoError(file + ": no such file");
  if (isMeshFile(path)) {
    const TriangleMesh mesh = loadMesh(path);
    std::printf("mesh %s\n", file.c_str());
    printTopology(mesh);
    printBounds(mesh, "(file units; a scene's \"units\" converts)");
    // What a dataset's "anchor": "opening" will centre (z up, as the file stands).
    if (const auto o = findOpening(mesh)) {
      std::printf(
          "  opening (z up)    centre (%.4g, %.4g), area %.4g, %.4g deep: a dataset's "
          "\"anchor\": \"opening\" centres it\n",
          o->x, o->y, o->area, o->depth);
    } else {
      std::printf("  opening (z up)    none (water poured from above runs off)\n");
    }
    return;
  }
  const std::string ext = extensionOf(path);
  if (ext == ".sig" || file.ends_with(".sig.json")) {
    printInfo(landscape::readSignature(path), file);
    return;
  }
  if (ext == ".json") {
    const auto json = parseJson(readFile(path), file);
    const bool dataset = jsonDocumentKind(json) == "a dataset spec";
    throw ConfigError(
        file + ": a " + (dataset ? "dataset spec" : "JSON file") +
        ", not a mesh, animation or signature (" +
        (dataset ? "run it with `landscape dataset`" : "`landscape run --dry-run` checks a scene") +
        ")");
  }
  // Everything else goes to Assimp, which reads glTF, FBX, Collada, .x, BVH and more.
  const drivers::SkinnedModel model = drivers::loadSkinnedModel(path.string());
  std::printf("animation %s\n", file.c_str());
  std::printf("  joints            %zu\n", model.skeleton.joints.size());
  printTopology(model.bind_mesh);
  // What a scene's "units": "auto" and "up": "auto" (the defaults) will take.
  if (model.file_metres_per_unit > 0.0) {
    std::printf("  units             %.6g m per file unit (the file's own)\n",
                model.file_metres_per_unit);
  } else {
    std::printf("  units             not recorded by the format: metres\n");
  }
  std::printf("  up axis           +%c (%s)\n", model.file_up_axis ? model.file_up_axis : 'y',
              model.file_up_axis ? "the file's own" : "not recorded by the format: y");
  printBounds(model.bind_mesh,
              "at the bind pose (file units and axes; a scene turns them to metres, z up)");
  std::printf("  clips             %zu\n", model.clips.size());
  for (std::size_t k = 0; k < model.clips.size(); ++k) {
    const auto& c = model.clips[k];
    std::printf("    %zu  %-24s %.3f s, %zu animated joints\n", k, c.name.c_str(),
                c.duration_seconds, c.channels.size());
    // Where the character goes over the clip (what an interaction space must hold): the
    // posed mesh at 17 times from start to end.
    Aabb swept;
    Vec3f first = Vec3f::Zero(), last = Vec3f::Zero();
    constexpr int kSamples = 16;
    for (int i = 0; i <= kSamples; ++i) {
      const double t = c.duration_seconds * double(i) / kSamples;
      const Aabb b = drivers::poseMesh(model, k, t).bounds();
      swept.extend(b);
      if (i == 0) first = b.center();
      if (i == kSamples) last = b.center();
    }
    std::printf(
        "       over the clip [%.4g, %.4g] x [%.4g, %.4g] x [%.4g, %.4g]; the bounds' centre "
        "moves %.4g\n",
        swept.min().x(), swept.max().x(), swept.min().y(), swept.max().y(), swept.min().z(),
        swept.max().z(), (last - first).norm());
  }
}

/// The first sentence of `text`, for one-line listings: up to a ". " before a capital
/// that does not end an abbreviation ("Fig. 9").
std::string firstSentence(const std::string& text) {
  for (std::size_t end = text.find(". "); end != std::string::npos;
       end = text.find(". ", end + 1)) {
    const bool capital =
        end + 2 < text.size() && std::isupper(static_cast<unsigned char>(text[end + 2]));
    const std::size_t word = text.find_last_of(" (", end);
    const std::string last = text.substr(word == std::string::npos ? 0 : word + 1,
                                         end - (word == std::string::npos ? 0 : word + 1));
    if (capital && last != "Fig" && last != "e.g" && last != "i.e" && last != "al") {
      return text.substr(0, end + 1);
    }
  }
  return text;
}

/// `landscape list`: the library's scenes and dataset specs, each with its description.
void listLibrary() {
  const std::filesystem::path scenesDir = scenes::sceneLibraryDir();
  const std::filesystem::path datasetsDir = scenes::datasetLibraryDir();
  const auto print = [](const std::filesystem::path& dir, const char* title, const char* use) {
    std::vector<std::filesystem::path> files;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
      if (entry.path().extension() == ".json") files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    std::printf("%s (%s; %s)\n", title, dir.string().c_str(), use);
    for (const auto& file : files) {
      const auto json = parseJson(readFile(file), file.string());
      const std::string description = json.value("description", std::string());
      std::printf("  %-20s %s\n", file.stem().string().c_str(), firstSentence(description).c_str());
    }
  };
  print(scenesDir, "scenes", "landscape run NAME");
  print(datasetsDir, "datasets", "landscape dataset NAME -o DS");
}

}  // namespace

void registerRunCommands(CommandSet& commands) {
  auto runArgs = std::make_shared<RunArgs>();
  CLI::App* run = commands.add("run", "Capture a scene and write its signature and visual files",
                               [runArgs, &commands] { runScene(*runArgs, commands.common()); });
  run->add_option("scene", runArgs->scene,
                  "Scene file, or the name of a library scene (`landscape list`)")
      ->capture_default_str();
  run->add_option("-o,--output", runArgs->output, "Output folder (created if missing)")
      ->capture_default_str();
  run->add_flag("--no-visuals", runArgs->no_visuals, "Write only the signature files and run.json");
  run->add_option(
         "--set", runArgs->sets,
         "Override a scene setting, validated as the file's own: JSON pointer=value, "
         "e.g. --set capture/duration_seconds=1 --set drivers/0/solver/particle_radius=0.02")
      ->expected(1)
      ->take_all();
  run->add_flag("--dry-run", runArgs->dry_run,
                "Set the scene up (sensors, drivers, SPH fluid) and print what a run would "
                "hold, its particle counts and memory; capture nothing, write nothing");

  commands.add("list", "List the library's scenes and dataset specs with their descriptions",
               [] { listLibrary(); });

  auto cmp = std::make_shared<CompareArgs>();
  CLI::App* compare = commands.add("compare", "Print the distance between two signatures",
                                   [cmp] { compareSignatures(*cmp); });
  compare->add_option("a", cmp->a, "First signature (.sig.json or .sig)")->required();
  compare->add_option("b", cmp->b, "Second signature")->required();
  compare->add_option("--weights", cmp->weights,
                      "Attribute weights, e.g. dilatation=2,orientation=2 (others keep defaults)");
  compare->add_option("--weights-file", cmp->weights_file,
                      "weights.json written by `landscape retrieve --fit-weights`");
  compare->add_option("--span", cmp->span,
                      "Compare time-span prefix k (0-based) instead of the full capture");
  compare->add_flag("--detail", cmp->detail, "Also print each attribute's Bhattacharyya distance");

  auto inspected = std::make_shared<std::string>();
  CLI::App* inspect = commands.add(
      "inspect", "Describe a mesh (size, closed or not), an animation file (clips) or a signature",
      [inspected] { inspectFile(*inspected); });
  inspect->add_option("file", *inspected, "Mesh (.obj .ply .off .stl), animation file or signature")
      ->required();

  auto sigInfo = std::make_shared<std::string>();
  CLI::App* info = commands.add("info", "Summarise a signature file", [sigInfo] {
    printInfo(landscape::readSignature(*sigInfo), *sigInfo);
  });
  info->add_option("signature", *sigInfo, "Signature (.sig.json or .sig)")->required();
}

}  // namespace il::apps
