// Tests of the rigid body's SDC pair on SO(3) (cpp/include/vpflip/model/so3_sdc.hpp): the pair
// against the error dynamics, the error dynamics against finite differences of the motion, E's
// singular values, and the controllability measure. Points in the manif/Sophus style: identity,
// near identity, random, near pi and at pi / 2 about the error axis.
#include "model_fixtures.hpp"

#include <gtest/gtest.h>
#include <vpflip/model/so3_sdc.hpp>
#include <vpflip/so3.hpp>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace vpflip;
using namespace vpflip::test_support;

namespace {

Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Vec3(n(rng), n(rng), n(rng)).normalized();
}

// Error angles: identity, near identity, random, near pi (1e-6 and 1e-3 short of it), pi.
std::vector<double> error_angles(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, kPi);
  return {0.0, 1e-7, 1e-3, u(rng), u(rng), u(rng), kPi / 2, kPi - 1e-3, kPi - 1e-6, kPi};
}

// A random point whose error R_d^T R has the given angle; rates and desired motion random.
So3ErrorPoint point_at(std::mt19937& rng, double angle) {
  std::uniform_real_distribution<double> r(-4.0, 4.0);
  So3ErrorPoint p;
  p.R_d = so3::exp(2.5 * random_unit(rng));
  p.R = p.R_d * so3::exp(angle * random_unit(rng));
  p.Omega = Vec3(r(rng), r(rng), r(rng));
  p.Omega_d = Vec3(r(rng), r(rng), r(rng));
  p.Omega_d_dot = Vec3(r(rng), r(rng), r(rng)) * 5.0;
  return p;
}

Vec6 errors(const So3ErrorPoint& p) {
  Vec6 e;
  e << so3::lee_attitude_error(p.R, p.R_d), p.Omega - p.R.transpose() * p.R_d * p.Omega_d;
  return e;
}

// ---------------------------------------------------------------------------------------
// The pair is the error dynamics
// ---------------------------------------------------------------------------------------

// A e + B (tau - tau_ff) equals the rigid body's error rates to 1e-10 at every point, near-pi
// errors included, for a symmetric and an asymmetric inertia.
TEST(So3Sdc, PairTimesErrorEqualsRigidBodyErrorDynamics) {
  std::mt19937 rng(14);
  for (const auto& params : {paper(), asymmetric()}) {
    for (int trial = 0; trial < 20; ++trial) {
      for (double angle : error_angles(rng)) {
        const So3ErrorPoint p = point_at(rng, angle);
        const Vec3 tau(0.02, -0.015, 0.004);
        const SDCPair s = so3_attitude_sdc(params.inertia, p);
        const Vec6 lhs = s.A * errors(p) + s.B * (tau - so3_feedforward_torque(params.inertia, p));
        const Vec6 rhs = so3_error_rates(params.inertia, p, tau);
        EXPECT_LT((lhs - rhs).norm(), 1e-10 * std::max(1.0, rhs.norm())) << "angle " << angle;
      }
    }
  }
}

// The exact error rates are the derivative of the errors along the motion (central finite
// differences of R exp(h hat(Omega)), R_d exp(h hat(Omega_d)), Omega + h Omegadot, ...).
TEST(So3Sdc, ErrorRatesMatchFiniteDifferencesOfTheMotion) {
  std::mt19937 rng(15);
  const QuadrotorParams params = asymmetric();
  const Vec3 J = params.inertia;
  const double h = 1e-5;
  for (int trial = 0; trial < 10; ++trial) {
    for (double angle : error_angles(rng)) {
      const So3ErrorPoint p = point_at(rng, angle);
      const Vec3 tau(-0.01, 0.03, 0.002);
      const Vec3 Omega_dot = (tau - p.Omega.cross(J.cwiseProduct(p.Omega))).cwiseQuotient(J);
      auto at = [&](double s) {
        So3ErrorPoint q = p;
        q.R = p.R * so3::exp(s * p.Omega + 0.5 * s * s * Omega_dot);
        q.R_d = p.R_d * so3::exp(s * p.Omega_d + 0.5 * s * s * p.Omega_d_dot);
        q.Omega = p.Omega + s * Omega_dot;
        q.Omega_d = p.Omega_d + s * p.Omega_d_dot;
        return errors(q);
      };
      const Vec6 fd = (at(h) - at(-h)) / (2 * h);
      const Vec6 exact = so3_error_rates(J, p, tau);
      EXPECT_LT((fd - exact).norm(), 1e-5 * std::max(1.0, exact.norm())) << "angle " << angle;
    }
  }
}

// No Euler angle in the pair: it is the same at theta = pi / 2 (where eq. 23 has none) as anywhere.
TEST(So3Sdc, PairExistsAtThePitchSingularity) {
  So3ErrorPoint p;
  p.R = so3::from_euler_zyx(0.3, kPi / 2, -0.2);
  p.R_d = so3::from_euler_zyx(0.0, kPi / 2 - 0.1, 0.0);
  p.Omega = Vec3(0.5, 6.0, -0.3);
  const SDCPair s = so3_attitude_sdc(paper().inertia, p);
  EXPECT_TRUE(s.A.allFinite());
  EXPECT_TRUE(s.B.allFinite());
  EXPECT_GT(controllability_sigma_min(s), 1e-3);
}

// ---------------------------------------------------------------------------------------
// E and controllability
// ---------------------------------------------------------------------------------------

// E's singular values are |cos a| and |cos(a/2)| (twice) for an error of angle a.
TEST(So3Sdc, ErrorKinematicsSingularValuesAreCosAAndCosHalfA) {
  std::mt19937 rng(16);
  for (double a : {0.0, 0.4, 1.0, kPi / 2, 2.0, 3.0, kPi}) {
    const Mat3 R_d = so3::exp(random_unit(rng));
    const Mat3 R = R_d * so3::exp(a * random_unit(rng));
    Vec3 sv = Eigen::JacobiSVD<Mat3>(lee_error_kinematics(R, R_d)).singularValues();
    std::vector<double> got(sv.data(), sv.data() + 3), want{std::abs(std::cos(a)),
                                                            std::abs(std::cos(a / 2)),
                                                            std::abs(std::cos(a / 2))};
    std::sort(got.begin(), got.end());
    std::sort(want.begin(), want.end());
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[i], want[i], 1e-12) << "a = " << a;
  }
}

// sigma_min([B, AB]) is the smallest singular value an SVD gives (to the Gram matrix's
// resolution, about sqrt(eps) ||C||), it vanishes where E loses rank (a = pi / 2 and a = pi)
// and is positive elsewhere.
TEST(So3Sdc, ControllabilityVanishesExactlyWhereELosesRank) {
  std::mt19937 rng(17);
  const Vec3 J = paper().inertia;
  for (double a : {0.0, 0.5, kPi / 2, 2.5, kPi}) {
    So3ErrorPoint p = point_at(rng, a);
    const SDCPair s = so3_attitude_sdc(J, p);
    Mat6 C;
    C << s.B, s.A * s.B;
    const Vec6 sv = Eigen::JacobiSVD<Mat6>(C).singularValues();
    const double got = controllability_sigma_min(s);
    EXPECT_NEAR(got, sv(5), 1e-6 * sv(0)) << "a = " << a;
    if (a == kPi / 2 || a == kPi) {
      EXPECT_LT(got, 1e-6 * sv(0)) << "a = " << a;
    } else {
      EXPECT_GT(got, 1e-2) << "a = " << a;
    }
  }
}

// The Schur-complement Newton solve agrees with an SVD of [B, AB] at random
// points of every error angle, and at rest at hover (K = 0, where it hands over to the Gram
// solve), for a symmetric and an asymmetric inertia.
TEST(So3Sdc, ControllabilityMatchesTheSvdAtEveryKindOfPoint) {
  std::mt19937 rng(19);
  for (const auto& params : {paper(), asymmetric()}) {
    std::vector<So3ErrorPoint> points;
    points.push_back(So3ErrorPoint{});  // identity, no motion
    for (double a : error_angles(rng)) {
      for (int trial = 0; trial < 5; ++trial) points.push_back(point_at(rng, a));
    }
    So3ErrorPoint slow = point_at(rng, 0.1);  // hover-like: rates of 1e-6 rad/s
    slow.Omega *= 1e-6;
    slow.Omega_d.setZero();
    points.push_back(slow);
    for (const auto& p : points) {
      const SDCPair s = so3_attitude_sdc(params.inertia, p);
      Mat6 C;
      C << s.B, s.A * s.B;
      const Vec6 sv = Eigen::JacobiSVD<Mat6>(C).singularValues();
      const double got = controllability_sigma_min(s);
      const double angle = so3::log(p.R_d.transpose() * p.R).norm();
      // sigma^2 to the resolution of any eigenvalue of C^T C, and sigma itself to 1e-10 where
      // it is not below that resolution (near a = pi it is 1e-5 of ||C|| or less).
      EXPECT_NEAR(got * got, sv(5) * sv(5), 1e-12 * sv(0) * sv(0)) << "angle " << angle;
      if (sv(5) > 1e-3 * sv(0)) EXPECT_NEAR(got, sv(5), 1e-10 * sv(5)) << "angle " << angle;
    }
  }
}

// A start from another step's value changes the work, not the answer: hints left and right of
// the root, far off, and outside the bracket (0, min D_ii) all give the unhinted value, at every
// kind of point (E singular included, where only the start at 0 returns early).
TEST(So3Sdc, ControllabilityFromAHintIsTheSameRoot) {
  std::mt19937 rng(23);
  std::vector<So3ErrorPoint> points{So3ErrorPoint{}};
  for (double a : error_angles(rng)) {
    for (int trial = 0; trial < 3; ++trial) points.push_back(point_at(rng, a));
  }
  for (const auto& p : points) {
    const SDCPair s = so3_attitude_sdc(paper().inertia, p);
    const double cold = controllability_sigma_min(s);
    Mat6 C;
    C << s.B, s.A * s.B;
    const double scale = Eigen::JacobiSVD<Mat6>(C).singularValues()(0);
    for (double hint : {cold * 0.5, cold * 0.999, cold, cold * 1.001, cold * 2.0, 1e-9, 1e6, -1.0}) {
      const double warm = controllability_sigma_min(s, hint);
      EXPECT_NEAR(warm * warm, cold * cold, 1e-12 * scale * scale) << "hint " << hint;
      if (cold > 1e-3 * scale) EXPECT_NEAR(warm, cold, 1e-10 * cold) << "hint " << hint;
    }
  }
}

// Near a rank loss of E the previous step's small value is no start: the iteration begins at 0,
// where g(0) ~ 0 reads as the singularity, and returns exactly the unhinted value (from a tiny
// start Newton would settle on g's rounding noise, ~1e-6 in sigma here).
TEST(So3Sdc, ControllabilityAtARankLossIgnoresASmallHint) {
  std::mt19937 rng(29);
  for (double a : {kPi / 2, kPi}) {
    const SDCPair s = so3_attitude_sdc(paper().inertia, point_at(rng, a));
    const double d_min = s.B.block<3, 3>(3, 0).diagonal().cwiseAbs().minCoeff();
    const double cold = controllability_sigma_min(s);
    for (double hint : {1e-6 * d_min, 1e-3 * d_min, 0.009 * d_min}) {
      EXPECT_EQ(controllability_sigma_min(s, hint), cold) << "a = " << a << ", hint " << hint;
    }
  }
}

// A pair of another shape (A's left columns not zero) gets the general Gram solve.
TEST(So3Sdc, ControllabilityOfAnyOtherPairIsTheSmallestSingularValue) {
  std::mt19937 rng(20);
  std::normal_distribution<double> n(0.0, 1.0);
  SDCPair s;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) s.A(i, j) = n(rng);
    for (int j = 0; j < 3; ++j) s.B(i, j) = n(rng);
  }
  Mat6 C;
  C << s.B, s.A * s.B;
  const Vec6 sv = Eigen::JacobiSVD<Mat6>(C).singularValues();
  EXPECT_NEAR(controllability_sigma_min(s), sv(5), 1e-8 * sv(0));
}

// With no desired motion the feedforward vanishes, and the pair is Lee's double integrator
// with the gyroscopic term: A22 = -J^-1 hat(Omega) J.
TEST(So3Sdc, NoDesiredMotionLeavesOnlyTheGyroscopicTerm) {
  std::mt19937 rng(18);
  const Vec3 J = asymmetric().inertia;
  So3ErrorPoint p = point_at(rng, 1.0);
  p.Omega_d.setZero();
  p.Omega_d_dot.setZero();
  EXPECT_EQ(so3_feedforward_torque(J, p), Vec3::Zero());
  const SDCPair s = so3_attitude_sdc(J, p);
  const Mat3 expected = -(J.cwiseInverse().asDiagonal() * so3::hat(p.Omega) * J.asDiagonal());
  EXPECT_LT((Mat3(s.A.bottomRightCorner(3, 3)) - expected).norm(), 1e-14);
}

}  // namespace
