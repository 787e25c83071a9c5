// `landscape saliency`, `correspond` and `transfer`: the paper's saliency and correspondence
// applications, and the transfer of an interaction to other objects through the latter.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "il/analysis/correspondence.h"
#include "il/analysis/saliency.h"
#include "il/analysis/weight_fitting.h"
#include "il/apps/command.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/scenes/dataset.h"
#include "il/scenes/object_placement.h"
#include "il/scenes/runner.h"
#include "il/scenes/scene.h"
#include "il/scenes/transfer.h"

namespace il::apps {
namespace {

struct SaliencyArgs {
  std::string scene, scene_b;
  std::vector<std::string> objects;  ///< transfer: the objects B
  std::string up = "z", fit = "largest_extent", anchor = "bounds", units = "m";
  double min_saliency = 0.0;  ///< transfer: the vertices the interaction point averages
  std::string output = "out";
  double radius = 0.0;
  double edge = 0.0;
  double saturate = 0.0;
  std::string weights;
  bool no_visuals = false;
  analysis::CorrespondenceSettings correspondence;
};

analysis::SaliencySettings saliencySettings(const SaliencyArgs& args) {
  analysis::SaliencySettings s;
  s.radius = args.radius;
  s.target_edge = args.edge;
  s.saturate_fraction = args.saturate;
  if (!args.weights.empty()) s.weights = analysis::parseWeightSpec(args.weights, "--weights");
  s.validate();
  return s;
}

/// Runs a scene with its cell fields kept and maps them onto the object.
analysis::SaliencyMap runSaliency(const scenes::Scene& scene, const std::filesystem::path& dir,
                                  bool visuals, const analysis::SaliencySettings& settings,
                                  const CommonOptions& common) {
  scenes::RunOptions options;
  options.output_dir = dir;
  options.seed = common.seed;
  options.write_visuals = visuals;
  options.keep_fields = true;
  options.progress = makeProgressPrinter(common.quiet);
  const scenes::RunResult r = scenes::runScene(scene, options);
  analysis::SaliencyMap map =
      analysis::computeSaliency(r.object, *r.sensor_field, r.fields, scene.encoder, settings);
  std::cout << "scene " << scene.name << ": " << r.fields.size() << " active sensors, "
            << map.active_cells << " active cells; radius " << map.radius << ", "
            << map.mesh.vertexCount() << " vertices (" << r.object.vertexCount()
            << " before subdivision)\n";
  return map;
}

void saliency(const SaliencyArgs& args, const CommonOptions& common) {
  const std::filesystem::path dir = args.output;
  const analysis::SaliencyMap map =
      runSaliency(scenes::loadScene(scenes::resolveScenePath(args.scene), common.drivers), dir,
                  !args.no_visuals, saliencySettings(args), common);
  analysis::writeSaliencyPly(dir / "saliency.ply", map);
  analysis::writeSaliencyVtk(dir / "saliency.vtk", map);
  const auto salient =
      std::count_if(map.saliency.begin(), map.saliency.end(), [](float s) { return s > 0.f; });
  std::cout << salient << " of " << map.saliency.size() << " vertices salient (raw "
            << map.normalizer << " maps to 1)\nwrote " << (dir / "saliency.ply").string() << ", "
            << (dir / "saliency.vtk").string() << "\n";
}

void correspondScenes(const SaliencyArgs& args, const CommonOptions& common) {
  args.correspondence.validate();
  const std::filesystem::path dir = args.output;
  const analysis::SaliencySettings settings = saliencySettings(args);
  // Both scenes load before either runs, so that a bad second file fails at once.
  const scenes::Scene sceneA =
      scenes::loadScene(scenes::resolveScenePath(args.scene), common.drivers);
  const scenes::Scene sceneB =
      scenes::loadScene(scenes::resolveScenePath(args.scene_b), common.drivers);
  const auto a = runSaliency(sceneA, dir / "a", false, settings, common);
  const auto b = runSaliency(sceneB, dir / "b", false, settings, common);
  analysis::CorrespondenceSettings cs = args.correspondence;
  cs.weights = settings.weights;
  const analysis::Correspondence c = analysis::correspond(a, b, cs);
  analysis::writeSaliencyPly(dir / "a_saliency.ply", a);
  analysis::writeSaliencyPly(dir / "b_saliency.ply", b);
  analysis::writeRegionPly(dir / "a_regions.ply", a.mesh, c.region_a);
  analysis::writeRegionPly(dir / "b_regions.ply", b.mesh, c.region_b);
  analysis::writeRegionCsv(dir / "regions.csv", c);
  std::cout << "region  score  consistency  a_saliency  b_saliency\n";
  for (const auto& p : c.regions) {
    std::printf("%6d  %5.3f  %11.3f  %10.3f  %10.3f\n", p.region, p.score, p.consistency,
                p.a_saliency, p.b_saliency);
  }
  std::cout << "wrote " << (dir / "a_regions.ply").string() << ", "
            << (dir / "b_regions.ply").string() << ", " << (dir / "regions.csv").string() << "\n";
}

/// One run of a transfer: its signature and, when asked, its saliency; preview.png and the
/// signature files in `dir`.
struct TransferRun {
  landscape::Signature signature;
  analysis::SaliencyMap saliency;
};

TransferRun runForTransfer(const scenes::Scene& scene, const std::filesystem::path& dir,
                           const analysis::SaliencySettings& settings, const CommonOptions& common,
                           bool withSaliency = true) {
  scenes::RunOptions options;
  options.output_dir = dir;
  options.seed = common.seed;
  options.write_visuals = false;
  options.write_preview = true;
  options.keep_fields = withSaliency;
  options.warn = [](const std::string& w) { std::cerr << "warning: " << w << "\n"; };
  const scenes::RunResult r = scenes::runScene(scene, options);
  if (!withSaliency) return {r.signature, {}};
  return {r.signature,
          analysis::computeSaliency(r.object, *r.sensor_field, r.fields, scene.encoder, settings)};
}

/// A folder name for an object: its ordinal and the object with characters other than
/// [A-Za-z0-9.-] turned into '_' (as dataset item ids).
std::string transferId(std::size_t k, const std::string& object) {
  char prefix[16];
  std::snprintf(prefix, sizeof prefix, "%02zu_", k);
  std::string id = prefix;
  for (char c : object.starts_with("builtin:") ? object.substr(8) : object) {
    id += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-') ? c : '_';
  }
  return id;
}

void transferInteraction(const SaliencyArgs& args, const CommonOptions& common) {
  args.correspondence.validate();
  if (!(args.min_saliency >= 0.0 && args.min_saliency < 1.0)) {
    throw ConfigError("--min-saliency must be in [0, 1), got " + std::to_string(args.min_saliency));
  }
  const std::filesystem::path dir = args.output;
  const analysis::SaliencySettings settings = saliencySettings(args);
  const scenes::Scene sceneA =
      scenes::loadScene(scenes::resolveScenePath(args.scene), common.drivers);
  scenes::DatasetSpec spec;
  spec.template_scene = sceneA.source;
  spec.placement.up = scenes::upAxisFromName(args.up, "--up");
  spec.placement.fit = scenes::fitRuleFromName(args.fit, "--fit");
  spec.placement.anchor = scenes::anchorFromName(args.anchor, "--anchor");
  spec.placement.units = args.units;
  spec.placement.validate("--units");
  std::vector<scenes::DatasetObject> objects;
  for (const std::string& o : args.objects) {
    const auto expanded = scenes::expandObjects(o);
    objects.insert(objects.end(), expanded.begin(), expanded.end());
  }
  // A's drivers with the placements they derive on A made explicit: they do on B what they
  // did on A, and can then be moved.
  scenes::Scene frozen = sceneA;
  scenes::freezeObjectPlacements(frozen, sceneA.object.load());
  {
    // Drivers that cannot be moved (a wind tunnel, a replay) are refused before any run.
    std::vector<scenes::DriverSpec> probe = frozen.drivers;
    scenes::shiftDrivers(probe, Vec3d::Zero(), frozen.source.string() + ": ");
  }
  // A rig action placed from the object also places itself on B ("own placement"): the
  // reference a transfer should come close to, and B's run for the correspondence.
  std::optional<std::size_t> derived;
  for (std::size_t i = 0; i < sceneA.drivers.size() && !derived; ++i) {
    const scenes::DriverSpec& d = sceneA.drivers[i];
    if (d.type == "skinned" && !d.skinned.rig.empty() && d.skinned.from_object) derived = i;
  }
  const TransferRun a = runForTransfer(frozen, dir / "a", settings, common);
  analysis::CorrespondenceSettings cs = args.correspondence;
  cs.weights = settings.weights;

  std::ostringstream csv, md;
  csv << "object,shift_x,shift_y,shift_z,own_shift_x,own_shift_y,own_shift_z,"
         "distance_same_drivers,distance_transferred,distance_own_placement,"
         "distance_transferred_own,error\n";
  md << "# Transfer of " << sceneA.name
     << "\n\nSignature distances to the interaction on A (`a/`) of A's drivers unmoved on B "
        "(`same_drivers/`), moved by the correspondence (`transferred/`) and, for a rig "
        "action placed from the object, placed by its own rule on B (`own_placement/`); "
        "then the distance between the transferred and the own placement. Shifts in "
        "metres.\n\n| object | shift | own placement's shift | same drivers | transferred | "
        "own placement | transferred to own | previews (same, transferred) |\n"
        "|---|---|---|---|---|---|---|---|\n";
  const auto vec = [](const Vec3d& v) {
    if (!v.allFinite()) return std::string("—");
    char buf[64];
    std::snprintf(buf, sizeof buf, "(%.3f, %.3f, %.3f)", v.x(), v.y(), v.z());
    return std::string(buf);
  };
  const auto num = [](double v) {
    if (!std::isfinite(v)) return std::string("—");
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", v);
    return std::string(buf);
  };
  std::size_t failed = 0;
  for (std::size_t k = 0; k < objects.size(); ++k) {
    const std::string id = transferId(k, objects[k].object);
    const std::filesystem::path out = dir / id;
    try {
      const scenes::Scene same = scenes::itemScene(frozen, spec, objects[k], {});
      std::optional<TransferRun> own;
      std::string note;
      Vec3d ownShift = Vec3d::Constant(std::nan(""));
      if (derived) {
        // Where the action cannot place itself on B (no seat in range, say), the transfer
        // still can: it then corresponds A with B under A's unmoved drivers.
        try {
          const scenes::Scene o = scenes::itemScene(sceneA, spec, objects[k], {});
          own = runForTransfer(o, out / "own_placement", settings, common);
          scenes::Scene placed = o;
          scenes::freezeObjectPlacements(placed, o.object.load());
          ownShift = *scenes::placementPoint(placed.drivers[*derived]) -
                     *scenes::placementPoint(frozen.drivers[*derived]);
        } catch (const Error& e) {
          own.reset();
          note = std::string("own placement failed: ") + e.what();
        }
      }
      const TransferRun b =
          runForTransfer(same, out / "same_drivers", settings, common, !own.has_value());
      // The correspondence between A and B under the same interaction: placed by its own
      // rule on B where it has one, else A's drivers as they are.
      const analysis::SaliencyMap& bMap = own ? own->saliency : b.saliency;
      const analysis::Correspondence c = analysis::correspond(a.saliency, bMap, cs);
      analysis::writeRegionPly(out / "a_regions.ply", a.saliency.mesh, c.region_a);
      analysis::writeRegionPly(out / "b_regions.ply", bMap.mesh, c.region_b);
      const scenes::TransferPoints p =
          scenes::transferPoints(a.saliency, bMap, c, args.min_saliency);
      const Vec3d& shift = p.shift;
      scenes::Scene moved = same;
      scenes::transferScene(moved, shift);
      const TransferRun t = runForTransfer(moved, out / "transferred", settings, common, false);
      const double dSame = landscape::distance(a.signature, b.signature, settings.weights);
      const double dMoved = landscape::distance(a.signature, t.signature, settings.weights);
      const double dOwn =
          own ? landscape::distance(a.signature, own->signature, settings.weights) : std::nan("");
      const double dMovedOwn =
          own ? landscape::distance(t.signature, own->signature, settings.weights) : std::nan("");
      char row[256];
      std::snprintf(row, sizeof row, "%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.6f,%.6f,%.6f,%.6f,",
                    shift.x(), shift.y(), shift.z(), ownShift.x(), ownShift.y(), ownShift.z(),
                    dSame, dMoved, dOwn, dMovedOwn);
      for (char& ch : note) ch = (ch == ',' || ch == '\n') ? ';' : ch;
      csv << objects[k].object << "," << row << note << "\n";
      md << "| `" << objects[k].object << "` | " << vec(shift) << " | " << vec(ownShift) << " | "
         << num(dSame) << " | " << num(dMoved) << " | " << num(dOwn) << " | " << num(dMovedOwn)
         << " | ![same](" << id << "/same_drivers/preview.png) ![transferred](" << id
         << "/transferred/preview.png)" << (note.empty() ? "" : " " + note) << " |\n";
      std::printf(
          "%s: shift %s (own placement's %s); distance to A: same drivers %s, "
          "transferred %s, own placement %s; transferred to own %s\n",
          id.c_str(), vec(shift).c_str(), vec(ownShift).c_str(), num(dSame).c_str(),
          num(dMoved).c_str(), num(dOwn).c_str(), num(dMovedOwn).c_str());
      if (!note.empty()) std::printf("  %s\n", note.c_str());
    } catch (const Error& e) {
      ++failed;
      std::string message = e.what();
      for (char& ch : message) ch = (ch == ',' || ch == '\n') ? ';' : ch;
      csv << objects[k].object << ",,,,,,,,,,," << message << "\n";
      md << "| `" << objects[k].object << "` | failed: " << message << " |\n";
      std::fprintf(stderr, "transfer: %s failed: %s\n", id.c_str(), e.what());
    }
  }
  md << "\nA: ![A](a/preview.png)\n";
  writeTextAtomically(dir / "transfer.csv", csv.str());
  writeTextAtomically(dir / "transfer.md", md.str());
  std::cout << "wrote " << (dir / "transfer.csv").string() << ", " << (dir / "transfer.md").string()
            << "\n";
  if (failed == objects.size()) {
    throw RuntimeFailure("transfer: every object failed (" + std::to_string(failed) + ")");
  }
}

void addSaliencyOptions(CLI::App* cmd, SaliencyArgs& args) {
  cmd->add_option("-o,--output", args.output, "Output folder (created if missing)");
  cmd->add_option("--radius", args.radius,
                  "Neighbourhood radius in world units (0: the surface sensors' mean size)");
  cmd->add_option(
      "--edge", args.edge,
      "Subdivide the output mesh to edges of at most this length (0: half a surface sensor, "
      "negative: no subdivision)");
  cmd->add_option("--saturate", args.saturate,
                  "Fraction of salient vertices that may saturate the colour map (0: none)");
  cmd->add_option("--weights", args.weights,
                  "Attribute weights, e.g. dilatation=2,orientation=2 (others keep defaults)");
}

}  // namespace

void registerSaliencyCommands(CommandSet& commands) {
  auto sal = std::make_shared<SaliencyArgs>();
  CLI::App* s = commands.add(
      "saliency", "Capture a scene and write the object's interaction saliency (PLY, VTK)",
      [sal, &commands] { saliency(*sal, commands.common()); });
  s->add_option("scene", sal->scene, "Scene file, or the name of a library scene")->required();
  addSaliencyOptions(s, *sal);
  s->add_flag("--no-visuals", sal->no_visuals, "Write no VTK/VDB files of the run itself");

  auto cor = std::make_shared<SaliencyArgs>();
  CLI::App* c = commands.add(
      "correspond",
      "Corresponding regions of two objects under the same interaction (PLYs, regions.csv)",
      [cor, &commands] { correspondScenes(*cor, commands.common()); });
  c->add_option("scene_a", cor->scene, "First scene (file or library name)")->required();
  c->add_option("scene_b", cor->scene_b, "Second scene")->required();
  addSaliencyOptions(c, *cor);
  c->add_option("--grid", cor->correspondence.grid_resolution,
                "Cells per edge of the shared grid over the normalised frames");
  c->add_option("--spatial-weight", cor->correspondence.spatial_weight,
                "Matching cost of the whole normalised diagonal");
  c->add_option("--levels", cor->correspondence.saliency_levels,
                "Saliency bands that regions are grown in");

  auto tr = std::make_shared<SaliencyArgs>();
  tr->output = "out/transfer";
  CLI::App* t = commands.add(
      "transfer",
      "Move a scene's interaction onto other objects where they correspond to the part of its "
      "object it met, run it there, and compare (docs/saliency.md)",
      [tr, &commands] { transferInteraction(*tr, commands.common()); });
  t->add_option("scene_a", tr->scene, "The scene whose interaction is transferred")->required();
  t->add_option("objects", tr->objects, "Objects B: mesh files, globs or builtin:<family> specs")
      ->required();
  addSaliencyOptions(t, *tr);
  t->add_option("--up", tr->up, "Up axis of the object files (x, y, z)")->capture_default_str();
  t->add_option("--fit", tr->fit, "Placement scale: largest_extent, height or none")
      ->capture_default_str();
  t->add_option("--anchor", tr->anchor, "Placement anchor: bounds or opening")
      ->capture_default_str();
  t->add_option("--units", tr->units, "Unit of the object files (m, cm, mm, in, ft)")
      ->capture_default_str();
  t->add_option("--min-saliency", tr->min_saliency,
                "Average the interaction point over A's vertices at least this salient")
      ->capture_default_str();
  t->add_option("--grid", tr->correspondence.grid_resolution,
                "Cells per edge of the correspondence grid");
  t->add_option("--spatial-weight", tr->correspondence.spatial_weight,
                "Correspondence matching cost of the whole normalised diagonal");
}

}  // namespace il::apps
