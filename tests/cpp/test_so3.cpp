// Property tests of the SO(3) toolkit (cpp/include/vpflip/so3.hpp), manif-style: one
// parameterised test suite (So3AtPoint) runs every group identity at the identity, near the
// identity (straddling the 1e-4 series branch of exp/log), at random points and near pi
// (pi - 1e-9, pi - 1e-6, pi - 1e-3 and exactly pi about random axes). The references are
// written from the literature (Rodrigues, Lee 2012, paper section 3), not from so3.cpp.
#include "error_text.hpp"
#include "numbers.hpp"

#include <vpflip/support/heap_counter.hpp>

#include <gtest/gtest.h>
#include <vpflip/errors.hpp>
#include <vpflip/so3.hpp>

#include <Eigen/Eigenvalues>
#include <chrono>
#include <iostream>
#include <cmath>
#include <limits>
#include <ostream>
#include <random>
#include <string>
#include <vector>

namespace so3 = vpflip::so3;
using vpflip::InvalidArgument;
using vpflip::Mat3;
using vpflip::Vec3;

using vpflip::test_support::error_of;
using vpflip::test_support::kEpsF;
using vpflip::test_support::kPi;

namespace {

Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec3 v(n(rng), n(rng), n(rng));
  return v.normalized();
}

// Independent rotation about a unit axis by angle t: Rodrigues in the outer-product form
// R = cos t I + sin t [a]x + (1 - cos t) a a^T (no call into so3.cpp).
Mat3 axis_angle(const Vec3& a, double t) {
  Mat3 ax;
  ax << 0, -a(2), a(1), a(2), 0, -a(0), -a(1), a(0), 0;
  return std::cos(t) * Mat3::Identity() + std::sin(t) * ax + (1 - std::cos(t)) * a * a.transpose();
}

// The nearest rotation by the polar decomposition M (M^T M)^(-1/2), via a symmetric eigen-
// decomposition (independent of the SVD used by so3::project; valid for det M > 0).
Mat3 polar_rotation(const Mat3& M) {
  Eigen::SelfAdjointEigenSolver<Mat3> es(M.transpose() * M);
  const Mat3 inv_sqrt = es.eigenvectors() * es.eigenvalues().cwiseInverse().cwiseSqrt().asDiagonal() *
                        es.eigenvectors().transpose();
  return M * inv_sqrt;
}

double det_defect(const Mat3& R) { return std::abs(R.determinant() - 1.0); }
double orth_defect(const Mat3& R) { return (R.transpose() * R - Mat3::Identity()).norm(); }

struct Point {
  std::string name;
  Vec3 w;  // rotation vector, |w| <= pi
};

// Without a printer GoogleTest prints a parameter as its raw bytes, which reads the unused part
// of the name's small-string buffer: uninitialised memory, which valgrind memcheck reports.
void PrintTo(const Point& p, std::ostream* os) { *os << p.name; }

std::vector<Point> make_points() {
  std::mt19937 rng(20240611);
  std::vector<Point> pts;
  pts.push_back({"Identity", Vec3::Zero()});
  // Near identity; 0.99999e-4 and 1.00001e-4 sit on either side of the series branch.
  const std::pair<const char*, double> small[] = {{"Near1em9", 1e-9},
                                                  {"Near1em6", 1e-6},
                                                  {"JustBelowSeriesBranch", 0.99999e-4},
                                                  {"Near1em4", 1e-4},
                                                  {"JustAboveSeriesBranch", 1.00001e-4}};
  for (const auto& [name, t] : small) pts.push_back({name, t * random_unit(rng)});
  std::uniform_real_distribution<double> u(0.0, kPi);
  for (int i = 0; i < 6; ++i) pts.push_back({"Random" + std::to_string(i), u(rng) * random_unit(rng)});
  // cos(theta) = -0.9 is where log switches to the near-pi branch.
  pts.push_back({"AtLogNearPiBranch", std::acos(-0.9) * random_unit(rng)});
  const std::pair<const char*, double> big[] = {
      {"PiMinus1em3", kPi - 1e-3}, {"PiMinus1em6", kPi - 1e-6}, {"PiMinus1em9", kPi - 1e-9}};
  for (const auto& [name, t] : big) pts.push_back({name, t * random_unit(rng)});
  for (int i = 0; i < 3; ++i) pts.push_back({"ExactlyPi" + std::to_string(i), kPi * random_unit(rng)});
  pts.push_back({"ExactlyPiAboutX", Vec3(kPi, 0, 0)});
  pts.push_back({"ExactlyPiAboutMinusZ", Vec3(0, 0, -kPi)});
  return pts;
}

class So3AtPoint : public ::testing::TestWithParam<Point> {
 protected:
  Vec3 w() const { return GetParam().w; }
  double angle() const { return GetParam().w.norm(); }
  Vec3 axis() const { return angle() > 0 ? Vec3(w() / angle()) : Vec3::UnitX(); }
  // kPi * unit has norm pi up to one ulp; treat that as exactly pi.
  bool exactly_pi() const { return std::abs(angle() - kPi) < 1e-15; }
};

// exp must agree with an independent Rodrigues formula and land on SO(3) to round-off.
TEST_P(So3AtPoint, ExpIsARotationAndMatchesRodrigues) {
  const Mat3 R = so3::exp(w());
  EXPECT_LT(orth_defect(R), 2e-15);
  EXPECT_LT(det_defect(R), 2e-15);
  EXPECT_LT((R - axis_angle(axis(), angle())).norm(), 2e-15);
}

// exp(log(R)) = R everywhere, including exactly pi where log picks one of the two axes.
TEST_P(So3AtPoint, ExpLogRoundTripRestoresR) {
  const Mat3 R = axis_angle(axis(), angle());
  const Vec3 v = so3::log(R);
  EXPECT_LE(v.norm(), kPi + 1e-15);
  EXPECT_LT((so3::exp(v) - R).norm(), 4e-15);
}

// log(exp(w)) = w for |w| < pi; at exactly pi, log returns +w or -w (both are valid).
TEST_P(So3AtPoint, LogExpRoundTripRestoresRotationVector) {
  const Vec3 v = so3::log(so3::exp(w()));
  if (exactly_pi()) {
    EXPECT_NEAR(v.norm(), kPi, 1e-14);
    EXPECT_LT(std::min((v - w()).norm(), (v + w()).norm()), 1e-14);
  } else {
    // Relative accuracy in the small-angle range, absolute elsewhere.
    EXPECT_LT((v - w()).norm(), 1e-15 * std::max(angle(), 1e-300) + 2e-15) << v.transpose();
  }
}

// vee(hat(w)) = w exactly and hat(w) v = w x v (cross product written out by hand).
TEST_P(So3AtPoint, HatVeeAndCrossProduct) {
  const Vec3 a = w();
  EXPECT_EQ(so3::vee(so3::hat(a)), a);
  const Mat3 H = so3::hat(a);
  EXPECT_EQ(H + H.transpose(), Mat3::Zero());
  const Vec3 v(0.3, -1.7, 2.2);
  const Vec3 cross(a(1) * v(2) - a(2) * v(1), a(2) * v(0) - a(0) * v(2), a(0) * v(1) - a(1) * v(0));
  EXPECT_LT((H * v - cross).norm(), 1e-15);
}

// project() returns R for a rotation, is idempotent, and for a perturbed matrix returns the
// polar factor (the nearest rotation in Frobenius norm), which no nearby rotation beats.
TEST_P(So3AtPoint, ProjectGivesNearestRotationAndIsIdempotent) {
  const Mat3 R = so3::exp(w());
  EXPECT_LT((so3::project(R) - R).norm(), 4e-15);
  Mat3 N;
  N << 0.3, -0.1, 0.25, 0.05, -0.2, 0.1, -0.15, 0.4, 0.02;
  const Mat3 M = R + 0.05 * N;
  const Mat3 P = so3::project(M);
  EXPECT_LT(orth_defect(P), 4e-15);
  EXPECT_LT(det_defect(P), 4e-15);
  EXPECT_LT((P - polar_rotation(M)).norm(), 1e-13);
  EXPECT_LT((so3::project(P) - P).norm(), 4e-15);
  const double d0 = (M - P).norm();
  std::mt19937 rng(7);
  for (int i = 0; i < 20; ++i) {
    const Mat3 Q = P * so3::exp(1e-3 * random_unit(rng));
    EXPECT_GT((M - Q).norm(), d0);
  }
}

// R -> (phi, theta, psi) -> R restores R to round-off at every point, including rotations
// that are at or near the gimbal lock.
TEST_P(So3AtPoint, EulerZyxRoundTripRestoresR) {
  const Mat3 R = so3::exp(w());
  const Vec3 e = so3::to_euler_zyx(R);
  EXPECT_LE(std::abs(e(1)), kPi / 2);
  EXPECT_LT((so3::from_euler_zyx(e) - R).norm(), 4e-15) << e.transpose();
}

// Psi (eq. 28) and e_R (section 3) in closed form for R = R_d exp(hat(theta a)):
// Psi = 2 - 2|cos(theta/2)|, e_R = sin(theta/2) a, except where the e_R denominator
// 2 sqrt(tr + 1) = 4|cos(theta/2)| is below the floor (reading "e_R_floor"); there
// e_R = vee(E - E^T) / floor = 2 sin(theta) a / floor, finite.
TEST_P(So3AtPoint, PsiAndAttitudeErrorMatchClosedForm) {
  const Mat3 Rd = so3::from_euler_zyx(0.4, -0.7, 2.1);
  const Mat3 R = Rd * axis_angle(axis(), angle());
  const double half_cos = std::abs(std::cos(angle() / 2));
  const double floor = 1e-6;
  // sqrt(tr + 1) magnifies the round-off of tr (~1e-15) near pi: allow for that.
  const double sqrt_tol = std::min(std::sqrt(2e-15), 1e-15 / std::max(half_cos, 1e-300));
  EXPECT_NEAR(so3::psi_error(R, Rd), 2.0 - 2.0 * half_cos, 1e-15 + sqrt_tol);
  const Vec3 eR = so3::attitude_error(R, Rd, floor);
  ASSERT_TRUE(eR.allFinite());
  if (4.0 * half_cos > 2.0 * floor) {
    const double tol = 1e-15 + 1e-15 / (half_cos * half_cos);
    EXPECT_LT((eR - std::sin(angle() / 2) * axis()).norm(), tol) << eR.transpose();
  } else {
    EXPECT_LT((eR - 2.0 * std::sin(angle()) * axis() / floor).norm(), 1e-6);
    EXPECT_LE(eR.norm(), 1.0);
  }
}

TEST_P(So3AtPoint, CombinedPsiAndAttitudeErrorEqualTheSeparateFunctionsExactly) {
  const Mat3 Rd = so3::from_euler_zyx(0.4, -0.7, 2.1);
  const Mat3 R = Rd * axis_angle(axis(), angle());
  for (const double floor : {1e-6, 0.5}) {
    double psi = 0.0;
    Vec3 eR = Vec3::Zero();
    ASSERT_TRUE(so3::try_psi_and_attitude_error(R, Rd, floor, psi, eR));
    EXPECT_EQ(psi, so3::psi_error(R, Rd));
    EXPECT_EQ(eR, so3::attitude_error(R, Rd, floor)) << eR.transpose();
  }
  // Refused where either separate function refuses: psi and e_R both NaN.
  double psi = 0.0;
  Vec3 eR = Vec3::Zero();
  EXPECT_FALSE(so3::try_psi_and_attitude_error(R, Rd, 0.0, psi, eR));
  EXPECT_TRUE(std::isnan(psi) && eR.array().isNaN().all());
  EXPECT_FALSE(so3::try_psi_and_attitude_error(Mat3(2.0 * R), Rd, 1e-6, psi, eR));
  EXPECT_TRUE(std::isnan(psi) && eR.array().isNaN().all());
}

// e_R is the derivative of Psi along Rdot = R hat(Omega) (eq. 29 and the identity after it):
// d/ds Psi(R exp(s hat(Omega)), R_d) at s = 0 equals e_R . Omega. Checked by central
// differences where Psi is smooth (Psi has a kink at a 180-degree error).
TEST_P(So3AtPoint, AttitudeErrorIsTheDerivativeOfPsi) {
  const Mat3 Rd = so3::from_euler_zyx(-0.3, 0.5, -1.2);
  const Mat3 R = Rd * so3::exp(w());
  const Vec3 eR = so3::attitude_error(R, Rd);
  if (kPi - angle() < 1e-4) {
    // Psi has a kink at a half turn and differences of step h are meaningless there; the
    // gradient must still be finite and bounded by its supremum sin(theta/2) <= 1.
    EXPECT_TRUE(eR.allFinite());
    EXPECT_LE(eR.norm(), 1.0 + 1e-12);
    return;
  }
  const Vec3 omegas[] = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(0.7, -1.3, 0.4)};
  const double h = 1e-6;
  // Psi's round-off, ~1e-16 / |cos(theta/2)| near pi, divided by 2h.
  const double tol = 2e-9 + 1e-16 / (std::abs(std::cos(angle() / 2)) * h);
  for (const Vec3& Om : omegas) {
    const double fd = (so3::psi_error(R * axis_angle(Om.normalized(), h * Om.norm()), Rd) -
                       so3::psi_error(R * axis_angle(Om.normalized(), -h * Om.norm()), Rd)) /
                      (2 * h);
    EXPECT_NEAR(fd, eR.dot(Om), tol) << "Omega = " << Om.transpose();
  }
}

// The right Jacobian against finite differences of exp, and Jr^-1 Jr = I.
TEST_P(So3AtPoint, RightJacobianMatchesFiniteDifferences) {
  const Vec3 a = w();
  const Mat3 Jr = so3::right_jacobian(a);
  const Mat3 E = so3::exp(a);
  const double h = 1e-6;
  Mat3 fd;
  for (int i = 0; i < 3; ++i) {
    const Vec3 d = h * Vec3::Unit(i);
    // exp(a + d) = exp(a) exp(Jr d): the body increment is log(exp(a)^T exp(a + d)).
    const Vec3 plus = so3::log(so3::project(E.transpose() * so3::exp(a + d)));
    const Vec3 minus = so3::log(so3::project(E.transpose() * so3::exp(a - d)));
    fd.col(i) = (plus - minus) / (2 * h);
  }
  EXPECT_LT((fd - Jr).norm(), 1e-8) << "\n" << fd << "\n" << Jr;
  EXPECT_LT((so3::right_jacobian_inverse(a) * Jr - Mat3::Identity()).norm(), 1e-13);
}

// One Lie-group step is R exp(hat(Omega) dt); the re-orthonormalisation changes nothing
// for a rotation.
TEST_P(So3AtPoint, LieStepIsRightMultiplicationByExp) {
  const Mat3 R = so3::exp(w());
  const Vec3 Om(2.0, -1.0, 3.0);
  const double dt = 1e-3;
  EXPECT_LT((so3::lie_step(R, Om, dt) - R * axis_angle(Om.normalized(), dt * Om.norm())).norm(), 4e-15);
}

INSTANTIATE_TEST_SUITE_P(Points, So3AtPoint, ::testing::ValuesIn(make_points()),
                         [](const ::testing::TestParamInfo<Point>& info) { return info.param.name; });

// ---------------------------------------------------------------------------------------
// Euler angles and eq. 1
// ---------------------------------------------------------------------------------------

// from_euler_zyx is eq. 1 entry by entry as printed, and equals Rz(psi) Ry(theta) Rx(phi).
TEST(So3Euler, FromEulerMatchesEq1AsPrinted) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int k = 0; k < 20; ++k) {
    const double f = u(rng), t = u(rng) / 2, p = u(rng);
    using std::cos;
    using std::sin;
    Mat3 eq1;
    eq1 << cos(p) * cos(t), -cos(f) * sin(p) + sin(f) * sin(t) * cos(p),
        sin(f) * sin(p) + cos(f) * sin(t) * cos(p),  //
        sin(p) * cos(t), cos(f) * cos(p) + sin(f) * sin(t) * sin(p),
        -sin(f) * cos(p) + cos(f) * sin(t) * sin(p),  //
        -sin(t), cos(t) * sin(f), cos(t) * cos(f);
    const Mat3 R = so3::from_euler_zyx(f, t, p);
    EXPECT_LT((R - eq1).norm(), 1e-15);
    const Mat3 zyx = axis_angle(Vec3::UnitZ(), p) * axis_angle(Vec3::UnitY(), t) * axis_angle(Vec3::UnitX(), f);
    EXPECT_LT((R - zyx).norm(), 1e-15);
    EXPECT_EQ(so3::from_euler_zyx(Vec3(f, t, p)), R);
    // The thrust direction of eqs. 1, 3 and 40 is the third column.
    const Vec3 eq3(sin(f) * sin(p) + cos(f) * sin(t) * cos(p), -sin(f) * cos(p) + cos(f) * sin(t) * sin(p),
                   cos(t) * cos(f));
    EXPECT_LT((so3::thrust_direction_zyx(f, t, p) - eq3).norm(), 1e-15);
    EXPECT_LT((R.col(2) - eq3).norm(), 1e-15);
  }
}

// (phi, theta, psi) -> R -> angles returns the angles away from the gimbal lock.
TEST(So3Euler, EulerRoundTripRestoresAnglesAwayFromGimbalLock) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-kPi + 1e-3, kPi - 1e-3);
  std::uniform_real_distribution<double> ut(-kPi / 2 + 1e-2, kPi / 2 - 1e-2);
  for (int k = 0; k < 200; ++k) {
    const Vec3 e(u(rng), ut(rng), u(rng));
    EXPECT_LT((so3::to_euler_zyx(so3::from_euler_zyx(e)) - e).norm(), 1e-12) << e.transpose();
  }
}

// At and near the gimbal lock (theta = +-pi/2) R is still rebuilt exactly: theta comes out
// right, and at the lock psi = 0 with phi carrying phi -/+ psi. An asin(-R31)-based theta
// fails this near the lock (it loses ~sqrt(eps) there).
TEST(So3Euler, EulerRoundTripRestoresRAtAndNearGimbalLock) {
  const double offsets[] = {0.0, 1e-15, 1e-13, 1e-10, 1e-8, 1e-7, 1e-5};
  const double phis[] = {0.3, -2.0, 3.0};
  const double psis[] = {0.0, 1.1, -2.9};
  for (double sign : {1.0, -1.0}) {
    for (double off : offsets) {
      for (double f : phis) {
        for (double p : psis) {
          const double t = sign * (kPi / 2 - off);
          const Mat3 R = so3::from_euler_zyx(f, t, p);
          const Vec3 e = so3::to_euler_zyx(R);
          EXPECT_NEAR(e(1), t, 1e-14) << off;
          EXPECT_LT((so3::from_euler_zyx(e) - R).norm(), 4e-15) << "off " << off << " e " << e.transpose();
          if (off == 0.0) {
            EXPECT_EQ(e(2), 0.0);
            // theta = +pi/2: R depends on phi - psi; theta = -pi/2: on phi + psi.
            const double comb = (sign > 0) ? f - p : f + p;
            EXPECT_NEAR(std::remainder(e(0) - comb, 2 * kPi), 0.0, 1e-14);
          }
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------------------
// Psi, e_R and e_Omega at the special points
// ---------------------------------------------------------------------------------------

// Psi = 0 and e_R = 0 at R = R_d (eq. 28, section 3).
TEST(So3Errors, PsiAndAttitudeErrorVanishAtDesiredAttitude) {
  std::mt19937 rng(5);
  for (int k = 0; k < 20; ++k) {
    const Mat3 Rd = so3::exp(2.0 * random_unit(rng));
    EXPECT_NEAR(so3::psi_error(Rd, Rd), 0.0, 1e-15);
    EXPECT_LT(so3::attitude_error(Rd, Rd).norm(), 1e-15);
  }
}

// Psi = 2 at a 180-degree error and e_R stays finite there (the floor reading): at an exact
// half turn vee(E - E^T) vanishes, so e_R is ~0 rather than the unit axis its limit has.
TEST(So3Errors, PsiIsTwoAndAttitudeErrorFiniteAtHalfTurn) {
  std::mt19937 rng(6);
  for (int k = 0; k < 20; ++k) {
    const Mat3 Rd = so3::exp(1.5 * random_unit(rng));
    const Mat3 R = Rd * axis_angle(random_unit(rng), kPi);
    EXPECT_NEAR(so3::psi_error(R, Rd), 2.0, 1e-7);
    const Vec3 eR = so3::attitude_error(R, Rd);
    EXPECT_TRUE(eR.allFinite());
    EXPECT_LT(eR.norm(), 1e-8);
  }
}

// e_Omega = Omega - R^T R_d Omega_d, and it is the body-frame velocity error of section 3:
// Rdot - Rd_dot (R_d^T R) = R hat(e_Omega) with Rdot = R hat(Omega), Rd_dot = R_d hat(Omega_d).
TEST(So3Errors, AngularVelocityErrorIsTheTangentSpaceDifference) {
  std::mt19937 rng(8);
  for (int k = 0; k < 20; ++k) {
    const Mat3 R = so3::exp(3.0 * random_unit(rng));
    const Mat3 Rd = so3::exp(3.0 * random_unit(rng));
    const Vec3 Om = 2.0 * random_unit(rng), Omd = 1.5 * random_unit(rng);
    const Vec3 eO = so3::angular_velocity_error(R, Rd, Om, Omd);
    EXPECT_LT((eO - (Om - R.transpose() * Rd * Omd)).norm(), 1e-15);
    const Mat3 lhs = R * so3::hat(Om) - Rd * so3::hat(Omd) * Rd.transpose() * R;
    EXPECT_LT((lhs - R * so3::hat(eO)).norm(), 1e-14);
    EXPECT_LT((so3::angular_velocity_error(Rd, Rd, Om, Omd) - (Om - Omd)).norm(), 4e-15);
  }
}

// ---------------------------------------------------------------------------------------
// Long Lie-group integration
// ---------------------------------------------------------------------------------------

// 10^6 steps of R <- R exp(hat(Omega) dt) with a realistic Omega (a few rad/s, dt = 1e-3)
// keep R on SO(3): |det R - 1| and ||R^T R - I|| stay below 1e-12. A constant Omega is the
// hard case: the same round-off repeats every step and adds up linearly (to ~1e-10 without
// the re-orthonormalisation in lie_step); a time-varying Omega is checked as well.
void run_million_lie_steps(bool constant_rate) {
  Mat3 R = so3::from_euler_zyx(0.3, -0.2, 1.0);
  const double dt = 1e-3;
  double max_det = 0, max_orth = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 1000000; ++i) {
    const double t = i * dt;
    const Vec3 Om = constant_rate ? Vec3(1.3, -2.1, 3.2)
                                  : Vec3(1.3 + 0.5 * std::sin(0.7 * t), -2.1, 3.2 * std::cos(0.3 * t));
    R = so3::lie_step(R, Om, dt);
    if (i % 97 == 0) {
      max_det = std::max(max_det, det_defect(R));
      max_orth = std::max(max_orth, orth_defect(R));
    }
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  max_det = std::max(max_det, det_defect(R));
  max_orth = std::max(max_orth, orth_defect(R));
  std::printf("lie_step 1e6 steps (%s Omega): max |det R - 1| = %.3g, max ||R^T R - I|| = %.3g, %.3f s\n",
              constant_rate ? "constant" : "varying", max_det, max_orth, secs);
  EXPECT_LT(max_det, 1e-12);
  EXPECT_LT(max_orth, 1e-12);
}

TEST(So3LieStep, LieStepStaysOnSO3OverAMillionStepsAtConstantRate) { run_million_lie_steps(true); }
TEST(So3LieStep, LieStepStaysOnSO3OverAMillionStepsAtVaryingRate) { run_million_lie_steps(false); }

// ---------------------------------------------------------------------------------------
// Bad input: InvalidArgument naming the quantity and its value
// ---------------------------------------------------------------------------------------

TEST(So3BadInput, NonRotationIsRejectedWithItsDefect) {
  const Mat3 reflection = Vec3(1, 1, -1).asDiagonal();
  std::string m = error_of([&] { so3::log(reflection); });
  EXPECT_HAS(m, "R must be a rotation matrix");
  EXPECT_HAS(m, "det R = -1");
  m = error_of([&] { so3::to_euler_zyx(2.0 * Mat3::Identity()); });
  EXPECT_HAS(m, "R must be a rotation matrix");
  EXPECT_HAS(m, "||R^T R - I|| = 5.19615242");  // ||4I - I||_F = 3 sqrt(3)
  m = error_of([&] { so3::psi_error(Mat3::Identity(), reflection); });
  EXPECT_HAS(m, "R_d must be a rotation matrix");
  m = error_of([&] { so3::attitude_error(reflection, Mat3::Identity()); });
  EXPECT_HAS(m, "R must be a rotation matrix");
  m = error_of([&] { so3::angular_velocity_error(Mat3::Identity(), 1.1 * Mat3::Identity(), Vec3::Zero(), Vec3::Zero()); });
  EXPECT_HAS(m, "R_d must be a rotation matrix");
  EXPECT_THROW(so3::require_rotation("R_test", Mat3::Zero()), InvalidArgument);
  EXPECT_NO_THROW(so3::require_rotation("R_test", so3::exp(Vec3(0.1, 2, -1))));
  EXPECT_FALSE(so3::is_rotation(reflection));
  EXPECT_TRUE(so3::is_rotation(so3::exp(Vec3(3, 0, 0))));
}

TEST(So3BadInput, NonFiniteInputIsRejectedWithItsValue) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::string m = error_of([&] { so3::exp(Vec3(0, nan, 0)); });
  EXPECT_HAS(m, "rotation vector w [rad] must be finite, got nan");
  m = error_of([&] { so3::from_euler_zyx(0.0, inf, 0.0); });
  EXPECT_HAS(m, "Euler angle theta [rad] must be finite, got inf");
  Mat3 R = Mat3::Identity();
  R(1, 2) = nan;
  m = error_of([&] { so3::log(R); });
  EXPECT_HAS(m, "R must be finite, got nan at (1, 2)");
  m = error_of([&] { so3::lie_step(Mat3::Identity(), Vec3(-inf, 0, 0), 1e-3); });
  EXPECT_HAS(m, "omega [rad/s] must be finite, got -inf");
  m = error_of([&] { so3::lie_step(Mat3::Identity(), Vec3::Zero(), nan); });
  EXPECT_HAS(m, "dt [s] must be finite, got nan");
  m = error_of([&] { so3::angular_velocity_error(Mat3::Identity(), Mat3::Identity(), Vec3(nan, 0, 0), Vec3::Zero()); });
  EXPECT_HAS(m, "omega [rad/s] must be finite, got nan");
  m = error_of([&] { so3::attitude_error(Mat3::Identity(), Mat3::Identity(), 0.0); });
  EXPECT_HAS(m, "e_R denominator_floor must be > 0, got 0");
  m = error_of([&] { so3::right_jacobian_inverse(Vec3(2 * kPi, 0, 0)); });
  EXPECT_HAS(m, "|w| = 6.28318530718");
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Float against double: the same functions instantiated for float (the flight computer's
// scalar). The double reference is evaluated at the float inputs (cast back exactly), so the
// difference is the float arithmetic alone; tolerances are multiples of eps_f = 2^-23.
// ---------------------------------------------------------------------------------------

namespace {

using Mat3f = vpflip::Mat3T<float>;
using Vec3f = vpflip::Vec3T<float>;

struct FloatErrors {
  double exp = 0, log = 0, euler_roundtrip = 0, euler = 0, psi = 0, e_R = 0, e_Omega = 0, lie = 0,
         lee = 0;
};

// Rotation vectors at the identity, near it (on both sides of the float series branch 0.2 and
// the double one 1e-4), at random points, near pi and exactly pi, and rotations at and near
// the gimbal lock.
std::vector<Vec3> float_points() {
  std::mt19937 rng(20261220);
  std::vector<Vec3> pts{Vec3::Zero()};
  for (double t : {1e-9, 1e-6, 1e-4, 1e-3, 0.05, 0.1999, 0.2001, 0.5}) pts.push_back(t * random_unit(rng));
  std::uniform_real_distribution<double> u(0.0, kPi);
  for (int i = 0; i < 200; ++i) pts.push_back(u(rng) * random_unit(rng));
  for (double d : {1e-1, 1e-2, 1e-3, 0.0}) {
    for (int i = 0; i < 3; ++i) pts.push_back((kPi - d) * random_unit(rng));
  }
  pts.push_back(Vec3(kPi, 0, 0));
  return pts;
}

}  // namespace

TEST(So3Float, FloatAgreesWithDoubleWithinEpsilonMultiplesOnRandomAndEdgePoints) {
  FloatErrors m;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Vec3& w_in : float_points()) {
    const Vec3f wf = w_in.cast<float>();
    const Vec3 w = wf.cast<double>();
    // exp: entries of size 1, a few roundings each.
    const Mat3f Rf = so3::exp(wf);
    const Mat3 R = so3::exp(w);
    m.exp = std::max(m.exp, (Rf.cast<double>() - R).norm());
    // log at the float rotation (the reference sees the same matrix); at exactly pi the axis
    // sign is free.
    const Mat3 Rfd = Rf.cast<double>();
    const Vec3 vf = so3::log(Rf).cast<double>();
    const Vec3 v = so3::log(so3::project(Rfd));
    m.log = std::max(m.log, std::min((vf - v).norm(), (vf + v).norm()));
    // ZYX Euler angles: the documented property from_euler(to_euler(R)) = R, and the angles
    // themselves away from the lock.
    const Vec3f ef = so3::to_euler_zyx(Rf);
    m.euler_roundtrip = std::max(m.euler_roundtrip, (so3::from_euler_zyx(ef) - Rf).cast<double>().norm());
    const Vec3 e = so3::to_euler_zyx(so3::project(Rfd));
    if (std::abs(std::cos(e(1))) > 0.1) m.euler = std::max(m.euler, (ef.cast<double>() - e).norm());
    // Errors against a second random rotation.
    const Vec3f wdf = (kPi * Vec3(u(rng), u(rng), u(rng)) / std::sqrt(3.0)).cast<float>();
    const Mat3f Rdf = so3::exp(wdf);
    const Mat3 Rd = so3::project(Rdf.cast<double>());
    const Mat3 Rp = so3::project(Rfd);
    // Psi = 2 - sqrt(tr + 1) amplifies the round-off of tr by 1 / (2 sqrt(tr + 1)) near a half
    // turn, and e_R's denominator 2 sqrt(tr + 1) = 2 delta (delta the distance to a half turn)
    // by 1/delta^2: Psi's error is scaled by sqrt(tr + 1), e_R's by tr + 1 (where delta > 0.1).
    const double tr1 = (Rd.transpose() * Rp).trace() + 1.0;
    m.psi = std::max(m.psi, std::abs(double(so3::psi_error(Rf, Rdf)) - so3::psi_error(Rp, Rd)) *
                                std::sqrt(std::max(tr1, 0.0)));
    if (tr1 > 0.01) {
      const Vec3 d = so3::attitude_error(Rf, Rdf).cast<double>() - so3::attitude_error(Rp, Rd);
      m.e_R = std::max(m.e_R, d.norm() * tr1);
    }
    const Vec3f Of = Vec3(u(rng), u(rng), u(rng)).cast<float>() * 10.0f;
    const Vec3f Odf = Vec3(u(rng), u(rng), u(rng)).cast<float>() * 10.0f;
    m.e_Omega = std::max(m.e_Omega, (so3::angular_velocity_error(Rf, Rdf, Of, Odf).cast<double>() -
                                     so3::angular_velocity_error(Rp, Rd, Of.cast<double>(), Odf.cast<double>()))
                                        .norm() / 10.0);
    m.lie = std::max(m.lie, (so3::lie_step(Rf, Of, 1e-3f).cast<double>() -
                             so3::lie_step(Rp, Of.cast<double>(), 1e-3)).norm());
    m.lee = std::max(m.lee, (so3::lee_attitude_error(Rf, Rdf).cast<double>() - so3::lee_attitude_error(Rp, Rd)).norm());
  }
  std::cout << "[ float-vs-double, units of eps_f ] exp " << m.exp / kEpsF << " log " << m.log / kEpsF
            << " euler_roundtrip " << m.euler_roundtrip / kEpsF << " euler " << m.euler / kEpsF << " psi*sqrt(tr+1) "
            << m.psi / kEpsF << " e_R*(tr+1) " << m.e_R / kEpsF << " e_Omega/|Omega| " << m.e_Omega / kEpsF
            << " lie_step " << m.lie / kEpsF << " lee_e_R " << m.lee / kEpsF << "\n";
  EXPECT_LT(m.exp, 8 * kEpsF);
  EXPECT_LT(m.log, 32 * kEpsF);
  EXPECT_LT(m.euler_roundtrip, 16 * kEpsF);
  EXPECT_LT(m.euler, 64 * kEpsF);  // |cos theta| > 0.1 amplifies by up to 10
  EXPECT_LT(m.psi, 16 * kEpsF);
  EXPECT_LT(m.e_R, 32 * kEpsF);
  EXPECT_LT(m.e_Omega, 32 * kEpsF);
  EXPECT_LT(m.lie, 16 * kEpsF);
  EXPECT_LT(m.lee, 16 * kEpsF);
}

TEST(So3Float, FloatEulerRoundTripRestoresRAtAndNearGimbalLock) {
  double worst = 0.0;
  for (double off : {0.0, 1e-7, 1e-5, 1e-3}) {
    for (double t : {kPi / 2 - off, -kPi / 2 + off}) {
      for (double f : {-2.5, 0.0, 0.7}) {
        for (double p : {-1.0, 0.0, 3.0}) {
          const Mat3f R = so3::from_euler_zyx(float(f), float(t), float(p));
          const Vec3f e = so3::to_euler_zyx(R);
          worst = std::max(worst, double((so3::from_euler_zyx(e) - R).norm()));
        }
      }
    }
  }
  std::cout << "[ float gimbal lock round trip ] " << worst / kEpsF << " eps_f\n";
  EXPECT_LT(worst, 16 * kEpsF);
}

TEST(So3Float, FloatLieStepStaysOnSO3OverAHundredThousandSteps) {
  Mat3f R = Mat3f::Identity();
  const Vec3f omega(3.0f, -1.0f, 0.5f);
  for (int i = 0; i < 100000; ++i) R = so3::lie_step(R, omega, 1e-3f);
  EXPECT_LT(so3::orthogonality_error(R), 8 * kEpsF);
  EXPECT_LT(std::abs(R.determinant() - 1.0f), 8 * kEpsF);
  EXPECT_TRUE(so3::is_rotation(R));
}

TEST(So3Float, FloatRotationToleranceAcceptsRoundOffAndRejectsNonRotations) {
  std::mt19937 rng(3);
  double worst = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const Mat3f R = (axis_angle(random_unit(rng), 3.0 * i / 1000.0)).cast<float>();
    worst = std::max(worst, double(so3::orthogonality_error(R)));
    EXPECT_TRUE(so3::is_rotation(R));
  }
  std::cout << "[ float-rounded rotations ] ||R^T R - I|| <= " << worst / kEpsF << " eps_f\n";
  EXPECT_LT(worst, vpflip::ScalarThresholds<float>::rotation_tolerance / 10);
  EXPECT_FALSE(so3::is_rotation(Mat3f(1.001f * Mat3f::Identity())));
  EXPECT_FALSE(so3::is_rotation(Mat3f(Vec3f(1, 1, -1).asDiagonal())));
  EXPECT_EQ(vpflip::ScalarThresholds<double>::rotation_tolerance, 1e-6);
}

template <class S>
void expect_try_forms_refuse_bad_input() {
  using M = vpflip::Mat3T<S>;
  using V = vpflip::Vec3T<S>;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const M reflection = V(1, 1, -1).asDiagonal();
  M R;
  V v;
  S x;
  EXPECT_FALSE(so3::try_exp(V(0, nan, 0), R));
  EXPECT_TRUE(R.array().isNaN().all());
  EXPECT_FALSE(so3::try_log(reflection, v));
  EXPECT_TRUE(v.array().isNaN().all());
  EXPECT_FALSE(so3::try_to_euler_zyx(M(S(2) * M::Identity()), v));
  EXPECT_FALSE(so3::try_from_euler_zyx<S>(0, std::numeric_limits<S>::infinity(), 0, R));
  EXPECT_FALSE(so3::try_psi_error(M(M::Identity()), reflection, x));
  EXPECT_TRUE(std::isnan(x));
  EXPECT_FALSE(so3::try_attitude_error(M(M::Identity()), M(M::Identity()), S(0), v));
  EXPECT_FALSE(so3::try_angular_velocity_error(M(M::Identity()), M(M::Identity()), V(nan, 0, 0), V(V::Zero()), v));
  EXPECT_FALSE(so3::try_lie_step(M(M::Identity()), V(V::Zero()), nan, R));
  EXPECT_FALSE(so3::try_lie_step(M(M::Identity()), V(std::numeric_limits<S>::max(), 0, 0), S(10), R));
  EXPECT_FALSE(so3::try_right_jacobian_inverse(V(S(2 * kPi), 0, 0), R));
  // Good input: true, and the same numbers as the throwing forms.
  ASSERT_TRUE(so3::try_exp(V(S(0.1), S(2), S(-1)), R));
  EXPECT_EQ(R, so3::exp(V(S(0.1), S(2), S(-1))));
  ASSERT_TRUE(so3::try_attitude_error(R, M(M::Identity()), vpflip::ScalarThresholds<S>::e_R_floor, v));
  EXPECT_EQ(v, so3::attitude_error(R, M(M::Identity())));
}

TEST(So3Float, TryFormsReturnFalseAndNaNWhereTheThrowingFormsThrow) {
  expect_try_forms_refuse_bad_input<float>();
  expect_try_forms_refuse_bad_input<double>();
  // Each refusal above is an InvalidArgument of the throwing form.
  EXPECT_THROW(so3::lie_step(Mat3::Identity(), Vec3(std::numeric_limits<double>::max(), 0, 0), 10.0), InvalidArgument);
  EXPECT_THROW(so3::exp(Vec3f(0, std::numeric_limits<float>::quiet_NaN(), 0)), InvalidArgument);
  EXPECT_THROW(so3::log(Mat3f(Vec3f(1, 1, -1).asDiagonal())), InvalidArgument);
}

TEST(So3Float, FloatStepFunctionsDoNotTouchTheHeap) {
  const Mat3f Rd = so3::exp(Vec3f(0.3f, -0.2f, 2.5f));
  Mat3f R = Mat3f::Identity();
  Vec3f acc = Vec3f::Zero();
  float psi = 0;
  vpflip::support::HeapCounter counter;
  for (int i = 0; i < 100; ++i) {
    Mat3f E, Rn;
    Vec3f e, eo, eu;
    so3::try_exp(Vec3f(0.01f * i, 0.1f, -0.2f), E);
    so3::try_from_euler_zyx<float>(0.1f * i, 0.2f, -0.3f, Rn);
    so3::try_to_euler_zyx(Rn, eu);
    so3::try_psi_error(R, Rd, psi);
    so3::try_attitude_error(R, Rd, vpflip::ScalarThresholds<float>::e_R_floor, e);
    so3::try_angular_velocity_error(R, Rd, Vec3f(1, 2, 3), Vec3f(0, 0, 1), eo);
    so3::try_lie_step(R, Vec3f(1, 2, 3), 1e-3f, Rn);
    R = Rn;
    acc += e + eo + eu + so3::lee_attitude_error(R, Rd) + so3::thrust_direction_zyx(0.1f, 0.2f, 0.3f);
    acc(0) += so3::unwrap_angle(eu(0), 3.0f) + psi + (so3::is_rotation(E) ? 1.0f : 0.0f);
  }
  const std::size_t n = counter.allocations();
  EXPECT_EQ(n, 0u);
  EXPECT_TRUE(acc.allFinite());
}
