// Tests of the paper's SO(3) model (cpp/include/vpflip/model/paper_so3.hpp, eq. 7 as printed).
// Shared fixtures in support/model_fixtures.hpp.
#include "model_fixtures.hpp"

#include <vpflip/support/heap_counter.hpp>

#include <gtest/gtest.h>
#include <vpflip/model/euler.hpp>
#include <vpflip/model/paper_so3.hpp>
#include <vpflip/so3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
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

// ---------------------------------------------------------------------------------------
// Float (the embedded image's plant): eq. 7 in float against double at the float inputs,
// relative to each block, away from the Euler singularity; and no heap.
// ---------------------------------------------------------------------------------------

TEST(ModelPaperSO3Float, FloatRhsAgreesWithDoubleAndDoesNotTouchTheHeap) {
  const auto p = QuadrotorParams::paper();
  const PaperSO3ModelT<float> mf(p);
  const PaperSO3Model md(p);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0, worst_R = 0;
  for (int k = 0; k < 300; ++k) {
    SO3ModelStateT<float> sf;
    sf.x = random_state_in<float>(rng);
    sf.R = so3::exp(Vec3(M_PI * u(rng), M_PI * u(rng), M_PI * u(rng)).cast<float>() / std::sqrt(3.0f));
    const WrenchT<float> wf = random_wrench_in<float>(rng);
    StateT<float> df;
    Mat3T<float> Rdf;
    ASSERT_TRUE(mf.try_rhs(sf, wf, df, Rdf));
    const SO3ModelState sd{sf.x.cast<double>(), sf.R.cast<double>()};
    State dd;
    Mat3 Rdd;
    md.rhs(sd, wf.cast<double>(), dd, Rdd);
    worst = std::max(worst, float_block_error(df, dd));
    worst_R = std::max(worst_R, (Rdf.cast<double>() - Rdd).norm() / std::max(1.0, Rdd.norm()));
  }
  const double eps = std::numeric_limits<float>::epsilon();
  std::printf("[ float-vs-double eq. 7, eps_f ] xdot %.1f  Rdot %.1f\n", worst / eps, worst_R / eps);
  EXPECT_LT(worst, 256 * eps);
  EXPECT_LT(worst_R, 8 * eps);

  SO3ModelStateT<float> s;
  s.x(kTheta) = 0.3f;
  StateT<float> d;
  Mat3T<float> Rd;
  bool ok = true;
  vpflip::support::HeapCounter counter;
  for (int i = 0; i < 100; ++i) {
    s.x(kDPhi) = 0.01f * float(i);
    ok = ok && mf.try_rhs(s, WrenchT<float>(4.6f, 0.1f, 0, 0), d, Rd);
  }
  const std::size_t n = counter.allocations();
  EXPECT_EQ(n, 0u);
  EXPECT_TRUE(ok);
  s.R(0, 0) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(mf.try_rhs(s, WrenchT<float>(4.6f, 0, 0, 0), d));
}
