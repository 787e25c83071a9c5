// `landscape retrieve`, `embed` and `predict`: the analysis of a dataset folder
// (docs/dataset_format.md; what they write is in docs/analysis.md).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "il/analysis/analysis_plots.h"
#include "il/analysis/distance_matrix.h"
#include "il/analysis/embedding.h"
#include "il/analysis/light_field.h"
#include "il/analysis/prediction.h"
#include "il/analysis/report.h"
#include "il/analysis/retrieval.h"
#include "il/analysis/shape_distribution.h"
#include "il/analysis/weight_fitting.h"
#include "il/apps/command.h"
#include "il/apps/dataset_analysis.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/json.h"
#include "il/core/mesh_io.h"
#include "il/landscape/signature_io.h"
#include "il/scenes/dataset_folder.h"

namespace il::apps {
namespace {

namespace fs = std::filesystem;
using analysis::DistanceMatrix;
using scenes::DatasetFolder;
using namespace dataset_analysis;  // the commands' shared layer

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

void printQuery(const DatasetFolder& ds, const AnalysisArgs& a, const CommonOptions& common) {
  const auto found = std::find(ds.items.begin(), ds.items.end(), a.query);
  const std::size_t self =
      found == ds.items.end() ? static_cast<std::size_t>(-1) : found - ds.items.begin();
  if (self == static_cast<std::size_t>(-1) && !fs::exists(a.query)) {
    throw ConfigError("--query: '" + a.query + "' is neither an item of " + ds.dir.string() +
                      " nor a file");
  }
  std::vector<double> d(ds.items.size());
  const Descriptor kind = descriptorOf(a);
  if (kind == Descriptor::D2) {
    const auto d2 = readD2(ds, outputDir(a), d2Options(common), makeProgressPrinter(common.quiet));
    const auto q = self != static_cast<std::size_t>(-1)
                       ? d2[self]
                       : analysis::computeD2(loadMesh(a.query), d2Options(common));
    for (std::size_t j = 0; j < d.size(); ++j) d[j] = analysis::d2Distance(q, d2[j]);
  } else if (kind == Descriptor::Lfd) {
    const auto lfd =
        readLfd(ds, outputDir(a), lfdOptions(common), makeProgressPrinter(common.quiet));
    const auto q = self != static_cast<std::size_t>(-1)
                       ? lfd[self]
                       : analysis::computeLfd(loadMesh(a.query), lfdOptions(common));
    for (std::size_t j = 0; j < d.size(); ++j) d[j] = analysis::lfdDistance(q, lfd[j]);
  } else {
    const auto sigs = analysedSignatures(ds, a, makeProgressPrinter(common.quiet));
    const auto w = resolveWeights(a);
    const auto q =
        self != static_cast<std::size_t>(-1)
            ? sigs[self]
            : landscape::mergeBins(landscape::readSignature(a.query), mergeBinsOf(ds, a));
    for (std::size_t j = 0; j < d.size(); ++j) {
      try {
        d[j] = landscape::distance(q, sigs[j], w);
      } catch (const IncompatibleError& e) {
        throw IncompatibleError("--query '" + a.query + "' vs item '" + ds.items[j] +
                                "': " + e.what());
      }
    }
  }
  std::printf("rank  distance     label  item\n");
  std::size_t rank = 0;
  for (const auto& nb : analysis::nearestNeighbours(d, a.k, self)) {
    std::printf("%4zu  %.9f  %s  %s\n", ++rank, nb.distance, ds.labels[nb.index].c_str(),
                ds.items[nb.index].c_str());
  }
}

void fitWeights(const DatasetFolder& ds, const AnalysisArgs& a, const CommonOptions& common) {
  if (descriptorOf(a) != Descriptor::Signature)
    throw ConfigError("--fit-weights applies to signatures, not to --descriptor " + a.descriptor);
  const auto sigs = analysedSignatures(ds, a, makeProgressPrinter(common.quiet));
  analysis::WeightFitOptions o;
  o.train_fraction = a.train_fraction;
  o.seed = common.seed.value_or(1);
  o.initial = resolveWeights(a);
  o.validate("--fit-weights");
  const auto perAttribute = analysis::attributeDistanceMatrices(sigs, -1, ds.items);
  const auto r = analysis::fitWeights(perAttribute, ds.labels, o);
  const fs::path file = outputDir(a) / "weights.json";
  analysis::writeWeightsFile(file, r.weights, &r);
  std::printf("split (seed %llu): %zu training, %zu held-out items\n",
              static_cast<unsigned long long>(o.seed), r.split.train.size(), r.split.test.size());
  std::printf("mAP            initial   fitted\n");
  std::printf("  training     %.4f    %.4f\n", r.train_map_initial, r.train_map);
  std::printf("  held-out     %.4f    %.4f\n", r.test_map_initial, r.test_map);
  std::printf("weights (sum %d):", landscape::kAttributeCount);
  for (int i = 0; i < landscape::kAttributeCount; ++i) {
    std::printf(" %s=%.4g", std::string(landscape::attributeName(landscape::Attribute(i))).c_str(),
                r.weights.w[i]);
  }
  std::printf("\nwrote %s\n", file.string().c_str());
}

std::vector<analysis::PrCurve> prCurves(const analysis::RetrievalEvaluation& r) {
  std::vector<analysis::PrCurve> curves;
  for (const auto& c : r.classes) {
    if (c.queries) curves.push_back({c.label, r.recall_levels, c.precision_at});
  }
  curves.push_back({"all (mAP " + num(r.map) + ")", r.recall_levels, r.precision_at});
  return curves;
}

/// Why the items do not form two labelled classes or more, or "" when they do. Retrieval
/// figures, prediction accuracy and class ratios compare classes: without labels they would
/// print "mAP 1" or nan.
std::string missingClasses(const DatasetFolder& ds) {
  const auto unlabelled = std::count(ds.labels.begin(), ds.labels.end(), std::string());
  const std::set<std::string> classes(ds.labels.begin(), ds.labels.end());
  const std::size_t named = classes.size() - (unlabelled > 0 ? 1 : 0);
  if (unlabelled == 0 && named >= 2) return "";
  return std::to_string(unlabelled) + " of " + std::to_string(ds.labels.size()) +
         " items have no label and " + std::to_string(named) + " classes are named";
}

void requireClasses(const DatasetFolder& ds, const std::string& what) {
  if (const std::string why = missingClasses(ds); !why.empty()) {
    throw ConfigError(ds.dir.string() + ": " + what + " needs at least two labelled classes; " +
                      why + " (give labels in the spec or with --labels, docs/dataset_format.md)");
  }
}

/// `retrieve --descriptor signature,d2,lfd`: the overall PR curve and mAP of each descriptor
/// on one plot (the paper's retrieval figure), pr_compare.svg and pr_compare.csv.
void compareDescriptors(const DatasetFolder& ds, const AnalysisArgs& a,
                        const CommonOptions& common) {
  std::vector<std::string> names;
  std::stringstream list(a.descriptor);
  for (std::string name; std::getline(list, name, ',');) names.push_back(name);
  std::vector<analysis::PrCurve> curves;
  std::ostringstream csv;
  csv << "descriptor,recall,precision\n";
  std::printf("%zu items, %zu classes\n", ds.items.size(),
              std::set<std::string>(ds.labels.begin(), ds.labels.end()).size());
  for (const std::string& name : names) {
    AnalysisArgs one = a;
    one.descriptor = name;
    if (name != "signature") {  // the weights given are the signature's
      one.weights.clear();
      one.weights_file.clear();
    }
    const auto r = analysis::evaluateRetrieval(datasetDistances(ds, one, common), ds.labels);
    curves.push_back({name + " (mAP " + num(r.map) + ")", r.recall_levels, r.precision_at});
    for (std::size_t l = 0; l < r.recall_levels.size(); ++l)
      csv << name << "," << num(r.recall_levels[l]) << "," << num(r.precision_at[l]) << "\n";
    std::printf("  %-10s mAP %s\n", name.c_str(), num(r.map).c_str());
  }
  const fs::path out = outputDir(a);
  writeTextAtomically(out / "pr_compare.csv", csv.str());
  analysis::writePrCurvesSvg(out / "pr_compare.svg", curves,
                             "retrieval by descriptor: " + ds.dir.filename().string());
  std::printf("wrote %s\n", (out / "pr_compare.svg").string().c_str());
}

void retrieve(const AnalysisArgs& a, const CommonOptions& common) {
  if (!a.query.empty() && a.fit) throw ConfigError("--query and --fit-weights exclude each other");
  const DatasetFolder ds = scenes::readDatasetFolder(a.dataset);
  if (a.descriptor.find(',') != std::string::npos) {
    if (!a.query.empty() || a.fit)
      throw ConfigError(
          "--descriptor with a list compares descriptors; drop --query and --fit-weights");
    requireClasses(ds, "retrieval evaluation");
    return compareDescriptors(ds, a, common);
  }
  if (!a.query.empty()) return printQuery(ds, a, common);
  requireClasses(ds, a.fit ? "weight fitting" : "retrieval evaluation");
  if (a.fit) return fitWeights(ds, a, common);
  const fs::path out = outputDir(a);
  const DistanceMatrix d = datasetDistances(ds, a, common);
  const auto r = analysis::evaluateRetrieval(d, ds.labels);
  std::ostringstream pr, map;
  pr << "class,recall,precision\n";
  auto curveRows = [&](const std::string& name, const std::vector<double>& p) {
    for (std::size_t l = 0; l < p.size(); ++l) {
      pr << csvField(name) << "," << num(r.recall_levels[l]) << "," << num(p[l]) << "\n";
    }
  };
  for (const auto& c : r.classes) {
    if (c.queries) curveRows(c.label, c.precision_at);
  }
  curveRows("all", r.precision_at);
  map << "scope,name,label,average_precision\n";
  for (std::size_t i = 0; i < ds.items.size(); ++i) {
    map << "item," << csvField(ds.items[i]) << "," << csvField(ds.labels[i]) << ","
        << num(r.average_precision[i]) << "\n";
  }
  for (const auto& c : r.classes) {
    map << "class," << csvField(c.label) << "," << csvField(c.label) << "," << num(c.map) << "\n";
  }
  map << "all,all,," << num(r.map) << "\n";
  writeTextAtomically(out / "pr_curve.csv", pr.str());
  writeTextAtomically(out / "map.csv", map.str());
  const auto curves = prCurves(r);
  analysis::writePrCurvesSvg(out / "pr_curve.svg", curves,
                             "retrieval (" + a.descriptor + "): " + ds.dir.filename().string());
  const std::string merged = mergeNote(ds, a);
  std::printf("%zu items, %zu classes, descriptor %s%s\n", ds.items.size(), r.classes.size(),
              a.descriptor.c_str(), merged.empty() ? "" : (" (" + merged + ")").c_str());
  for (const auto& c : r.classes) {
    std::printf("  %-20s mAP %s  (%zu items)\n", c.label.c_str(),
                c.queries ? num(c.map).c_str() : "n/a (single item)", c.items);
  }
  std::printf("  %-20s mAP %s\nwrote %s\n", "overall", num(r.map).c_str(), out.string().c_str());
}

void embed(const AnalysisArgs& a, const CommonOptions& common) {
  const DatasetFolder ds = scenes::readDatasetFolder(a.dataset);
  const fs::path out = outputDir(a);
  const DistanceMatrix d = datasetDistances(ds, a, common);
  const auto e = analysis::classicalMds(d, 2);
  const bool classes = missingClasses(ds).empty();  // the embedding needs none; the ratios do
  const auto ratios =
      classes ? analysis::classDistanceRatios(d, ds.labels) : analysis::DistanceRatios{};
  std::ostringstream emb, dist, ratio, eig;
  emb << "item,label,x,y\n";
  dist << "item";
  for (const auto& item : ds.items) dist << "," << csvField(item);
  dist << "\n";
  for (std::size_t i = 0; i < ds.items.size(); ++i) {
    emb << csvField(ds.items[i]) << "," << csvField(ds.labels[i]) << "," << num(e.coordinates(i, 0))
        << "," << num(e.coordinates(i, 1)) << "\n";
    dist << csvField(ds.items[i]);
    for (std::size_t j = 0; j < ds.items.size(); ++j) dist << "," << num(d(i, j));
    dist << "\n";
  }
  ratio << "label,items,internal_mean,external_mean,ratio\n";
  auto ratioRow = [&](const analysis::ClassDistanceRatio& c) {
    ratio << csvField(c.label) << "," << c.items << "," << num(c.internal_mean) << ","
          << num(c.external_mean) << "," << num(c.ratio) << "\n";
  };
  for (const auto& c : ratios.classes) ratioRow(c);
  if (classes) ratioRow(ratios.overall);
  eig << "index,eigenvalue\n";
  for (std::size_t k = 0; k < e.eigenvalues.size(); ++k)
    eig << k << "," << num(e.eigenvalues[k]) << "\n";
  writeTextAtomically(out / "embedding.csv", emb.str());
  writeTextAtomically(out / "distances.csv", dist.str());
  writeTextAtomically(out / "class_ratio.csv", ratio.str());
  writeTextAtomically(out / "mds_eigenvalues.csv", eig.str());
  const std::string name = ds.dir.filename().string() + " (" + a.descriptor + ")";
  analysis::writeEmbeddingSvg(out / "embedding.svg", e.coordinates, ds.items, ds.labels,
                              "MDS embedding: " + name);
  analysis::writeDistanceMatrixSvg(out / "distances.svg", d, ds.items, ds.labels,
                                   "distances: " + name);
  std::printf("MDS: 2 axes show %.1f %% of the eigenvalue mass (eigenvalues %.4g, %.4g)\n",
              100.0 * e.explained, e.eigenvalues[0],
              e.eigenvalues.size() > 1 ? e.eigenvalues[1] : 0.0);
  if (classes) {
    std::printf("class                 internal   external   external/internal\n");
    auto print = [](const analysis::ClassDistanceRatio& c) {
      std::printf("  %-18s  %.6f   %.6f   %s\n", c.label.c_str(), c.internal_mean, c.external_mean,
                  num(c.ratio).c_str());
    };
    for (const auto& c : ratios.classes) print(c);
    print(ratios.overall);
  } else {
    std::printf("class ratios: not computed, the items are not labelled in two classes or more\n");
  }
  std::printf("wrote %s\n", out.string().c_str());
}

void predict(const AnalysisArgs& a, const CommonOptions& common) {
  if (a.descriptor != "signature") {
    throw ConfigError("predict works on signature prefixes; --descriptor must be signature");
  }
  const DatasetFolder ds = scenes::readDatasetFolder(a.dataset);
  requireClasses(ds, "prediction");
  const fs::path out = outputDir(a);
  const auto sigs = analysedSignatures(ds, a, makeProgressPrinter(common.quiet));
  analysis::PredictionOptions o;
  o.weights = resolveWeights(a);
  o.neighbours = a.neighbours;
  o.validate("predict");
  const auto results = analysis::evaluatePrediction(sigs, ds.labels, o, ds.items);
  std::ostringstream csv;
  csv << "spans";
  for (double r : o.retrieval.recall_levels) csv << ",precision_at_recall_" << num(r);
  csv << ",map,accuracy\n";
  std::vector<analysis::PrCurve> curves;
  std::printf("k spans  precision@recall0.5  mAP      %d-NN accuracy\n", o.neighbours);
  for (const auto& r : results) {
    csv << r.spans;
    for (double p : r.retrieval.precision_at) csv << "," << num(p);
    csv << "," << num(r.retrieval.map) << "," << num(r.accuracy) << "\n";
    curves.push_back({"k = " + std::to_string(r.spans) + " of " + std::to_string(results.size()),
                      r.retrieval.recall_levels, r.retrieval.precision_at});
    std::printf(
        "  %2d     %.4f               %.4f   %.4f\n", r.spans,
        analysis::precisionAtRecall(r.retrieval.recall_levels, r.retrieval.precision_at, 0.5),
        r.retrieval.map, r.accuracy);
  }
  writeTextAtomically(out / "predict.csv", csv.str());
  analysis::writePrCurvesSvg(
      out / "predict.svg", curves,
      "prediction from the first k time spans: " + ds.dir.filename().string());
  std::printf("wrote %s\n", out.string().c_str());
}

/// What the page says about how the dataset was made: dataset.json's name, templates, seed
/// and field mode. A folder without a readable manifest still gets a page (the other
/// analysis commands need only index.jsonl too), with a note instead.
std::vector<std::pair<std::string, std::string>> manifestFacts(const DatasetFolder& ds,
                                                               std::string& name) {
  std::vector<std::pair<std::string, std::string>> facts;
  const fs::path file = ds.dir / "dataset.json";
  nlohmann::json m;
  try {
    m = parseJson(readFile(file), file.string());
  } catch (const Error& e) {
    facts.emplace_back("dataset.json", std::string("not read (") + e.what() + ")");
    return facts;
  }
  if (m.contains("name") && m["name"].is_string()) name = m["name"].get<std::string>();
  if (m.contains("templates") && m["templates"].is_array()) {
    std::string list;
    for (const auto& t : m["templates"]) {
      if (t.contains("name") && t["name"].is_string())
        list += (list.empty() ? "" : ", ") + t["name"].get<std::string>();
    }
    if (!list.empty()) facts.emplace_back("templates", list);
  }
  if (m.contains("seed") && m["seed"].is_number()) facts.emplace_back("seed", m["seed"].dump());
  if (m.contains("field_mode") && m["field_mode"].is_string())
    facts.emplace_back("field mode", m["field_mode"].get<std::string>());
  return facts;
}

/// The `warnings` of an item's item.json (thin walls, ...); a line saying so when the file
/// cannot be read, so that the page shows it rather than nothing.
std::vector<std::string> itemWarnings(const fs::path& folder) {
  const fs::path file = folder / "item.json";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return {};
  try {
    const nlohmann::json j = parseJson(readFile(file), file.string());
    std::vector<std::string> out;
    if (j.contains("warnings") && j["warnings"].is_array()) {
      for (const auto& w : j["warnings"]) {
        if (w.is_string()) out.push_back(w.get<std::string>());
      }
    }
    return out;
  } catch (const Error& e) {
    return {std::string("item.json unreadable: ") + e.what()};
  }
}

void report(const AnalysisArgs& a, const CommonOptions& common, std::size_t neighbours) {
  const DatasetFolder ds = scenes::readDatasetFolder(a.dataset);
  const fs::path file = a.output.empty() ? fs::path(a.dataset) / "report.html" : fs::path(a.output);
  analysis::ReportInput in;
  // "ds/" normalises to "ds/" with an empty filename: the folder's own name is wanted.
  const fs::path dir = fs::absolute(ds.dir).lexically_normal();
  in.title = (dir.has_filename() ? dir : dir.parent_path()).filename().string();
  in.facts = manifestFacts(ds, in.title);
  std::string weights;
  if (descriptorOf(a) == Descriptor::Signature) {
    const auto w = resolveWeights(a);
    for (int i = 0; i < landscape::kAttributeCount; ++i) {
      weights += (i ? ", " : "") + std::string(landscape::attributeName(landscape::Attribute(i))) +
                 " " + num(w.w[i]);
    }
  }
  if (const std::string merged = mergeNote(ds, a); !merged.empty()) weights += "; " + merged;
  in.facts.emplace_back("descriptor",
                        a.descriptor + (weights.empty() ? "" : " (weights " + weights + ")"));
  for (std::size_t i = 0; i < ds.items.size(); ++i) {
    const fs::path folder = ds.signatures[i].parent_path();
    in.items.push_back({ds.items[i], ds.labels[i], folder / "preview.png", itemWarnings(folder)});
  }
  for (const auto& f : ds.failed) in.failed.push_back({f.item, f.label, f.error});
  AnalysisArgs distanceArgs = a;
  distanceArgs.output.clear();  // -o names the page; the D2 cache stays in DATASET/analysis
  in.distances = datasetDistances(ds, distanceArgs, common);
  in.neighbours = neighbours;
  writeTextAtomically(file, analysis::datasetReportHtml(in, makeProgressPrinter(common.quiet)));
  std::printf("wrote %s (%zu items)\n", file.string().c_str(), ds.items.size());
}

void addCommon(CLI::App* cmd, AnalysisArgs& a) {
  cmd->add_option("dataset", a.dataset, "Dataset folder (docs/dataset_format.md)")->required();
  cmd->add_option("-o,--output", a.output, "Output folder (default: DATASET/analysis)");
  cmd->add_option("--weights", a.weights,
                  "Attribute weights, e.g. dilatation=2,orientation=2 (others keep defaults, or "
                  "those of --weights-file)");
  cmd->add_option("--weights-file", a.weights_file, "weights.json written by --fit-weights");
  cmd->add_option("--merge-bins", a.merge_bins,
                  "Compare histograms with this many adjacent bins summed (a divisor of the "
                  "signatures' bins; default: the dataset spec's merge_bins, else 1; "
                  "docs/analysis.md)")
      ->check(CLI::Range(1, 1024));
}

}  // namespace

DistanceMatrix descriptorDistances(const DatasetFolder& ds, const std::string& descriptor,
                                   const fs::path& cacheDir, const CommonOptions& common) {
  AnalysisArgs a;
  a.descriptor = descriptor;
  a.output = cacheDir.string();
  return datasetDistances(ds, a, common);
}

void registerAnalysisCommands(CommandSet& commands) {
  auto ra = std::make_shared<AnalysisArgs>();
  CLI::App* r = commands.add(
      "retrieve", "Precision-recall and mAP of a dataset, nearest items of a query, or fit weights",
      [ra, &commands] { retrieve(*ra, commands.common()); });
  addCommon(r, *ra);
  r->add_option("--descriptor", ra->descriptor,
                "signature (default), d2 or lfd (geometry baselines)");
  r->add_option("--query", ra->query,
                "An item id of the dataset, or a signature (mesh for d2) file");
  r->add_option("-k", ra->k, "Neighbours printed by --query")->check(CLI::Range(1, 1000000));
  r->add_flag("--fit-weights", ra->fit, "Learn attribute weights on a training split (--seed)");
  r->add_option("--train-fraction", ra->train_fraction, "Share of each class used for training");

  auto ea = std::make_shared<AnalysisArgs>();
  CLI::App* e = commands.add("embed", "Classical MDS, distance heat map and class distance ratios",
                             [ea, &commands] { embed(*ea, commands.common()); });
  addCommon(e, *ea);
  e->add_option("--descriptor", ea->descriptor,
                "signature (default), d2 or lfd (geometry baselines)");

  auto pa = std::make_shared<AnalysisArgs>();
  CLI::App* p = commands.add("predict",
                             "Leave-one-out prediction of each item's label from its first k spans",
                             [pa, &commands] { predict(*pa, commands.common()); });
  addCommon(p, *pa);
  p->add_option("--neighbours", pa->neighbours, "References that vote on the label")
      ->check(CLI::Range(1, 1000000));

  auto wa = std::make_shared<AnalysisArgs>();
  CLI::App* w = commands.add(
      "report",
      "One self-contained HTML page of a dataset: previews, labels, nearest neighbours, "
      "embedding, distances, PR curves",
      [wa, &commands] { report(*wa, commands.common(), wa->k); });
  w->add_option("dataset", wa->dataset, "Dataset folder (docs/dataset_format.md)")->required();
  w->add_option("-o,--output", wa->output, "The page (default: DATASET/report.html)");
  w->add_option("--weights", wa->weights, "Attribute weights, as for retrieve");
  w->add_option("--weights-file", wa->weights_file, "weights.json written by --fit-weights");
  w->add_option("--descriptor", wa->descriptor,
                "signature (default), d2 or lfd (geometry baselines)");
  w->add_option("-k", wa->k, "Nearest neighbours listed per item")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
}

}  // namespace il::apps
