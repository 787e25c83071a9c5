// The analysis commands' shared layer (apps/dataset_analysis.h).
#include "il/apps/dataset_analysis.h"

#include <optional>

#include "il/analysis/retrieval.h"
#include "il/analysis/weight_fitting.h"
#include "il/core/atomic_file.h"
#include "il/core/error.h"
#include "il/core/hash.h"
#include "il/core/mesh_io.h"
#include "il/landscape/signature_io.h"

namespace il::apps::dataset_analysis {

namespace fs = std::filesystem;
using analysis::DistanceMatrix;
using scenes::DatasetFolder;

namespace {

/// A geometry descriptor of each item's object.ply, cached in OUT/<kind>_cache/<item>.<kind>.json;
/// an entry is reused only when the mesh bytes (hash) and the options match (`reuse`).
template <typename Descriptor, typename Compute, typename Load, typename Save>
std::vector<Descriptor> cachedDescriptors(const DatasetFolder& ds, const fs::path& out,
                                          const std::string& kind, Compute compute, Load load,
                                          Save save, const ProgressFn& progress) {
  std::vector<Descriptor> all;
  for (std::size_t i = 0; i < ds.items.size(); ++i) {
    if (ds.meshes[i].empty()) {
      throw IoError((ds.dir / "index.jsonl").string() + ": item \"" + ds.items[i] +
                    "\" has no /mesh (needed by --descriptor " + kind + ")");
    }
    const std::string hash = Hasher().updateFile(ds.meshes[i]).hex();
    const fs::path cache = out / (kind + "_cache") / (ds.items[i] + "." + kind + ".json");
    if (fs::exists(cache)) {
      try {
        std::string stored;
        if (auto d = load(readFile(cache), cache.string(), stored); d && stored == hash) {
          all.push_back(std::move(*d));
          continue;
        }
      } catch (const IoError&) {
        // A damaged cache entry is recomputed, not an error: it is ours, not the user's.
      }
    }
    all.push_back(compute(loadMesh(ds.meshes[i])));
    writeTextAtomically(cache, save(all.back(), hash));
    report(progress, kind + " descriptors", double(i + 1) / double(ds.items.size()));
  }
  return all;
}

}  // namespace

analysis::D2Options d2Options(const CommonOptions& common) {
  analysis::D2Options o;
  if (common.seed) o.seed = *common.seed;
  return o;
}

analysis::LfdOptions lfdOptions(const CommonOptions& common) {
  analysis::LfdOptions o;
  if (common.seed) o.seed = *common.seed;
  return o;
}

std::vector<analysis::ShapeDistribution> readD2(const DatasetFolder& ds, const fs::path& out,
                                                const analysis::D2Options& o,
                                                const ProgressFn& progress) {
  return cachedDescriptors<analysis::ShapeDistribution>(
      ds, out, "d2", [&](const TriangleMesh& m) { return analysis::computeD2(m, o); },
      [&](const std::string& text, const std::string& source, std::string& hash) {
        auto c = analysis::shapeDistributionFromJson(text, source, &hash);
        const bool same = c.options.pairs == o.pairs && c.options.bins == o.bins &&
                          c.options.normalization == o.normalization &&
                          c.options.range == o.range && c.options.seed == o.seed;
        return same ? std::optional(std::move(c)) : std::nullopt;
      },
      analysis::shapeDistributionToJson, progress);
}

std::vector<analysis::LightFieldDescriptor> readLfd(const DatasetFolder& ds, const fs::path& out,
                                                    const analysis::LfdOptions& o,
                                                    const ProgressFn& progress) {
  return cachedDescriptors<analysis::LightFieldDescriptor>(
      ds, out, "lfd", [&](const TriangleMesh& m) { return analysis::computeLfd(m, o); },
      [&](const std::string& text, const std::string& source, std::string& hash) {
        auto c = analysis::lightFieldFromJson(text, source, &hash);
        const bool same = c.options.image_size == o.image_size &&
                          c.options.light_fields == o.light_fields && c.options.seed == o.seed;
        return same ? std::optional(std::move(c)) : std::nullopt;
      },
      analysis::lightFieldToJson, progress);
}

int mergeBinsOf(const DatasetFolder& ds, const AnalysisArgs& a) {
  return a.merge_bins > 0 ? a.merge_bins : ds.merge_bins;
}

std::vector<landscape::Signature> analysedSignatures(const DatasetFolder& ds, const AnalysisArgs& a,
                                                     const ProgressFn& progress) {
  std::vector<landscape::Signature> sigs = scenes::readDatasetSignatures(ds, progress);
  const int merge = mergeBinsOf(ds, a);
  if (merge != 1) {
    for (landscape::Signature& s : sigs) s = landscape::mergeBins(s, merge);
  }
  return sigs;
}

fs::path outputDir(const AnalysisArgs& a) {
  return a.output.empty() ? fs::path(a.dataset) / "analysis" : fs::path(a.output);
}

landscape::AttributeWeights resolveWeights(const AnalysisArgs& a) {
  landscape::AttributeWeights w;
  if (!a.weights_file.empty()) w = analysis::readWeightsFile(a.weights_file);
  if (!a.weights.empty()) w = analysis::parseWeightSpec(a.weights, "--weights", w);
  return w;
}

Descriptor descriptorOf(const AnalysisArgs& a) {
  if (a.descriptor == "signature") return Descriptor::Signature;
  if (a.descriptor != "d2" && a.descriptor != "lfd") {
    throw ConfigError("--descriptor must be signature, d2 or lfd, got '" + a.descriptor + "'");
  }
  if (!a.weights.empty() || !a.weights_file.empty()) {
    throw ConfigError("--weights and --weights-file apply to signatures, not to --descriptor " +
                      a.descriptor);
  }
  return a.descriptor == "d2" ? Descriptor::D2 : Descriptor::Lfd;
}

std::string mergeNote(const DatasetFolder& ds, const AnalysisArgs& a) {
  const int merge = mergeBinsOf(ds, a);
  if (merge == 1 || descriptorOf(a) != Descriptor::Signature) return "";
  return "every " + std::to_string(merge) + " adjacent bins merged";
}

DistanceMatrix datasetDistances(const DatasetFolder& ds, const AnalysisArgs& a,
                                const CommonOptions& common) {
  const ProgressFn progress = makeProgressPrinter(common.quiet);
  switch (descriptorOf(a)) {
    case Descriptor::D2: {
      const auto d2 = readD2(ds, outputDir(a), d2Options(common), progress);
      return analysis::pairwiseDistances(
          d2.size(),
          [&](std::size_t i, std::size_t j) { return analysis::d2Distance(d2[i], d2[j]); },
          progress);
    }
    case Descriptor::Lfd: {
      const auto lfd = readLfd(ds, outputDir(a), lfdOptions(common), progress);
      return analysis::pairwiseDistances(
          lfd.size(),
          [&](std::size_t i, std::size_t j) { return analysis::lfdDistance(lfd[i], lfd[j]); },
          progress);
    }
    case Descriptor::Signature:
      break;
  }
  const auto sigs = analysedSignatures(ds, a, progress);
  return analysis::signatureDistanceMatrix(sigs, resolveWeights(a), -1, ds.items, progress);
}

}  // namespace il::apps::dataset_analysis
