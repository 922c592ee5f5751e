// Tests of the paper's SO(3) model (cpp/include/vpflip/model/paper_so3.hpp, eq. 7 as printed).
// Shared fixtures in support/model_fixtures.hpp.
#include "model_fixtures.hpp"

#include <gtest/gtest.h>
#include <vpflip/model/euler.hpp>
#include <vpflip/model/paper_so3.hpp>
#include <vpflip/so3.hpp>

#include <algorithm>
#include <random>

using namespace vpflip;
using namespace vpflip::test_support;

namespace {

// ---------------------------------------------------------------------------------------
// Eq. 7 as printed
// ---------------------------------------------------------------------------------------

// PaperSO3Model: Rdot = R hat(xi2dot) with the hat printed after eq. 2, thrust along R's third
// column (not R_ZYX(xi2)'s), and otherwise the rows of eq. 6.
TEST(ModelPaperSO3, RdotIsRHatOfEulerRatesAndThrustFollowsR) {
  const auto p = asymmetric();
  const PaperSO3Model pm(p);
  const EulerModel em(p);
  std::mt19937 rng(9);
  for (int k = 0; k < 20; ++k) {
    const auto [q, qd] = random_point(rng);
    SO3ModelState s;
    s.x = make_state(Vec3(1, 2, 3), q, Vec3(0.5, -0.5, 0.1), qd);
    s.R = so3::exp(Vec3(0.9, -2.0, 0.4) * (k + 1) / 20.0);
    const Wrench u(5.0, 0.01, -0.01, 0.002);
    State xd;
    Mat3 Rdot;
    pm.rhs(s, u, xd, Rdot);
    Mat3 hat_printed;  // section 2, after eq. 2, with Omega = (phidot, thetadot, psidot)
    hat_printed << 0, -qd(2), qd(1), qd(2), 0, -qd(0), -qd(1), qd(0), 0;
    EXPECT_LT((Rdot - s.R * hat_printed).norm(), 1e-15);
    const Vec3 acc = (s.R.col(2) * u(0) - p.mass * p.gravity * Vec3::UnitZ() - p.drag.cwiseProduct(s.x.segment<3>(kDX))) / p.mass;
    EXPECT_LT((xd.segment<3>(kDX) - acc).norm(), 1e-14);
    const State xe = em.rhs(s.x, u);
    EXPECT_EQ(xd.segment<3>(kX), xe.segment<3>(kX));
    EXPECT_EQ(xd.segment<3>(kPhi), xe.segment<3>(kPhi));
    EXPECT_LT((xd.segment<3>(kDPhi) - xe.segment<3>(kDPhi)).norm(), 1e-15 * std::max(1.0, xe.segment<3>(kDPhi).norm()));
  }
}

}  // namespace
