// `landscape run`, `compare` and `info`: one scene, one or two signatures.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "il/analysis/weight_fitting.h"
#include "il/apps/command.h"
#include "il/core/error.h"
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
  std::string scene;
  std::string output = "out";
  bool no_visuals = false;
};

void runScene(const RunArgs& args, const CommonOptions& common) {
  const scenes::Scene scene =
      scenes::loadScene(scenes::resolveScenePath(args.scene), common.drivers);
  scenes::RunOptions options;
  options.output_dir = args.output;
  options.seed = common.seed;
  options.write_visuals = !args.no_visuals;
  options.progress = makeProgressPrinter(common.quiet);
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

}  // namespace

void registerRunCommands(CommandSet& commands) {
  auto runArgs = std::make_shared<RunArgs>();
  CLI::App* run = commands.add("run", "Capture a scene and write its signature and visual files",
                               [runArgs, &commands] { runScene(*runArgs, commands.common()); });
  run->add_option("scene", runArgs->scene,
                  "Scene file, or the name of a library scene (e.g. sweep_chair)")
      ->required();
  run->add_option("-o,--output", runArgs->output, "Output folder (created if missing)");
  run->add_flag("--no-visuals", runArgs->no_visuals, "Write only the signature files and run.json");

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

  auto sigInfo = std::make_shared<std::string>();
  CLI::App* info = commands.add("info", "Summarise a signature file", [sigInfo] {
    printInfo(landscape::readSignature(*sigInfo), *sigInfo);
  });
  info->add_option("signature", *sigInfo, "Signature (.sig.json or .sig)")->required();
}

}  // namespace il::apps
