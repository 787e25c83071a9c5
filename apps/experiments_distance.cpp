// `landscape experiments run weights` and `margin`: the experiments about the signature
// distance itself (issue 14): which attribute weights, how many histogram bins.
#include <cmath>
#include <map>
#include <sstream>

#include "il/analysis/distance_matrix.h"
#include "il/analysis/embedding.h"
#include "il/analysis/retrieval.h"
#include "il/analysis/weight_fitting.h"
#include "il/apps/experiments.h"
#include "il/core/atomic_file.h"

namespace il::apps::experiment {
namespace {

// --- weights -----------------------------------------------------------------------------

/// mAP and external / internal ratio of a dataset's per-attribute matrices under `w`.
std::pair<double, double> separationUnder(const analysis::LabelledAttributeMatrices& d,
                                          const landscape::AttributeWeights& w) {
  const analysis::DistanceMatrix m = analysis::combineAttributeMatrices(d.per_attribute, w);
  return {analysis::evaluateRetrieval(m, d.labels).map,
          analysis::classDistanceRatios(m, d.labels).overall.ratio};
}

std::string weightList(const landscape::AttributeWeights& w) {
  std::string out;
  for (int a = 0; a < landscape::kAttributeCount; ++a) {
    if (a) out += ", ";
    out += std::string(landscape::attributeName(landscape::Attribute(a))) + " " + fixed(w.w[a], 2);
  }
  return out;
}

}  // namespace

/// The issue-14 experiment: are the paper's weights (copied) the best default? Three
/// protocols on the demonstration datasets of every family: a fit on half of one dataset
/// tested on its other half (over several splits), a joint fit on three families tested on
/// the fourth (what a default must do: serve a collection it was not fitted on), and the
/// joint fit on all four (the candidate default, in-sample).
void weightsExperiment(const Context& c) {
  const std::vector<std::string> names =
      c.reduced ? std::vector<std::string>{"body", "seating"}
                : std::vector<std::string>{"pour_containers", "wind_vehicles", "body", "seating"};
  const int splits = c.reduced ? 3 : 10;
  std::vector<analysis::LabelledAttributeMatrices> data;
  for (const std::string& name : names) {
    const scenes::DatasetFolder ds = runSpec(librarySpec(name), c.out / name, c.common);
    const auto sigs = scenes::readDatasetSignatures(ds);
    data.push_back({analysis::attributeDistanceMatrices(sigs, -1, ds.items), ds.labels});
  }
  const landscape::AttributeWeights paper;
  landscape::AttributeWeights uniform;
  uniform.w.fill(1.0);
  const analysis::JointWeightFit all = analysis::fitWeightsJointly(data);
  analysis::writeWeightsFile(c.out / "weights_all_families.json", all.weights);

  std::ostringstream csv, table;
  csv << "dataset,protocol,map,ratio\n";
  table << "| dataset | paper's weights: mAP / ratio | uniform | fitted on the other families "
           "(held out) | fitted on all four (in-sample) | half-split fit: held-out mAP, "
           "paper's / fitted |\n|---|---|---|---|---|---|\n";
  double sumPaper = 0, sumHeldOut = 0, sumPaperRatio = 0, sumHeldOutRatio = 0;
  std::ostringstream heldOutWeights;
  for (std::size_t k = 0; k < data.size(); ++k) {
    std::vector<analysis::LabelledAttributeMatrices> others;
    for (std::size_t j = 0; j < data.size(); ++j) {
      if (j != k) others.push_back(data[j]);
    }
    const analysis::JointWeightFit lofo = analysis::fitWeightsJointly(others);
    heldOutWeights << "- without `" << names[k] << "`: " << weightList(lofo.weights) << "\n";
    // A held-out half needs two items of a class to rank: classes of 3 cannot be split.
    std::map<std::string, int> classSize;
    for (const std::string& l : data[k].labels) ++classSize[l];
    bool splittable = true;
    for (const auto& [label, count] : classSize) splittable &= count >= 4;
    double splitPaper = NAN, splitFitted = NAN;
    if (splittable) {
      splitPaper = splitFitted = 0;
      for (int s = 1; s <= splits; ++s) {
        analysis::WeightFitOptions o;
        o.seed = std::uint64_t(s);
        const analysis::WeightFitResult r =
            analysis::fitWeights(data[k].per_attribute, data[k].labels, o);
        splitPaper += r.test_map_initial / splits;
        splitFitted += r.test_map / splits;
      }
    }
    table << "| `" << names[k] << "`";
    const std::pair<std::string, landscape::AttributeWeights> protocols[] = {
        {"paper", paper},
        {"uniform", uniform},
        {"other_families", lofo.weights},
        {"all_families", all.weights}};
    for (const auto& [protocol, w] : protocols) {
      const auto [map, ratio] = separationUnder(data[k], w);
      csv << names[k] << "," << protocol << "," << fixed(map, 6) << "," << fixed(ratio, 6) << "\n";
      table << " | " << fixed(map, 2) << " / " << fixed(ratio, 2);
      if (protocol == "paper") sumPaper += map, sumPaperRatio += ratio;
      if (protocol == "other_families") sumHeldOut += map, sumHeldOutRatio += ratio;
    }
    csv << names[k] << ",half_split_paper," << fixed(splitPaper, 6) << ",\n"
        << names[k] << ",half_split_fitted," << fixed(splitFitted, 6) << ",\n";
    table << " | " << fixed(splitPaper, 2) << " / " << fixed(splitFitted, 2) << " |\n";
  }
  const double n = double(data.size());
  writeTextAtomically(c.out / "weights.csv", csv.str());
  writeResult(
      c, "Attribute weights found by experiment (issue 14)",
      "Are the paper's weights (" + weightList(paper) +
          ") a good default? Coordinate search (analysis/weight_fitting.h) maximising "
          "leave-one-out mAP. Protocols: *fitted on the other families* is the joint fit on "
          "every dataset but the row's, tested on the row's (a default meets collections it "
          "was not fitted on); *fitted on all four* is the candidate default, in-sample; "
          "*half-split fit* fits on a stratified half of the row's dataset and tests on the "
          "other half, averaged over " +
          std::to_string(splits) +
          " splits (n/a where a class has fewer than 4 items). Ratio = external / internal mean "
          "distance.\n\n" +
          table.str() + "\nMean over the datasets: paper's weights mAP " + fixed(sumPaper / n, 3) +
          ", ratio " + fixed(sumPaperRatio / n, 3) + "; fitted on the other families mAP " +
          fixed(sumHeldOut / n, 3) + ", ratio " + fixed(sumHeldOutRatio / n, 3) +
          ".\n\nWeights fitted on all four (`weights_all_families.json`, for `--weights-file`): " +
          weightList(all.weights) + " (mean mAP " + fixed(all.mean_map_initial, 3) + " -> " +
          fixed(all.mean_map, 3) + ").\n\nHeld-out fits:\n" + heldOutWeights.str() +
          "\nThe paper: weights found \"through experiments\", dilatation and orientation "
          "weighted most.\n\nWhere we differ: 9-12 items per dataset, so a fit has few "
          "rankings to learn from and a split half holds 1-3 items per class.\n");
}

// --- margin ------------------------------------------------------------------------------

/// The issue-14 margin experiment: the external / internal ratio of the signature against
/// the D2 baseline's on the same items, with the histograms compared at 16, 8 and 4 bins
/// (landscape::mergeBins, the analysis commands' --merge-bins).
void marginExperiment(const Context& c) {
  const std::vector<std::string> names =
      c.reduced ? std::vector<std::string>{"body", "seating"}
                : std::vector<std::string>{"pour_containers", "wind_vehicles", "body", "seating"};
  const std::vector<int> merges{1, 2, 4};
  std::ostringstream csv, table;
  csv << "dataset,descriptor,merge_bins,map,ratio\n";
  table << "| dataset | D2: mAP / ratio | signature, 16 bins (default) | 8 bins | 4 bins |\n"
           "|---|---|---|---|---|\n";
  for (const std::string& name : names) {
    const scenes::DatasetFolder ds = runSpec(librarySpec(name), c.out / name, c.common);
    const analysis::DistanceMatrix d2 =
        descriptorDistances(ds, "d2", c.out / name / "analysis", c.common);
    const double d2Map = analysis::evaluateRetrieval(d2, ds.labels).map;
    const double d2Ratio = analysis::classDistanceRatios(d2, ds.labels).overall.ratio;
    csv << name << ",d2,," << fixed(d2Map, 6) << "," << fixed(d2Ratio, 6) << "\n";
    table << "| `" << name << "` | " << fixed(d2Map, 2) << " / " << fixed(d2Ratio, 2);
    const auto sigs = scenes::readDatasetSignatures(ds);
    for (int m : merges) {
      std::vector<landscape::Signature> merged;
      for (const auto& s : sigs) merged.push_back(landscape::mergeBins(s, m));
      const auto [map, ratio] = separation(merged, ds.labels);
      csv << name << ",signature," << m << "," << fixed(map, 6) << "," << fixed(ratio, 6) << "\n";
      table << " | " << fixed(map, 2) << " / " << fixed(ratio, 2);
    }
    table << " |\n";
  }
  writeTextAtomically(c.out / "margin.csv", csv.str());
  writeResult(c, "Margin: the signature's class ratio against D2's (issue 14)",
              "Leave-one-out mAP and external / internal mean distance ratio on the "
              "demonstration datasets, for the D2 shape distribution and for the signature "
              "with its 16-bin histograms compared as they are and with 2 or 4 adjacent bins "
              "summed (`--merge-bins`; the same as encoding 8 or 4 bins).\n\n" +
                  table.str() +
                  "\nThe paper: a ratio of 11.2 for its signature on 157 scanned objects, "
                  "against 8.1 for ICON.\n\nWhere we differ: 9-12 procedural items per "
                  "dataset.\n");
}

}  // namespace il::apps::experiment
