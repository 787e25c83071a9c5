// `landscape experiments list|run`: the paper's experiments from the project's own scenes and
// procedural objects, each writing its plot, its numbers (CSV) and a result.md that puts our
// figures beside the paper's (docs/paper_results.md collects them).
#include <chrono>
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
#include "il/analysis/embedding.h"
#include "il/analysis/prediction.h"
#include "il/analysis/retrieval.h"
#include "il/apps/command.h"
#include "il/apps/experiments.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/scenes/dataset.h"
#include "il/scenes/runner.h"
#include "il/scenes/scene.h"

namespace il::apps::experiment {

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "n/a";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

scenes::DatasetSpec librarySpec(const std::string& name) {
  return scenes::loadDatasetSpec(scenes::datasetLibraryDir() / (name + ".json"));
}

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

void writeResult(const Context& c, const std::string& title, const std::string& body) {
  const double seconds = std::chrono::duration<double>(Clock::now() - c.start).count();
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

std::pair<double, double> separation(const std::vector<landscape::Signature>& sigs,
                                     const std::vector<std::string>& labels) {
  const auto d = analysis::signatureDistanceMatrix(sigs);
  return {analysis::evaluateRetrieval(d, labels).map,
          analysis::classDistanceRatios(d, labels).overall.ratio};
}

}  // namespace il::apps::experiment

namespace il::apps {
namespace {

using namespace experiment;

struct Experiment {
  std::string name, paper, description;
  std::function<void(const Context&)> run;
};

// --- orientation -------------------------------------------------------------------------

/// The arrangement family of an item id: canonical, T1 (rot_), T2 (tilt_), T3 (orbit_).
std::string family(const std::string& item) {
  if (item.find("_rot_") != std::string::npos) return "T1";
  if (item.find("_tilt_") != std::string::npos) return "T2";
  if (item.find("_orbit_") != std::string::npos) return "T3";
  return "canonical";
}

void orientation(const Context& c) {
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
          "figures.\n");
}

// --- retrieval ---------------------------------------------------------------------------

void retrievalExperiment(const Context& c) {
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
                  "behind; on `seating` the furniture differs in shape, and LFD comes close.\n");
}

// --- prediction --------------------------------------------------------------------------

void predictionExperiment(const Context& c) {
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
                  "against the paper's motion-capture and animation set.\n");
}

// --- settings sweeps: parameters, field resolution ---------------------------------------

/// The signatures of `spec`'s items with `mutate` applied to each item's scene: for settings
/// a dataset does not override (sensor depth, particle counts, field resolution). Items run
/// with their dataset seeds, nothing is written.
std::vector<landscape::Signature> mutatedSignatures(
    const scenes::DatasetSpec& spec, const std::function<void(scenes::Scene&)>& mutate,
    const std::string& stage, const CommonOptions& common) {
  scenes::ItemRunner runner(spec, common.drivers);
  const auto items = scenes::datasetItems(spec);
  const ProgressFn progress = makeProgressPrinter(common.quiet);
  std::vector<landscape::Signature> out;
  for (const auto& item : items) {
    out.push_back(runner.signature(item, item.seed, mutate));
    report(progress, stage, double(out.size()) / double(items.size()));
  }
  return out;
}

struct Sweep {
  std::string title, parameter, paper, differ;
  std::vector<std::string> values;
  std::function<void(scenes::Scene&, std::size_t)> apply;  ///< value k onto a scene
};

/// Runs `body` (sit / lie / walk) once per value of the sweep: mAP and ratio per value.
void runSweep(const Context& c, const Sweep& w, const std::string& file) {
  const scenes::DatasetSpec spec = librarySpec("body");
  std::vector<std::string> labels;
  for (const auto& item : scenes::datasetItems(spec))
    labels.push_back(spec.objects[item.object_index].label);
  std::ostringstream csv, table;
  csv << w.parameter << ",map,ratio\n";
  table << "| " << w.parameter << " | mAP | external / internal |\n|---|---|---|\n";
  analysis::ChartSeries maps{"mAP", {}}, ratios{"external / internal", {}};
  for (std::size_t k = 0; k < w.values.size(); ++k) {
    const auto sigs = mutatedSignatures(
        spec, [&](scenes::Scene& s) { w.apply(s, k); }, w.parameter + " " + w.values[k], c.common);
    const auto [map, ratio] = separation(sigs, labels);
    csv << w.values[k] << "," << fixed(map, 6) << "," << fixed(ratio, 6) << "\n";
    table << "| " << w.values[k] << " | " << fixed(map, 2) << " | " << fixed(ratio, 2) << " |\n";
    maps.values.push_back(map);
    ratios.values.push_back(ratio);
  }
  writeTextAtomically(c.out / (file + ".csv"), csv.str());
  const std::vector<analysis::ChartSeries> series = {maps, ratios};
  writeTextAtomically(
      c.out / (file + ".svg"),
      analysis::lineChartSvg(w.values, series, w.title + ": body (sit / lie / walk)", w.parameter,
                             "value"));
  writeResult(c, w.title,
              "Sit / lie / walk (`body`, 12 items), its items run once per " + w.parameter +
                  " with everything else as in the templates; retrieval mAP and the "
                  "external / internal mean distance ratio (higher separates better).\n\n" +
                  table.str() + "\nThe paper: " + w.paper + "\n\nWhere we differ: " + w.differ +
                  "\n");
}

void parameters(const Context& c) {
  const std::vector<std::size_t> particles =
      c.reduced ? std::vector<std::size_t>{250, 2000}
                : std::vector<std::size_t>{250, 500, 1000, 2000, 4000};
  const std::vector<int> levels =
      c.reduced ? std::vector<int>{4, 8} : std::vector<int>{4, 5, 6, 7, 8, 9};
  Sweep p{"Parameters: motion particles (the paper's Fig. comparison bars)",
          "motion particles",
          "internal and external distances of sit / lie / walk for 250-4,000 motion particles "
          "and octree levels 5-9 against uniform grids; 2,000 particles and levels 7-8 did best.",
          "uniform sensor grids are not implemented; our datasets have three seeded instances "
          "per class.",
          {},
          [&](scenes::Scene& s, std::size_t k) {
            for (auto& d : s.drivers) d.particle_count = particles[k];
          }};
  for (auto n : particles) p.values.push_back(std::to_string(n));
  runSweep(Context{c.out / "particles", c.reduced, c.common}, p, "particles");
  Sweep l = p;
  l.title = "Parameters: octree levels (the paper's Fig. comparison bars)";
  l.parameter = "octree levels";
  l.values.clear();
  for (int v : levels) l.values.push_back(std::to_string(v));
  l.apply = [&](scenes::Scene& s, std::size_t k) { s.sensors.max_depth = levels[k]; };
  runSweep(Context{c.out / "levels", c.reduced, c.common}, l, "levels");
}

void fieldResolution(const Context& c) {
  const std::vector<int> res = c.reduced ? std::vector<int>{4, 8} : std::vector<int>{4, 8, 16};
  Sweep w{"Field resolution",
          "field resolution",
          "4³, 8³ and 16³ cells per sensor: \"somehow independent\", 8³ best.",
          "the same body dataset as the parameter sweep; the paper does not say on which data "
          "it compared.",
          {},
          [&](scenes::Scene& s, std::size_t k) { s.encoder.field_resolution = res[k]; }};
  for (int r : res) w.values.push_back(std::to_string(r) + "^3");
  runSweep(c, w, "field_resolution");
}

// --- two drivers -------------------------------------------------------------------------

void twoDrivers(const Context& c) {
  // pour_and_grasp_cup on seeded cups, with its fluid (driver 0), its hand (driver 1) or both:
  // one scene, so that all signatures compare.
  scenes::DatasetSpec spec;
  spec.template_scene = scenes::resolveScenePath("pour_and_grasp_cup");
  spec.placement.fit = scenes::FitRule::None;
  for (int k = 1; k <= (c.reduced ? 2 : 4); ++k) {
    auto o = scenes::expandObjects("builtin:cup?seed=" + std::to_string(k));
    spec.objects.insert(spec.objects.end(), o.begin(), o.end());
  }
  struct Config {
    std::string label;
    std::vector<std::size_t> keep;  ///< driver indices kept
  };
  const std::vector<Config> configs = {{"fluid", {0}}, {"hand", {1}}, {"hand+fluid", {0, 1}}};
  std::vector<landscape::Signature> sigs;
  std::vector<std::string> names, labels;
  for (const auto& config : configs) {
    const auto part = mutatedSignatures(
        spec,
        [&](scenes::Scene& s) {
          std::vector<scenes::DriverSpec> kept;
          for (std::size_t i : config.keep) kept.push_back(s.drivers.at(i));
          s.drivers = kept;
          if (c.reduced) s.capture.duration_seconds = 1.2;
        },
        "drivers: " + config.label, c.common);
    for (std::size_t i = 0; i < part.size(); ++i) {
      sigs.push_back(part[i]);
      names.push_back(config.label + " cup " + std::to_string(i + 1));
      labels.push_back(config.label);
    }
  }
  const auto d = analysis::signatureDistanceMatrix(sigs);
  const auto ratios = analysis::classDistanceRatios(d, labels);
  std::ostringstream csv, table;
  csv << "drivers,items,internal_mean,external_mean,ratio\n";
  table << "| drivers | scenes | mean distance inside | to the others | ratio "
           "|\n|---|---|---|---|---|\n";
  for (const auto& r : ratios.classes) {
    csv << r.label << "," << r.items << "," << fixed(r.internal_mean, 6) << ","
        << fixed(r.external_mean, 6) << "," << fixed(r.ratio, 6) << "\n";
    table << "| " << r.label << " | " << r.items << " | " << fixed(r.internal_mean) << " | "
          << fixed(r.external_mean) << " | " << fixed(r.ratio, 2) << " |\n";
  }
  writeTextAtomically(c.out / "two_drivers.csv", csv.str());
  analysis::writeEmbeddingSvg(c.out / "mds.svg", analysis::classicalMds(d, 2).coordinates, names,
                              labels, "one and two drivers on cups");
  writeResult(c, "Two drivers at once (the paper's Fig. multiple_motions)",
              "`pour_and_grasp_cup` on " + std::to_string(sigs.size() / 3) +
                  " seeded cups, run with its fluid only, its hand only, and both: " +
                  std::to_string(sigs.size()) +
                  " scenes of one scene file, so the signatures compare. `mds.svg` embeds "
                  "them.\n\n" +
                  table.str() +
                  "\nThe paper: ten scenes of one and two motion drivers on a cup; \"the MDS "
                  "embedding shows that our method allows to produce a more principled "
                  "clustering of the interactions when two motion drivers are used\".\n\n"
                  "Where we differ: our hand is procedural and our fluid is our SPH solver; the "
                  "paper shows the embedding without numbers, so the ratios (external over "
                  "internal mean distance, per configuration) are ours.\n");
}

// --- speed ------------------------------------------------------------------------------

void speed(const Context& c) {
  const std::vector<std::string> actions =
      c.reduced ? std::vector<std::string>{"sit_chair"}
                : std::vector<std::string>{"sit_chair", "lie_bed", "walk_floor"};
  const std::vector<double> speeds = {1, 2, 4};
  std::ostringstream csv, table;
  csv << "mode,scene,speed_a,speed_b,distance\n";
  table << "| scene | time-variant 1x-2x | 1x-4x | normalized 1x-2x | 1x-4x |\n"
           "|---|---|---|---|---|\n";
  std::map<std::string, std::map<std::string, std::vector<double>>> rows;  // scene -> mode -> d
  for (const auto mode : {landscape::FieldMode::TimeVariant, landscape::FieldMode::Normalized}) {
    const std::string modeName(landscape::fieldModeName(mode));
    std::vector<landscape::Signature> sigs;
    std::vector<std::string> names, labels;
    const ProgressFn progress = makeProgressPrinter(c.common.quiet);
    for (const auto& action : actions) {
      const scenes::Scene base =
          scenes::loadScene(scenes::resolveScenePath(action), c.common.drivers);
      for (double v : speeds) {
        scenes::Scene scene = base;
        scene.encoder.field_mode = mode;
        for (auto& d : scene.drivers) d.skinned.speed_factor = v;
        scenes::RunOptions o;
        o.seed = c.common.seed;
        sigs.push_back(scenes::runScene(scene, o).signature);
        names.push_back(action + " " + fixed(v, 0) + "x");
        labels.push_back(action);
        report(progress, "speed (" + modeName + ")",
               double(sigs.size()) / double(actions.size() * speeds.size()));
      }
    }
    const auto d = analysis::signatureDistanceMatrix(sigs);
    for (std::size_t a = 0; a < actions.size(); ++a) {
      const std::size_t base = a * speeds.size();
      for (std::size_t k = 1; k < speeds.size(); ++k) {
        csv << modeName << "," << actions[a] << ",1," << fixed(speeds[k], 0) << ","
            << fixed(d(base, base + k), 6) << "\n";
        rows[actions[a]][modeName].push_back(d(base, base + k));
      }
    }
    analysis::writeEmbeddingSvg(c.out / ("mds_" + modeName + ".svg"),
                                analysis::classicalMds(d, 2).coordinates, names, labels,
                                "speed variants, " + modeName);
  }
  for (const auto& action : actions) {
    const auto& tv = rows[action]["time_variant"];
    const auto& nm = rows[action]["normalized"];
    table << "| `" << action << "` | " << fixed(tv[0]) << " | " << fixed(tv[1]) << " | "
          << fixed(nm[0]) << " | " << fixed(nm[1]) << " |\n";
  }
  writeTextAtomically(c.out / "speed.csv", csv.str());
  writeResult(c, "Speed (the paper's Fig. human_walks, top left)",
              "Each action played at 1x, 2x and 4x (`speed_factor`), encoded time-variant (cell "
              "vectors in m/s) and normalized (unit-length vectors): the signature distance "
              "of the 2x and 4x runs from the 1x run. `mds_time_variant.svg` and "
              "`mds_normalized.svg` embed all runs.\n\n" +
                  table.str() +
                  "\nThe paper: \"normalizing or emphasizing the velocity in the computation "
                  "yields different results. Taking the velocities into consideration acts like "
                  "a switch that allows to further differentiate subtle variations\".\n\n"
                  "Where we differ: the paper's speed comparison with ICON and its static-"
                  "snapshot baseline (poses sampled at relative times, blind to speed by "
                  "construction) are not reproduced; the actions are the procedural humanoid's.\n");
}

// --- timing ------------------------------------------------------------------------------

void timing(const Context& c) {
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
                  "paper's ~60 s), so fewer samples, and simulation and tracking run together.\n");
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
      {"parameters", "Fig. comparison bars",
       "sit / lie / walk separation over motion-particle counts and octree levels", parameters},
      {"two_drivers", "Fig. multiple_motions",
       "a cup with fluid, a hand, or both at once; MDS and separation", twoDrivers},
      {"speed", "Fig. human_walks", "actions at 1x, 2x, 4x, time-variant against normalized",
       speed},
      {"field_resolution", "Sec. evaluation", "sit / lie / walk separation at 4³, 8³, 16³ cells",
       fieldResolution},
      {"margin", "Sec. evaluation",
       "the class ratio of the signature at 16, 8 and 4 bins against D2's", marginExperiment},
      {"weights", "Sec. signature distance",
       "attribute weights fitted across families, tested on held-out families", weightsExperiment},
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
