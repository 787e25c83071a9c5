// `landscape saliency` and `correspond`: the paper's saliency and correspondence applications.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "il/analysis/correspondence.h"
#include "il/analysis/saliency.h"
#include "il/analysis/weight_fitting.h"
#include "il/apps/command.h"
#include "il/core/error.h"
#include "il/scenes/runner.h"
#include "il/scenes/scene.h"

namespace il::apps {
namespace {

struct SaliencyArgs {
  std::string scene, scene_b;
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
}

}  // namespace il::apps
