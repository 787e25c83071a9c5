#pragma once
/// @file
/// @brief Pairwise distance matrices of signatures (one per time-span prefix if wanted).
///
/// Every entry is computed by exactly one task and no reduction crosses tasks, so the matrix
/// is bit-identical at any thread count.

#include <array>
#include <cstddef>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "il/core/progress.h"
#include "il/landscape/signature.h"

namespace il::analysis {

/// @brief A dense symmetric n x n matrix of distances, row-major, zero diagonal.
class DistanceMatrix {
 public:
  DistanceMatrix() = default;
  /// An n x n matrix of zeros.
  explicit DistanceMatrix(std::size_t n) : n_(n), d_(n * n, 0.0) {}

  std::size_t size() const { return n_; }
  double operator()(std::size_t i, std::size_t j) const { return d_[i * n_ + j]; }
  double& operator()(std::size_t i, std::size_t j) { return d_[i * n_ + j]; }
  /// Row-major values (n*n).
  const std::vector<double>& values() const { return d_; }

  /// The matrix restricted to `rows` (in that order), e.g. a training split.
  DistanceMatrix subset(std::span<const std::size_t> rows) const;

  /// @brief Checks the matrix is a usable dissimilarity: finite, >= 0, symmetric, zero diagonal.
  /// @param source what to name in the message.
  /// @throw DataError naming the first offending entry (i, j) and its value.
  void validate(const std::string& source = "distance matrix") const;

 private:
  std::size_t n_ = 0;
  std::vector<double> d_;
};

/// @brief d(i, j) = dist(i, j) for i < j, mirrored; dist is called once per unordered pair,
/// in parallel (it must be thread-safe and must not throw; throw beforehand instead).
/// `progress` hears stage "distances" about 32 times, from the calling thread.
DistanceMatrix pairwiseDistances(std::size_t n,
                                 const std::function<double(std::size_t, std::size_t)>& dist,
                                 const ProgressFn& progress = {});

/// @brief Checks that all signatures can be compared with each other.
/// @param names item names for the message (may be empty: indices are named then).
/// @throw IncompatibleError naming the first item that differs from item 0, and the setting.
void checkAllComparable(std::span<const landscape::Signature> signatures,
                        std::span<const std::string> names = {});

/// @brief The landscape::distance of every pair of signatures.
/// @param span time-span prefix index (0-based), or -1 for the full capture.
/// @throw IncompatibleError (see checkAllComparable); ConfigError for a bad span or weights.
DistanceMatrix signatureDistanceMatrix(std::span<const landscape::Signature> signatures,
                                       const landscape::AttributeWeights& weights = {},
                                       int span = -1, std::span<const std::string> names = {},
                                       const ProgressFn& progress = {});

/// @brief One matrix per attribute a of the plain Bhattacharyya distances D_B(h_a, k_a).
///
/// The signature distance is linear in the weights, so weight fitting computes these once
/// and recombines them (combineAttributeMatrices) instead of re-reading histograms.
/// @throw as signatureDistanceMatrix.
std::array<DistanceMatrix, landscape::kAttributeCount> attributeDistanceMatrices(
    std::span<const landscape::Signature> signatures, int span = -1,
    std::span<const std::string> names = {});

/// @brief Σ_a w_a D_a / |A|, evaluated in the same order as landscape::distance, so that the
/// result is bit-identical to signatureDistanceMatrix with the same weights.
/// @throw ConfigError for invalid weights; DataError when the matrices differ in size.
DistanceMatrix combineAttributeMatrices(
    const std::array<DistanceMatrix, landscape::kAttributeCount>& perAttribute,
    const landscape::AttributeWeights& weights);

/// @brief One distance matrix per time-span prefix k = 0..spans-1 (prediction).
std::vector<DistanceMatrix> spanDistanceMatrices(std::span<const landscape::Signature> signatures,
                                                 const landscape::AttributeWeights& weights = {},
                                                 std::span<const std::string> names = {});

}  // namespace il::analysis
