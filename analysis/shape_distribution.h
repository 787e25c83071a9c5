#pragma once
/// @file
/// @brief The D2 shape distribution (Osada, Funkhouser, Chazelle, Dobkin: "Shape
/// Distributions", ACM TOG 2002): a purely geometric baseline descriptor.
///
/// D2 is the distribution of the Euclidean distance between two random points on the
/// surface (area-weighted). We draw point pairs, divide each distance by a scale of the
/// shape and histogram the ratios. Osada et al. normalise by the mean distance (robust to
/// outliers; their choice for retrieval), which is our default; normalising by the largest
/// sampled distance is offered as `max`, and `none` keeps metres (for checks against
/// analytic distributions). Two D2 descriptors are compared by the L1 distance of their
/// piecewise-constant densities, halved to lie in [0, 1] (Osada et al. found the PDF L1
/// norm among the best of the metrics they tried).

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "il/core/mesh.h"

namespace il::analysis {

/// Scale each distance is divided by.
enum class D2Normalization {
  None,  ///< metres
  Mean,  ///< the mean sampled distance (Osada et al.)
  Max,   ///< the largest sampled distance
};
std::string_view d2NormalizationName(D2Normalization n);
/// @throw ConfigError for an unknown name (lists the valid ones).
D2Normalization d2NormalizationFromName(std::string_view name);

/// Options of computeD2.
struct D2Options {
  std::uint64_t pairs = 1u << 18;  ///< point pairs (Osada et al. used 1024² with 1024 bins)
  int bins = 64;
  D2Normalization normalization = D2Normalization::Mean;
  /// Upper end of the histogram in normalised units (metres for None); the lower end is 0.
  /// Ratios beyond it go to the last bin, which the histogram records as `overflow`. For
  /// Mean, 3 covers all but the most elongated shapes; for Max it must be >= 1.
  double range = 3.0;
  std::uint64_t seed = 1;
  /// @throw ConfigError naming `path` and the value.
  void validate(const std::string& path = "d2") const;
};

/// A D2 descriptor.
struct ShapeDistribution {
  D2Options options;
  double scale = 1.0;          ///< the normaliser in metres (1 for None)
  double mean_distance = 0.0;  ///< metres
  double overflow = 0.0;       ///< share of pairs beyond `range` (counted in the last bin)
  /// `bins` probabilities summing to 1; bin b covers [b, b+1) * range / bins.
  std::vector<double> histogram;
};

/// @brief D2 of a mesh. Deterministic at any thread count: pairs are drawn in fixed-size
/// chunks, chunk c from Rng(Rng::mix(seed, c)), and merged in chunk order.
/// @throw ConfigError for bad options; DataError for a mesh without area.
ShapeDistribution computeD2(const TriangleMesh& mesh, const D2Options& options = {});

/// @brief ½ Σ_b |p_b - q_b|, in [0, 1].
/// @throw IncompatibleError when bins, range or normalisation differ.
double d2Distance(const ShapeDistribution& a, const ShapeDistribution& b);

/// JSON text of a descriptor (deterministic; doubles round-trip exactly).
std::string shapeDistributionToJson(const ShapeDistribution& d2, const std::string& sourceHash);
/// @brief Parses shapeDistributionToJson output.
/// @param sourceHash receives the stored source hash.
/// @throw IoError naming `source` and the key.
ShapeDistribution shapeDistributionFromJson(const std::string& text, const std::string& source,
                                            std::string* sourceHash = nullptr);

}  // namespace il::analysis
