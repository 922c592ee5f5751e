// Tests of the right-hand side of eqs. 48-49 as the sweep integrates it (riccati/dre.hpp):
// the analytic Jacobian and the packing of (K, s).
#include "flip_path.hpp"

#include <vpflip/dre.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/model.hpp>
#include <vpflip/reference.hpp>
#include <vpflip/riccati.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace vpflip {
namespace {

TEST(DreJacobian, AnalyticJacobianMatchesCentralDifferences) {
  // Eqs. 48-49 are quadratic in (K, s): central differences are exact up to round-off.
  const QuadrotorParams params = QuadrotorParams::paper();
  const SDCPair p = attitude_sdc(params, Vec3(0.4, -0.2, 0.3), Vec3(1.5, 0.5, -0.7));
  const TrackingWeights w = TrackingWeights::attitude_paper();
  const Mat3 Rinv = w.R.inverse();
  Mat6 K = Mat6::Random();
  K = (K * K.transpose()).eval() + Mat6::Identity();
  const Vec6 s = Vec6::Random();
  const Vec3 r(0.3, -0.1, 0.2);
  for (bool full36 : {false, true}) {
    const Eigen::MatrixXd J = detail::dre_jacobian(K, s, p.A, p.B, Rinv, full36);
    const Eigen::VectorXd y = detail::dre_pack(K, s, full36);
    Eigen::MatrixXd Jfd(y.size(), y.size());
    for (Eigen::Index c = 0; c < y.size(); ++c) {
      const double h = 1e-4 * std::max(1.0, std::abs(y(c)));
      Eigen::VectorXd yp = y, ym = y;
      yp(c) += h;
      ym(c) -= h;
      Mat6 Kp, Km, Kdp, Kdm;
      Vec6 sp, sm, sdp, sdm;
      detail::dre_unpack(yp, Kp, sp);
      detail::dre_unpack(ym, Km, sm);
      dre_rhs(Kp, sp, p.A, p.B, r, w.Q, Rinv, Kdp, sdp);
      dre_rhs(Km, sm, p.A, p.B, r, w.Q, Rinv, Kdm, sdm);
      Jfd.col(c) = (detail::dre_pack(Kdp, sdp, full36) - detail::dre_pack(Kdm, sdm, full36)) / (2 * h);
    }
    EXPECT_LT((J - Jfd).norm(), 1e-7 * Jfd.norm()) << "full36=" << full36;
  }
}

TEST(DreJacobian, PackingRoundTrips) {
  Mat6 K = Mat6::Random();
  K = (K + K.transpose()).eval();
  const Vec6 s = Vec6::Random();
  for (bool full36 : {false, true}) {
    const Eigen::VectorXd y = detail::dre_pack(K, s, full36);
    EXPECT_EQ(y.size(), full36 ? 42 : 27);
    Mat6 K2;
    Vec6 s2;
    detail::dre_unpack(y, K2, s2);
    EXPECT_EQ(K2, K);
    EXPECT_EQ(s2, s);
  }
}

}  // namespace
}  // namespace vpflip
