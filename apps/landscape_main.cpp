// The `landscape` command-line tool: run scenes, compare and inspect signatures.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <tbb/global_control.h>
#include <CLI/CLI.hpp>

#include "core/error.h"
#include "landscape/signature.h"
#include "landscape/signature_io.h"
#include "scenes/runner.h"
#include "scenes/scene.h"

namespace {

using namespace il;

/// Prints stage progress on stderr: a rewritten line on a terminal, every 10 % otherwise.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool quiet) : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0) {}

  void operator()(std::string_view stage, double fraction) {
    if (quiet_) return;
    const int percent = static_cast<int>(std::floor(fraction * 100.0 + 1e-9));
    if (stage != stage_) {
      if (tty_ && !stage_.empty()) std::cerr << "\n";
      stage_ = stage;
      lastPrinted_ = -100;
    }
    if (tty_) {
      if (percent == lastPrinted_) return;
      std::cerr << "\r" << stage << " " << percent << "%" << std::flush;
      if (percent >= 100) std::cerr << "\n";
      lastPrinted_ = percent;
    } else if (percent >= lastPrinted_ + 10 || (percent == 100 && lastPrinted_ != 100)) {
      std::cerr << stage << " " << percent << "%\n";
      lastPrinted_ = percent;
    }
  }

 private:
  bool quiet_, tty_;
  std::string stage_;
  int lastPrinted_ = -100;
};

/// Parses "dilatation=2,orientation=1.5" into weights (unnamed attributes keep defaults).
landscape::AttributeWeights parseWeights(const std::string& text) {
  landscape::AttributeWeights w;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) {
      throw ConfigError("--weights: '" + item + "' is not name=value");
    }
    landscape::Attribute a;
    try {
      a = landscape::attributeFromName(item.substr(0, eq));
    } catch (const ConfigError& e) {
      throw ConfigError(std::string("--weights: ") + e.what());
    }
    try {
      std::size_t used = 0;
      const std::string value = item.substr(eq + 1);
      w.w[static_cast<int>(a)] = std::stod(value, &used);
      if (used != value.size()) throw std::invalid_argument(value);
    } catch (const std::logic_error&) {
      throw ConfigError("--weights: '" + item + "' has no valid number");
    }
  }
  w.validate("--weights");
  return w;
}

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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Interaction landscapes: capture, encode and compare object interactions "
      "(Pirk et al., ACM TOG 2017)."};
  app.require_subcommand(1);
  std::optional<std::size_t> threads;
  std::optional<std::uint64_t> seed;
  auto addCommon = [&](CLI::App* cmd) {
    cmd->add_option("--threads", threads, "Worker threads (default: all cores)")
        ->check(CLI::Range(1, 1024));
    cmd->add_option("--seed", seed,
                    "Random seed (overrides the scene's; no effect on "
                    "commands that only read signatures)");
  };

  std::string scenePath, outDir = "out";
  bool quiet = false, noVisuals = false;
  auto* run = app.add_subcommand("run", "Capture a scene and write its signature and visual files");
  run->add_option("scene", scenePath,
                  "Scene file, or the name of a library scene (e.g. sweep_chair)")
      ->required();
  run->add_option("-o,--output", outDir, "Output folder (created if missing)");
  run->add_flag("--no-visuals", noVisuals, "Write only the signature files and run.json");
  run->add_flag("-q,--quiet", quiet, "No progress output");
  addCommon(run);

  std::string sigA, sigB, weights;
  int span = -1;
  bool detail = false;
  auto* compare = app.add_subcommand("compare", "Print the distance between two signatures");
  compare->add_option("a", sigA, "First signature (.sig.json or .sig)")->required();
  compare->add_option("b", sigB, "Second signature")->required();
  compare->add_option("--weights", weights,
                      "Attribute weights, e.g. dilatation=2,orientation=2 (others keep defaults)");
  compare->add_option("--span", span,
                      "Compare time-span prefix k (0-based) instead of the "
                      "full capture");
  compare->add_flag("--detail", detail, "Also print each attribute's Bhattacharyya distance");
  addCommon(compare);

  std::string sigInfo;
  auto* info = app.add_subcommand("info", "Summarise a signature file");
  info->add_option("signature", sigInfo, "Signature (.sig.json or .sig)")->required();
  addCommon(info);

  CLI11_PARSE(app, argc, argv);

  try {
    std::unique_ptr<tbb::global_control> threadLimit;
    if (threads) {
      threadLimit = std::make_unique<tbb::global_control>(
          tbb::global_control::max_allowed_parallelism, *threads);
    }
    if (*run) {
      const scenes::Scene scene = scenes::loadScene(scenes::resolveScenePath(scenePath));
      ProgressPrinter printer(quiet);
      scenes::RunOptions options;
      options.output_dir = outDir;
      options.seed = seed;
      options.write_visuals = !noVisuals;
      options.progress = [&](std::string_view stage, double f) { printer(stage, f); };
      const scenes::RunResult result = scenes::runScene(scene, options);
      const auto& sig = result.signature;
      std::cout << "scene " << scene.name << ": " << sig.stats.sensors << " sensors, "
                << result.samples << " samples (" << result.recorder_bytes / (1 << 20) << " MiB), "
                << sig.full().active_sensors << " active sensors\n"
                << "timings: sensors " << result.timings.sensors << " s, capture "
                << result.timings.capture << " s, encode " << result.timings.encode << " s, write "
                << result.timings.write << " s\n"
                << "wrote " << (std::filesystem::path(outDir) / "signature.sig.json").string()
                << "\n";
    } else if (*compare) {
      const auto a = landscape::readSignature(sigA);
      const auto b = landscape::readSignature(sigB);
      const auto w = weights.empty() ? landscape::AttributeWeights{} : parseWeights(weights);
      const double d = landscape::distance(a, b, w, span);
      std::printf("%.9g\n", d);
      if (detail) {
        const auto& ha = span < 0 ? a.full() : a.spans[span];
        const auto& hb = span < 0 ? b.full() : b.spans[span];
        for (int i = 0; i < landscape::kAttributeCount; ++i) {
          std::printf("  %-18s D_B = %.6f  weight %.3f\n",
                      std::string(landscape::attributeName(landscape::Attribute(i))).c_str(),
                      landscape::bhattacharyyaDistance(ha.histograms[i], hb.histograms[i]), w.w[i]);
        }
      }
    } else if (*info) {
      printInfo(landscape::readSignature(sigInfo), sigInfo);
    }
  } catch (const il::Error& e) {
    std::cerr << "landscape: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "landscape: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
