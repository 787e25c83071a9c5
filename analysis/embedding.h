#pragma once
/// @file
/// @brief Classical multidimensional scaling (Torgerson MDS) of a distance matrix, and the
/// paper's internal/external distance ratio per class.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "il/analysis/distance_matrix.h"

namespace il::analysis {

/// Result of classicalMds.
struct Embedding {
  /// n x dims coordinates; row i is item i. Only translation, rotation and reflection
  /// are free in MDS; we fix the reflection so that each axis' largest-magnitude
  /// coordinate is positive (deterministic output).
  Eigen::MatrixXd coordinates;
  /// All n eigenvalues of B = -1/2 J D² J, descending. Negative ones mean D is not
  /// Euclidean; their magnitude says how far (the Bhattacharyya-based distance is not).
  std::vector<double> eigenvalues;
  /// Σ of the used positive eigenvalues / Σ |all eigenvalues|: the share of the distance
  /// structure the picture shows (1 for points that truly lie in `dims` dimensions).
  double explained = 0.0;
};

/// @brief Classical MDS: double-centres the squared distances, B = -1/2 J D² J with
/// J = I - 11ᵀ/n, and places item i at x_ik = sqrt(λ_k) v_ik for the `dims` largest
/// eigenpairs (λ_k, v_k) of B (Eigen's SelfAdjointEigenSolver). A non-positive λ_k gives a
/// zero axis: D has no real extent there.
/// @param dims output dimension, >= 1.
/// @throw ConfigError for dims < 1; DataError for an invalid matrix (see
///        DistanceMatrix::validate) or fewer than 2 items.
Embedding classicalMds(const DistanceMatrix& d, int dims = 2);

/// Internal and external mean distances of one class (paper, "Evaluation").
struct ClassDistanceRatio {
  std::string label;
  std::size_t items = 0;
  /// Mean d(i, j) over unordered pairs i != j both in the class (NaN for one item).
  double internal_mean = 0.0;
  /// Mean d(i, j) over i in the class, j in another labelled class (NaN if none).
  double external_mean = 0.0;
  /// external_mean / internal_mean. The paper's "internal/external ratio" of 11.2 (ours)
  /// against 8.1 (ICON) is only consistent with larger = better separation, i.e. how many
  /// times farther other classes are than the class's own members; +inf when the internal
  /// mean is 0 and the external is not, NaN when either mean is undefined.
  double ratio = 0.0;
};

/// Per-class ratios plus the overall figure over all pairs.
struct DistanceRatios {
  std::vector<ClassDistanceRatio> classes;  ///< sorted by label
  ClassDistanceRatio overall;               ///< label "all": every same/different-class pair
};

/// @brief The paper's internal/external distance comparison per class. Items with an empty
/// label take no part.
/// @throw DataError when labels.size() != d.size().
DistanceRatios classDistanceRatios(const DistanceMatrix& d, std::span<const std::string> labels);

}  // namespace il::analysis
