// Tests of the reference trajectory (reference.hpp): Hermite interpolation orders, validation
// of the samples, evaluation at the ends. Shared fixtures in support/flip_path.hpp.
#include "flip_path.hpp"

#include <vpflip/errors.hpp>
#include <vpflip/reference.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace vpflip {
namespace {

using namespace test_support;

double max_interp_error(const ReferenceTrajectory& ref, const FlipPath& path, int cols_begin,
                        int cols_end) {
  double err = 0.0;
  for (int k = 0; k <= 997; ++k) {
    const double t = path.T * k / 997.0;
    const State e = ref.evaluate(t) - path.state(t);
    err = std::max(err, e.segment(cols_begin, cols_end - cols_begin).cwiseAbs().maxCoeff());
  }
  return err;
}

// ---------------------------------------------------------------------------------------------
// ReferenceTrajectory
// ---------------------------------------------------------------------------------------------

TEST(DreReference, ReproducesTheSamplesAtTheKnots) {
  const FlipPath path;
  const ReferenceTrajectory ref = sample(path, 31);
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const State x = ref.evaluate(ref.times()(k));
    EXPECT_LT((x - ref.states().row(k).transpose()).cwiseAbs().maxCoeff(), 1e-13) << k;
  }
  EXPECT_DOUBLE_EQ(ref.t_initial(), 0.0);
  EXPECT_DOUBLE_EQ(ref.t_final(), 3.0);
}

TEST(DreReference, PositionsUseTheVelocityColumnsAsSlopes) {
  const FlipPath path;
  const ReferenceTrajectory ref = sample(path, 31);
  // d/dt of the position/angle interpolant equals the sampled rates at the knots.
  State x, xd;
  ref.evaluate(ref.times()(7), x, xd);
  EXPECT_LT((xd.head<6>() - ref.states().row(7).tail<6>().transpose()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(DreReference, InterpolationConvergesThirdOrderInVelocitiesFourthInPositions) {
  const FlipPath path;
  const double ep1 = max_interp_error(sample(path, 61), path, 0, 6);
  const double ep2 = max_interp_error(sample(path, 121), path, 0, 6);
  const double ev1 = max_interp_error(sample(path, 61), path, 6, 12);
  const double ev2 = max_interp_error(sample(path, 121), path, 6, 12);
  EXPECT_GT(ep1 / ep2, 12.0) << ep1 << " " << ep2;  // ~16 for O(h^4)
  EXPECT_GT(ev1 / ev2, 6.0) << ev1 << " " << ev2;   // ~8 for O(h^3)
  EXPECT_LT(max_interp_error(sample(path, 301), path, 0, 12), 1e-4);
}

TEST(DreReference, ExactDerivativesGiveFourthOrderEverywhere) {
  const FlipPath path;
  const double e1 = max_interp_error(sample(path, 61, true), path, 0, 12);
  const double e2 = max_interp_error(sample(path, 121, true), path, 0, 12);
  EXPECT_GT(e1 / e2, 12.0) << e1 << " " << e2;
  EXPECT_TRUE(sample(path, 5, true).has_exact_derivatives());
}

TEST(DreReference, RejectsNonIncreasingTimesNamingTheSample) {
  Eigen::VectorXd t(4);
  t << 0.0, 1.0, 1.0, 2.0;
  const Eigen::MatrixXd X = Eigen::MatrixXd::Zero(4, 12);
  const std::string msg = error_message([&] { ReferenceTrajectory r(t, X); });
  EXPECT_NE(msg.find("strictly increasing"), std::string::npos) << msg;
  EXPECT_NE(msg.find("times[2] = 1"), std::string::npos) << msg;
  EXPECT_THROW(ReferenceTrajectory(t, X), InvalidArgument);
}

TEST(DreReference, RejectsNaNTimesAndStatesNamingTheValue) {
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(4, 0.0, 3.0);
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(4, 12);
  X(2, kPhi) = std::nan("");
  std::string msg = error_message([&] { ReferenceTrajectory r(t, X); });
  EXPECT_NE(msg.find("states[2, 3] (phi)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("nan"), std::string::npos) << msg;
  X(2, kPhi) = 0.0;
  t(1) = std::nan("");
  msg = error_message([&] { ReferenceTrajectory r(t, X); });
  EXPECT_NE(msg.find("times[1] must be finite, got nan"), std::string::npos) << msg;
}

TEST(DreReference, RejectsTooFewSamplesAndWrongShapes) {
  EXPECT_THROW(ReferenceTrajectory(Eigen::VectorXd::Zero(1), Eigen::MatrixXd::Zero(1, 12)),
               InvalidArgument);
  EXPECT_THROW(ReferenceTrajectory(Eigen::VectorXd::LinSpaced(3, 0, 1), Eigen::MatrixXd::Zero(3, 11)),
               InvalidArgument);
  EXPECT_THROW(ReferenceTrajectory(Eigen::VectorXd::LinSpaced(3, 0, 1), Eigen::MatrixXd::Zero(4, 12)),
               InvalidArgument);
  EXPECT_THROW(ReferenceTrajectory(Eigen::VectorXd::LinSpaced(3, 0, 1), Eigen::MatrixXd::Zero(3, 12),
                                   Eigen::MatrixXd::Zero(2, 12)),
               InvalidArgument);
}

TEST(DreReference, EvaluationOutsideTheRangeThrowsAndRoundOffIsClamped) {
  const ReferenceTrajectory ref = sample(FlipPath{}, 31);
  const std::string msg = error_message([&] { ref.evaluate(3.5); });
  EXPECT_NE(msg.find("t = 3.5 s is outside the range [0, 3] s"), std::string::npos) << msg;
  EXPECT_THROW(ref.evaluate(-0.01), InvalidArgument);
  EXPECT_THROW(ref.evaluate(std::nan("")), InvalidArgument);
  EXPECT_NO_THROW(ref.evaluate(3.0 + 1e-12));
  EXPECT_EQ(ref.evaluate(3.0 + 1e-12), ref.evaluate(3.0));
}

}  // namespace
}  // namespace vpflip
