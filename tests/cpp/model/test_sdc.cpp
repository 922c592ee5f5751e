// Tests of the SDC pairs of eqs. 22-23 (cpp/include/vpflip/model/sdc.hpp) against the rows of
// eq. 6. Shared fixtures in support/model_fixtures.hpp.
#include "model_fixtures.hpp"

#include <gtest/gtest.h>
#include <vpflip/model/euler.hpp>
#include <vpflip/model/sdc.hpp>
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
// SDC pairs, eqs. 22-23
// ---------------------------------------------------------------------------------------

// A_o x_o + B_o u_o is exactly the rotational part of eq. 6's rhs (the factorisation is exact).
TEST(ModelSdc, AttitudeSdcReproducesRotationalPartOfEq6) {
  std::mt19937 rng(10);
  for (const auto& p : {paper(), asymmetric()}) {
    const EulerModel em(p);
    for (int k = 0; k < 30; ++k) {
      const auto [q, qd] = random_point(rng);
      const Vec3 tau(0.01, -0.02, 0.004);
      const SDCPair sdc = attitude_sdc(p, q, qd);
      Vec6 xo;
      xo << q, qd;
      const Vec6 lhs = sdc.A * xo + sdc.B * tau;
      const State xd = em.rhs(make_state(Vec3::Zero(), q, Vec3::Zero(), qd), Wrench(1.0, tau(0), tau(1), tau(2)));
      Vec6 rhs;
      rhs << xd.segment<3>(kPhi), xd.segment<3>(kDPhi);
      EXPECT_LT((lhs - rhs).norm(), 1e-11 * std::max(1.0, rhs.norm()));
      EXPECT_EQ(Mat3(sdc.A.topLeftCorner(3, 3)), Mat3::Zero());
      EXPECT_EQ(Mat3(sdc.A.topRightCorner(3, 3)), Mat3::Identity());
      EXPECT_EQ(Mat3(sdc.A.bottomLeftCorner(3, 3)), Mat3::Zero());
      EXPECT_LT((sdc.B.bottomRows<3>() * euler_inertia_matrix(p.inertia, q) - Mat3::Identity()).norm(), 1e-10);
    }
  }
}

// A_t, B_t of eq. 22 under each reading: the default (-D/m, B = [0; I]) makes
// A_t x_t + B_t u_t the translational part of eq. 6 with u_t = T R3/m - g e3; the printed
// readings give -m D and m I.
TEST(ModelSdc, TranslationSdcReadingsGiveDocumentedBlocks) {
  auto p = paper();
  p.drag = Vec3(0.25, 0.1, 0.4);
  const SDCPair d = translation_sdc(p);
  Mat6 A = Mat6::Zero();
  A.topRightCorner<3, 3>().setIdentity();
  A.bottomRightCorner<3, 3>() = (-p.drag / p.mass).asDiagonal();
  Mat63 B = Mat63::Zero();
  B.bottomRows<3>().setIdentity();
  EXPECT_LT((d.A - A).norm(), 1e-15);
  EXPECT_EQ(d.B, B);
  const EulerModel em(p);
  const Vec3 q(0.2, -0.3, 0.5), v(0.4, -0.1, 0.3);
  const double T = 5.0;
  const State xd = em.rhs(make_state(Vec3(1, 2, 3), q, v, Vec3::Zero()), Wrench(T, 0, 0, 0));
  Vec6 xt;
  xt << 1, 2, 3, v;
  const Vec3 ut = T * so3::from_euler_zyx(q).col(2) / p.mass - p.gravity * Vec3::UnitZ();
  Vec6 expect;
  expect << xd.segment<3>(kX), xd.segment<3>(kDX);
  EXPECT_LT((d.A * xt + d.B * ut - expect).norm(), 1e-14);

  const SDCPair printed =
      translation_sdc(p, TranslationDragReading::kPaperMinusMD, TranslationInputReading::kPaperMass);
  A.bottomRightCorner<3, 3>() = (-p.mass * p.drag).asDiagonal();
  B.bottomRows<3>() = p.mass * Mat3::Identity();
  EXPECT_LT((printed.A - A).norm(), 1e-15);
  EXPECT_LT((printed.B - B).norm(), 1e-15);
}

}  // namespace

// Float against double: eq. 23's pair in float at the float state, relative to the size of
// each block (J^-1 C and J^-1 have condition-number growth below ~20 for |theta| <= 1.2).
TEST(SdcFloat, FloatAttitudeSdcAgreesWithDoubleAndRefusesTheSingularity) {
  const auto p = QuadrotorParams::paper();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0;
  for (int k = 0; k < 500; ++k) {
    const Vec3T<float> e = Vec3(M_PI * u(rng), 1.2 * u(rng), M_PI * u(rng)).cast<float>();
    const Vec3T<float> r = Vec3(5 * u(rng), 5 * u(rng), 5 * u(rng)).cast<float>();
    SDCPairT<float> f;
    ASSERT_TRUE(try_attitude_sdc(p, e, r, f));
    const SDCPair d = attitude_sdc(p, e.cast<double>(), r.cast<double>());
    worst = std::max(worst, (f.A.cast<double>() - d.A).norm() / d.A.norm());
    worst = std::max(worst, (f.B.cast<double>() - d.B).norm() / d.B.norm());
  }
  std::printf("[ float-vs-double eq. 23 SDC, eps_f ] %.1f\n", worst / std::numeric_limits<float>::epsilon());
  EXPECT_LT(worst, 256 * std::numeric_limits<float>::epsilon());
  SDCPairT<float> f;
  EXPECT_FALSE(try_attitude_sdc(p, Vec3T<float>(0, float(M_PI / 2), 0), Vec3T<float>(Vec3T<float>::Zero()), f));
  EXPECT_TRUE(f.A.array().isNaN().all());
}
