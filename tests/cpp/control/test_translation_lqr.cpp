// Tests of the translation LQR (control/translation_lqr.hpp, eqs. 24 and 26).
#include <gtest/gtest.h>
#include <vpflip/control/translation_lqr.hpp>
#include <vpflip/params.hpp>

#include <Eigen/Eigenvalues>

using namespace vpflip;
using namespace vpflip::control;

TEST(TranslationLqr, GainSolvesEq26AndStabilises) {
  const auto p = QuadrotorParams::paper();
  const TranslationLqr lqr(p, TranslationLqrConfig{});
  const SDCPair& s = lqr.sdc();
  const Mat6 X = lqr.riccati_solution();
  const Mat6 res = s.A.transpose() * X + X * s.A - X * s.B * s.B.transpose() * X + 5.0 * Mat6::Identity();
  EXPECT_LT(res.norm(), 1e-9 * X.norm());
  const Eigen::EigenSolver<Mat6> es(s.A - s.B * lqr.gain());
  EXPECT_LT(es.eigenvalues().real().maxCoeff(), 0.0);
}
