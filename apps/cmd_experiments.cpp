// `landscape experiments list|run`: the paper's experiments from the project's own scenes and
// procedural objects, each writing its plot, its numbers (CSV) and a result.md that puts our
// figures beside the paper's (docs/paper_results.md collects them).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "il/analysis/analysis_plots.h"
#include "il/analysis/prediction.h"
#include "il/analysis/retrieval.h"
#include "il/apps/command.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/scenes/dataset.h"
#include "il/scenes/runner.h"
#include "il/scenes/scene.h"

namespace il::apps {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct Context {
  fs::path out;  ///< OUT/<experiment>
  bool reduced = false;
  const CommonOptions& common;
};

struct Experiment {
  std::string name, paper, description;
  std::function<void(const Context&)> run;
};

std::string fixed(double v, int digits = 3) {
  if (!std::isfinite(v)) return "n/a";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

scenes::DatasetSpec librarySpec(const std::string& name) {
  return scenes::loadDatasetSpec(scenes::sceneLibraryDir().parent_path() / "datasets" /
                                 (name + ".json"));
}

/// Runs (or resumes) `spec` into `dir` and reads the folder back.
scenes::DatasetFolder runSpec(const scenes::DatasetSpec& spec, const fs::path& dir,
                              const CommonOptions& common) {
  scenes::DatasetRunOptions o;
  o.output_dir = dir;
  o.drivers = common.drivers;
  const ProgressFn progress = makeProgressPrinter(common.quiet);
  o.on_item = [&](const scenes::ItemRecord&, std::size_t done, std::size_t total) {
    report(progress, "dataset " + dir.filename().string(), double(done) / double(total));
  };
  const scenes::DatasetSummary s = scenes::runDataset(spec, o);
  if (s.failed > 0)
    throw RuntimeFailure("experiment dataset " + dir.string() + ": " + std::to_string(s.failed) +
                         " items failed (see its index.jsonl)");
  return scenes::readDatasetFolder(dir);
}

void writeResult(const Context& c, const std::string& title, const std::string& body,
                 double seconds) {
  std::ostringstream md;
  md << "# " << title << "\n\n"
     << (c.reduced ? "Reduced run (`--reduced`, what the test suite checks); " : "Full run; ")
     << (c.common.seed ? "seed " + std::to_string(*c.common.seed)
                       : std::string("the seeds of the specs and scenes"))
     << ", " << fixed(seconds, 0) << " s on this machine (2 cores).\n\n"
     << body;
  writeTextAtomically(c.out / "result.md", md.str());
  std::cout << "wrote " << (c.out / "result.md").string() << "\n";
}

// --- orientation -------------------------------------------------------------------------

/// The arrangement family of an item id: canonical, T1 (rot_), T2 (tilt_), T3 (orbit_).
std::string family(const std::string& item) {
  if (item.find("_rot_") != std::string::npos) return "T1";
  if (item.find("_tilt_") != std::string::npos) return "T2";
  if (item.find("_orbit_") != std::string::npos) return "T3";
  return "canonical";
}

void orientation(const Context& c) {
  const auto start = Clock::now();
  scenes::DatasetSpec spec = librarySpec("orientation_grasp");
  if (c.reduced) {
    spec.variants.clear();
    for (const char* v : {"", "rot_090", "rot_180", "rot_270", "tilt_x_030", "tilt_y_330",
                          "orbit_120", "orbit_240"})
      spec.variants.push_back(scenes::Arrangement::parse(v, "--reduced"));
  }
  const scenes::DatasetFolder ds = runSpec(spec, c.out / "data", c.common);
  const auto d = descriptorDistances(ds, "signature", c.out / "data" / "analysis", c.common);
  // Mean distance over the pairs of one object's canonical arrangement and one family
  // (the paper's T1, T2, T3), and between the two objects.
  std::ostringstream csv, table;
  csv << "object,family,items,mean_distance\n";
  std::map<std::string, double> between;
  double across = 0;
  std::size_t acrossPairs = 0;
  for (std::size_t i = 0; i < ds.size(); ++i)
    for (std::size_t j = i + 1; j < ds.size(); ++j)
      if (ds.labels[i] != ds.labels[j]) across += d(i, j), ++acrossPairs;
  across /= double(acrossPairs);
  table << "| object | T1 (about the up axis) | T2 (about x and y) | T3 (hand around it) |\n"
           "|---|---|---|---|\n";
  for (const std::string object : {"mug", "bottle"}) {
    table << "| " << object;
    for (const std::string f : {"T1", "T2", "T3"}) {
      std::vector<std::size_t> members;
      for (std::size_t i = 0; i < ds.size(); ++i) {
        const std::string g = family(ds.items[i]);
        if (ds.labels[i] == object && (g == f || g == "canonical")) members.push_back(i);
      }
      double sum = 0;
      std::size_t pairs = 0;
      for (std::size_t a = 0; a < members.size(); ++a)
        for (std::size_t b = a + 1; b < members.size(); ++b)
          sum += d(members[a], members[b]), ++pairs;
      const double mean = pairs ? sum / double(pairs) : NAN;
      csv << object << "," << f << "," << members.size() << "," << fixed(mean, 6) << "\n";
      table << " | " << fixed(mean, 3) << " (" << fixed(mean / across, 2) << ")";
    }
    table << " |\n";
  }
  csv << "mug-bottle,between," << ds.size() << "," << fixed(across, 6) << "\n";
  writeTextAtomically(c.out / "orientation.csv", csv.str());
  analysis::writeDistanceMatrixSvg(c.out / "distances.svg", d, ds.items, ds.labels,
                                   "orientation: " + std::to_string(ds.size()) + " arrangements");
  writeResult(
      c, "Orientation (the paper's Fig. rotation_behavior)",
      "A procedural hand grasps a mug and a bottle from the side (`grasp_cup_side`, "
      "`scenes/datasets/orientation_grasp.json`), " +
          std::to_string(ds.size()) +
          " arrangements. Mean signature distance within the canonical arrangement and one "
          "family, and in parentheses that mean over the mean distance between mug and "
          "bottle items (" +
          fixed(across, 3) +
          "): below 1 means the family moves a signature less than changing the object "
          "does.\n\n" +
          table.str() +
          "\nThe paper: 58 scenes (29 bottle, 29 mug) over T1, T2, T3; \"our descriptor is mostly "
          "agnostic to variations in the arrangements of shapes and involved motions\" (its "
          "figure is a colour-coded matrix, without numbers).\n\n"
          "Where we differ: our hand grasps a procedural mug and bottle; a tilt (T2) changes where "
          "the grasp meets the object, and the mug's handle breaks the symmetry that makes the "
          "bottle's T1 nearly free. `distances.svg` is the matrix, `orientation.csv` the "
          "figures.\n",
      std::chrono::duration<double>(Clock::now() - start).count());
}

// --- retrieval ---------------------------------------------------------------------------

void retrievalExperiment(const Context& c) {
  const auto start = Clock::now();
  std::vector<std::string> datasets = {"pour_containers", "body", "seating"};
  if (c.reduced) datasets = {"body", "seating"};
  std::ostringstream csv, table;
  csv << "dataset,descriptor,map,precision_at_recall_0.6\n";
  table << "| dataset | items | signature mAP / P@R0.6 | D2 | LFD |\n|---|---|---|---|---|\n";
  for (const auto& name : datasets) {
    const scenes::DatasetFolder ds = runSpec(librarySpec(name), c.out / name, c.common);
    std::vector<analysis::PrCurve> curves;
    table << "| `" << name << "` | " << ds.size();
    for (const std::string descriptor : {"signature", "d2", "lfd"}) {
      const auto r = analysis::evaluateRetrieval(
          descriptorDistances(ds, descriptor, c.out / name / "analysis", c.common), ds.labels);
      const double p60 = analysis::precisionAtRecall(r.recall_levels, r.precision_at, 0.6);
      csv << name << "," << descriptor << "," << fixed(r.map, 6) << "," << fixed(p60, 6) << "\n";
      table << " | " << fixed(r.map, 2) << " / " << fixed(p60, 2);
      curves.push_back(
          {descriptor + " (mAP " + fixed(r.map, 3) + ")", r.recall_levels, r.precision_at});
    }
    table << " |\n";
    analysis::writePrCurvesSvg(c.out / ("pr_" + name + ".svg"), curves,
                               "retrieval by descriptor: " + name);
  }
  writeTextAtomically(c.out / "retrieval.csv", csv.str());
  writeResult(c, "Retrieval (the paper's Fig. pr_diagrams)",
              "Leave-one-out retrieval on the demonstration datasets: mean average precision "
              "and precision at 60 % recall for the signature, the D2 shape distribution and "
              "the light field descriptor (LFD), from the same items' `object.ply`. "
              "`pr_<dataset>.svg` are the curves.\n\n" +
                  table.str() +
                  "\nThe paper: on 65 time-variant scenes of six categories the signature "
                  "retrieves more reliably than LFD, IBS and ICON; LFD stays under 50 % "
                  "precision at 60 % recall.\n\n"
                  "Where we differ: our datasets are small and procedural (9-12 items of 3 "
                  "classes); IBS and ICON are not implemented. Where the classes are defined "
                  "by the interaction (`pour_containers`, `body`) the geometry baselines fall "
                  "behind; on `seating` the furniture differs in shape, and LFD comes close.\n",
              std::chrono::duration<double>(Clock::now() - start).count());
}

// --- prediction --------------------------------------------------------------------------

void predictionExperiment(const Context& c) {
  const auto start = Clock::now();
  const scenes::DatasetFolder ds = runSpec(librarySpec("body"), c.out / "body", c.common);
  const auto sigs = scenes::readDatasetSignatures(ds);
  const auto results = analysis::evaluatePrediction(sigs, ds.labels, {}, ds.items);
  std::ostringstream csv, table;
  csv << "spans,precision_at_recall_0.5,map,accuracy\n";
  table << "| first k of " << results.size()
        << " spans | precision at 50 % recall | mAP | 1-NN accuracy |\n|---|---|---|---|\n";
  std::vector<analysis::PrCurve> curves;
  for (const auto& r : results) {
    const double p50 =
        analysis::precisionAtRecall(r.retrieval.recall_levels, r.retrieval.precision_at, 0.5);
    csv << r.spans << "," << fixed(p50, 6) << "," << fixed(r.retrieval.map, 6) << ","
        << fixed(r.accuracy, 6) << "\n";
    table << "| " << r.spans << " | " << fixed(p50, 2) << " | " << fixed(r.retrieval.map, 2)
          << " | " << fixed(r.accuracy, 2) << " |\n";
    curves.push_back(
        {"k = " + std::to_string(r.spans), r.retrieval.recall_levels, r.retrieval.precision_at});
  }
  writeTextAtomically(c.out / "prediction.csv", csv.str());
  analysis::writePrCurvesSvg(c.out / "prediction.svg", curves,
                             "prediction from the first k time spans: body");
  writeResult(c, "Prediction (the paper's Fig. motion_prediction)",
              "Sitting, lying and walking (`body`, 12 items): each item in turn is the unseen "
              "interaction, known only up to the end of its k-th time span, and is compared with "
              "the same prefix of every other item.\n\n" +
                  table.str() +
                  "\nThe paper: \"with only one segment available we achieve a precision of 60 % "
                  "with a recall of 50 %\", rising as more spans become available.\n\n"
                  "Where we differ: a procedural humanoid on procedural furniture, 12 items "
                  "against the paper's motion-capture and animation set.\n",
              std::chrono::duration<double>(Clock::now() - start).count());
}

// --- timing ------------------------------------------------------------------------------

void timing(const Context& c) {
  const auto start = Clock::now();
  std::vector<std::string> names = {"sit_chair", "grasp_cup_side", "sweep_chair", "pour_cup",
                                    "wind_car"};
  if (c.reduced) names = {"sit_chair", "sweep_chair"};
  std::ostringstream csv, table;
  csv << "scene,surface_samples,sensors,max_depth,samples,sensors_seconds,capture_seconds,"
         "encode_seconds\n";
  table
      << "| scene | object samples | sensors | octree levels | trajectory samples | sensor "
         "construction | simulation + tracking | signature |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& name : names) {
    const scenes::Scene scene = scenes::loadScene(scenes::resolveScenePath(name), c.common.drivers);
    scenes::RunOptions o;
    o.keep_fields = true;  // the sensor field, for its counts
    o.seed = c.common.seed;
    o.progress = makeProgressPrinter(c.common.quiet);
    const scenes::RunResult r = scenes::runScene(scene, o);
    const std::size_t sensors = r.sensor_field->sensors().size();
    const std::size_t surface = r.sensor_field->surfaceSamples().size();
    const int depth = r.signature.settings.max_depth;
    csv << name << "," << surface << "," << sensors << "," << depth << "," << r.samples << ","
        << fixed(r.timings.sensors, 4) << "," << fixed(r.timings.capture, 4) << ","
        << fixed(r.timings.encode, 4) << "\n";
    table << "| `" << name << "` | " << surface << " | " << sensors << " | " << depth << " | "
          << r.samples << " | " << fixed(r.timings.sensors, 2) << " s | "
          << fixed(r.timings.capture, 2) << " s | " << fixed(r.timings.encode, 2) << " s |\n";
  }
  writeTextAtomically(c.out / "timing.csv", csv.str());
  writeResult(c, "Timing (the paper's Table statistics)",
              "Library scenes on this 2-core machine: the object's surface samples and sensors, "
              "the trajectory samples recorded, and the time of each stage.\n\n" +
                  table.str() +
                  "\nThe paper (its table): 0.3k-5.5k object samples in 0.18-2.23 s, 1.6k-17.7k "
                  "sensors at octree levels 6-10, 79k-991k trajectory samples, motion drivers "
                  "sampled in 80-600 s, signatures in 0.34-2.82 s.\n\n"
                  "Where we differ: our scenes are shorter (2.4-5 s captures against the "
                  "paper's ~60 s), so fewer samples, and simulation and tracking run together.\n",
              std::chrono::duration<double>(Clock::now() - start).count());
}

const std::vector<Experiment>& experiments() {
  static const std::vector<Experiment> all = {
      {"orientation", "Fig. rotation_behavior",
       "a hand grasping a mug and a bottle in 29 arrangements each (T1, T2, T3)", orientation},
      {"retrieval", "Fig. pr_diagrams",
       "PR of the signature, D2 and LFD on the demonstration datasets", retrievalExperiment},
      {"prediction", "Fig. motion_prediction",
       "sit / lie / walk predicted from the first k of 8 time spans", predictionExperiment},
      {"timing", "Table statistics", "samples, sensors and stage times of library scenes", timing},
  };
  return all;
}

struct ExperimentArgs {
  std::string name, output = "out/experiments";
  bool reduced = false;
};

void runExperiments(const ExperimentArgs& a, const CommonOptions& common) {
  std::vector<const Experiment*> chosen;
  for (const auto& e : experiments())
    if (a.name == "all" || a.name == e.name) chosen.push_back(&e);
  if (chosen.empty()) {
    std::string names;
    for (const auto& e : experiments()) names += " " + e.name;
    throw ConfigError("experiments run: no experiment '" + a.name + "' (valid: all" + names + ")");
  }
  for (const Experiment* e : chosen) {
    std::cerr << "experiment " << e->name << (a.reduced ? " (reduced)" : "") << "\n";
    e->run(Context{fs::path(a.output) / e->name, a.reduced, common});
  }
}

}  // namespace

void registerExperimentCommands(CommandSet& commands) {
  CLI::App* ex = commands.add(
      "experiments", "The paper's experiments from the project's scenes (docs/paper_results.md)",
      [] {});
  ex->require_subcommand(1);
  commands.add(ex, "list", "Name each experiment and the paper's figure it reproduces", [] {
    for (const auto& e : experiments())
      std::printf("  %-12s %-24s %s\n", e.name.c_str(), e.paper.c_str(), e.description.c_str());
  });
  auto a = std::make_shared<ExperimentArgs>();
  CLI::App* run = commands.add(ex, "run", "Run one experiment, or all",
                               [a, &commands] { runExperiments(*a, commands.common()); });
  run->add_option("name", a->name, "An experiment of `experiments list`, or all")->required();
  run->add_option("-o,--output", a->output, "Output folder (OUT/<experiment>/ each)")
      ->capture_default_str();
  run->add_flag("--reduced", a->reduced,
                "The small version the test suite runs (fewer arrangements, datasets, scenes)");
}

}  // namespace il::apps
