#include "il/analysis/shape_distribution.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <nlohmann/json.hpp>

#include "il/core/error.h"
#include "il/core/json.h"
#include "il/core/random.h"
#include "il/core/surface_sampling.h"

namespace il::analysis {
namespace {

constexpr std::uint64_t kChunk = 1u << 14;  // pairs per RNG stream: fixes the result

}  // namespace

std::string_view d2NormalizationName(D2Normalization n) {
  switch (n) {
    case D2Normalization::None:
      return "none";
    case D2Normalization::Mean:
      return "mean";
    case D2Normalization::Max:
      return "max";
  }
  return "mean";
}

D2Normalization d2NormalizationFromName(std::string_view name) {
  if (name == "none") return D2Normalization::None;
  if (name == "mean") return D2Normalization::Mean;
  if (name == "max") return D2Normalization::Max;
  throw ConfigError("unknown D2 normalization '" + std::string(name) +
                    "' (valid: none, mean, max)");
}

void D2Options::validate(const std::string& path) const {
  // The distances are kept for the second (binning) pass: 8 bytes a pair.
  if (pairs < 1000 || pairs > (1u << 24)) {
    throw ConfigError(path + "/pairs must be in [1000, 16777216], got " + std::to_string(pairs));
  }
  if (bins < 2 || bins > 4096) {
    throw ConfigError(path + "/bins must be in [2, 4096], got " + std::to_string(bins));
  }
  if (!std::isfinite(range) || range <= 0.0 ||
      (normalization == D2Normalization::Max && range < 1.0)) {
    throw ConfigError(path + "/range must be finite and > 0 (>= 1 for max), got " +
                      std::to_string(range));
  }
}

ShapeDistribution computeD2(const TriangleMesh& mesh, const D2Options& options) {
  options.validate();
  const AreaSampler sampler(mesh);
  const std::uint64_t chunks = (options.pairs + kChunk - 1) / kChunk;
  std::vector<double> dist(options.pairs);
  std::vector<double> chunkSum(chunks, 0.0), chunkMax(chunks, 0.0);
  tbb::parallel_for(tbb::blocked_range<std::uint64_t>(0, chunks, 1),
                    [&](const tbb::blocked_range<std::uint64_t>& r) {
                      for (std::uint64_t c = r.begin(); c != r.end(); ++c) {
                        Rng rng(Rng::mix(options.seed, c));
                        const std::uint64_t end = std::min(options.pairs, (c + 1) * kChunk);
                        double sum = 0.0, top = 0.0;
                        for (std::uint64_t p = c * kChunk; p < end; ++p) {
                          const Vec3f a = sampler.sample(rng).position(mesh);
                          const Vec3f b = sampler.sample(rng).position(mesh);
                          const double d = (a - b).cast<double>().norm();
                          dist[p] = d;
                          sum += d;
                          top = std::max(top, d);
                        }
                        chunkSum[c] = sum;
                        chunkMax[c] = top;
                      }
                    });
  double sum = 0.0, top = 0.0;
  for (std::uint64_t c = 0; c < chunks; ++c) {  // fixed order: thread-count independent
    sum += chunkSum[c];
    top = std::max(top, chunkMax[c]);
  }
  ShapeDistribution out;
  out.options = options;
  out.mean_distance = sum / static_cast<double>(options.pairs);
  switch (options.normalization) {
    case D2Normalization::None:
      out.scale = 1.0;
      break;
    case D2Normalization::Mean:
      out.scale = out.mean_distance;
      break;
    case D2Normalization::Max:
      out.scale = top;
      break;
  }
  if (!(out.scale > 0.0)) throw DataError("D2: all sampled point pairs coincide");
  std::vector<std::uint64_t> counts(options.bins, 0);
  std::uint64_t over = 0;
  const double perBin = options.bins / options.range;
  for (double d : dist) {
    const double x = d / out.scale * perBin;
    std::size_t b = static_cast<std::size_t>(x);
    if (b >= static_cast<std::size_t>(options.bins)) {
      // x == bins exactly is the max-normalised largest pair: in range, not overflow.
      if (x > options.bins) ++over;
      b = options.bins - 1;
    }
    ++counts[b];
  }
  out.histogram.resize(options.bins);
  for (int b = 0; b < options.bins; ++b) {
    out.histogram[b] = static_cast<double>(counts[b]) / static_cast<double>(options.pairs);
  }
  out.overflow = static_cast<double>(over) / static_cast<double>(options.pairs);
  return out;
}

double d2Distance(const ShapeDistribution& a, const ShapeDistribution& b) {
  if (a.histogram.size() != b.histogram.size() || a.options.range != b.options.range ||
      a.options.normalization != b.options.normalization) {
    throw IncompatibleError(
        "D2 descriptors are not comparable: bins, range or normalization "
        "differ");
  }
  double sum = 0.0;
  for (std::size_t k = 0; k < a.histogram.size(); ++k) {
    sum += std::abs(a.histogram[k] - b.histogram[k]);
  }
  return 0.5 * sum;
}

std::string shapeDistributionToJson(const ShapeDistribution& d2, const std::string& sourceHash) {
  nlohmann::ordered_json j;
  j["format"] = "il-d2";
  j["version"] = 1;
  j["source_hash"] = sourceHash;
  j["pairs"] = d2.options.pairs;
  j["bins"] = d2.options.bins;
  j["normalization"] = std::string(d2NormalizationName(d2.options.normalization));
  j["range"] = d2.options.range;
  j["seed"] = d2.options.seed;
  j["scale"] = d2.scale;
  j["mean_distance"] = d2.mean_distance;
  j["overflow"] = d2.overflow;
  j["histogram"] = d2.histogram;
  return j.dump(1) + "\n";
}

ShapeDistribution shapeDistributionFromJson(const std::string& text, const std::string& source,
                                            std::string* sourceHash) {
  const nlohmann::json j = parseJson(text, source);
  auto need = [&](const char* key) -> const nlohmann::json& { return requiredKey(j, key, source); };
  try {
    requireFormat(j, "il-d2", 1, source);
    ShapeDistribution d;
    if (sourceHash) *sourceHash = need("source_hash").get<std::string>();
    d.options.pairs = need("pairs").get<std::uint64_t>();
    d.options.bins = need("bins").get<int>();
    d.options.normalization = d2NormalizationFromName(need("normalization").get<std::string>());
    d.options.range = need("range").get<double>();
    d.options.seed = need("seed").get<std::uint64_t>();
    d.scale = need("scale").get<double>();
    d.mean_distance = need("mean_distance").get<double>();
    d.overflow = need("overflow").get<double>();
    d.histogram = need("histogram").get<std::vector<double>>();
    if (static_cast<int>(d.histogram.size()) != d.options.bins) {
      throw IoError(source + ": /histogram must have /bins values");
    }
    return d;
  } catch (const nlohmann::json::exception& e) {
    throw IoError(source + ": ill-typed value (" + e.what() + ")");
  } catch (const ConfigError& e) {
    throw IoError(source + ": /normalization: " + e.what());
  }
}

}  // namespace il::analysis
