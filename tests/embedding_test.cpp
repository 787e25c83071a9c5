#include "il/analysis/embedding.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>

#include "il/core/error.h"
#include "il/core/random.h"
#include "landscape_test_util.h"

namespace il::analysis {
using namespace il::landscape;  // the signatures and sensors analysed here
namespace {

DistanceMatrix euclidean(const Eigen::MatrixXd& x) {
  DistanceMatrix d(x.rows());
  for (Eigen::Index i = 0; i < x.rows(); ++i)
    for (Eigen::Index j = 0; j < x.rows(); ++j) d(i, j) = (x.row(i) - x.row(j)).norm();
  return d;
}

/// Residual of the best rigid motion (rotation or reflection plus translation) taking y to x:
/// orthogonal Procrustes by SVD of the centred cross-covariance.
double procrustesResidual(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
  const Eigen::MatrixXd xc = x.rowwise() - x.colwise().mean();
  const Eigen::MatrixXd yc = y.rowwise() - y.colwise().mean();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(yc.transpose() * xc,
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::MatrixXd r = svd.matrixU() * svd.matrixV().transpose();
  return (yc * r - xc).norm();
}

TEST(ClassicalMds, RecoversPlanarPointsUpToRigidMotion) {
  Rng rng(7);
  Eigen::MatrixXd x(25, 2);
  for (Eigen::Index i = 0; i < x.rows(); ++i) x.row(i) << rng.uniform(-3, 5), rng.uniform(-1, 2);
  const Embedding e = classicalMds(euclidean(x), 2);
  ASSERT_EQ(e.coordinates.rows(), 25);
  ASSERT_EQ(e.coordinates.cols(), 2);
  EXPECT_LT(procrustesResidual(x, e.coordinates), 1e-9);
  // Independent truth for the eigenvalues: for centred points, B = Xc Xcᵀ, whose non-zero
  // eigenvalues are those of the 2x2 scatter matrix Xcᵀ Xc.
  const Eigen::MatrixXd xc = x.rowwise() - x.colwise().mean();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> scatter(xc.transpose() * xc);
  ASSERT_EQ(e.eigenvalues.size(), 25u);
  EXPECT_NEAR(e.eigenvalues[0], scatter.eigenvalues()(1), 1e-9);
  EXPECT_NEAR(e.eigenvalues[1], scatter.eigenvalues()(0), 1e-9);
  for (std::size_t k = 2; k < e.eigenvalues.size(); ++k) EXPECT_NEAR(e.eigenvalues[k], 0.0, 1e-9);
  EXPECT_NEAR(e.explained, 1.0, 1e-9);
  // The embedding's own distances are the input's.
  const DistanceMatrix back = euclidean(e.coordinates);
  EXPECT_NEAR(back(3, 17), euclidean(x)(3, 17), 1e-9);
}

TEST(ClassicalMds, ThreeDimensionalPointsProjectOntoTheirMainPlane) {
  // Points on a flat slab: the third axis is small, so 2-D MDS keeps most of the mass and
  // the third eigenvalue equals the slab's own variance.
  Rng rng(3);
  Eigen::MatrixXd x(30, 3);
  for (Eigen::Index i = 0; i < x.rows(); ++i)
    x.row(i) << rng.uniform(-4, 4), rng.uniform(-2, 2), rng.uniform(-0.1, 0.1);
  const Embedding e = classicalMds(euclidean(x), 3);
  EXPECT_LT(procrustesResidual(x, e.coordinates), 1e-8);
  const Embedding e2 = classicalMds(euclidean(x), 2);
  EXPECT_GT(e2.explained, 0.99);
  EXPECT_LT(e2.explained, 1.0);
}

TEST(ClassicalMds, RejectsBadInput) {
  EXPECT_THROW(classicalMds(DistanceMatrix(1)), DataError);
  DistanceMatrix d(3);
  d(0, 1) = 1.0;  // asymmetric
  EXPECT_THROW(classicalMds(d), DataError);
  EXPECT_THROW(classicalMds(DistanceMatrix(3), 0), ConfigError);
}

TEST(ClassDistanceRatios, MatchesHandComputedValues) {
  // a = {0, 1}, b = {2, 3}, item 4 unlabelled (ignored).
  const DistanceMatrix d = il::testing::symmetricDistances(5, {{0, 1, 1},
                                                               {2, 3, 2},
                                                               {0, 2, 4},
                                                               {0, 3, 6},
                                                               {1, 2, 8},
                                                               {1, 3, 10},
                                                               {0, 4, 100},
                                                               {1, 4, 100},
                                                               {2, 4, 100},
                                                               {3, 4, 100}});
  const std::vector<std::string> labels{"a", "a", "b", "b", ""};
  const DistanceRatios r = classDistanceRatios(d, labels);
  ASSERT_EQ(r.classes.size(), 2u);
  // a: internal 1, external (4 + 6 + 8 + 10)/4 = 7, ratio 7; b: internal 2, ratio 3.5.
  EXPECT_DOUBLE_EQ(r.classes[0].internal_mean, 1.0);
  EXPECT_DOUBLE_EQ(r.classes[0].external_mean, 7.0);
  EXPECT_DOUBLE_EQ(r.classes[0].ratio, 7.0);
  EXPECT_DOUBLE_EQ(r.classes[1].ratio, 3.5);
  EXPECT_EQ(r.classes[1].items, 2u);
  // Overall: internal (1 + 2)/2 = 1.5, external 7 -> 14/3.
  EXPECT_DOUBLE_EQ(r.overall.internal_mean, 1.5);
  EXPECT_DOUBLE_EQ(r.overall.ratio, 7.0 / 1.5);
  // A class of one item has no internal distance.
  const DistanceRatios single =
      classDistanceRatios(d, std::vector<std::string>{"a", "a", "b", "c", ""});
  EXPECT_TRUE(std::isnan(single.classes[1].ratio));
  EXPECT_THROW(classDistanceRatios(d, std::vector<std::string>{"a", "a"}), DataError);
}

}  // namespace
}  // namespace il::analysis
