// Tests of the per-step CARE solver (riccati.hpp, eqs. 26-27).
#include <vpflip/support/heap_counter.hpp>

#include <gtest/gtest.h>
#include <vpflip/errors.hpp>
#include <vpflip/model.hpp>
#include <vpflip/params.hpp>
#include <vpflip/riccati.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {

using vpflip::CareMethod;
using vpflip::CareOptions;
using vpflip::CareSolver;
using vpflip::CareStatus;
using vpflip::Mat3;
using vpflip::Mat36;
using vpflip::Mat6;
using vpflip::Mat63;
using vpflip::Vec3;
using vpflip::Vec6;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Problem {
  Mat6 A;
  Mat63 B;
  Mat6 Q;
  Mat3 R;
};

using MatL = Eigen::Matrix<long double, 6, 6>;

// Relative residual of eq. 27 in long double, independent of the solver's own evaluation:
// ||A^T X + X A - X G X + Q|| / (||A^T X|| + ||X A|| + ||X G X|| + ||Q||).
double residual_long_double(const Problem& p, const Mat6& X) {
  const MatL A = p.A.cast<long double>();
  const Eigen::Matrix<long double, 6, 3> B = p.B.cast<long double>();
  const MatL Q = p.Q.cast<long double>();
  const Eigen::Matrix<long double, 3, 3> R = p.R.cast<long double>();
  const MatL Xl = X.cast<long double>();
  const MatL G = B * R.inverse() * B.transpose();
  const MatL AtX = A.transpose() * Xl;
  const MatL XA = Xl * A;
  const MatL XGX = Xl * G * Xl;
  const MatL Res = AtX + XA - XGX + Q;
  return static_cast<double>(Res.norm() / (AtX.norm() + XA.norm() + XGX.norm() + Q.norm()));
}

double max_closed_loop_real_part(const Problem& p, const Mat36& K) {
  const Mat6 Ac = p.A - p.B * K;
  return Eigen::EigenSolver<Mat6>(Ac, false).eigenvalues().real().maxCoeff();
}

double min_eigenvalue(const Mat6& X) {
  return Eigen::SelfAdjointEigenSolver<Mat6>(X, Eigen::EigenvaluesOnly).eigenvalues()(0);
}

double rel_diff(const Mat6& a, const Mat6& b) { return (a - b).norm() / b.norm(); }

Mat6 diag6(double a, double b, double c, double d, double e, double f) {
  return (Vec6() << a, b, c, d, e, f).finished().asDiagonal();
}

// Attitude SDC systems of eq. 23 at random attitudes and rates (|theta| <= 1.3 rad keeps away
// from the Euler singularity), with diagonal weights whose entries are log-uniform in
// [1e-2, 1e4]; every fourth system uses the paper's Q_o = diag(1,1,1,0,0,0).
std::vector<Problem> random_attitude_problems(int n, unsigned seed) {
  const auto params = vpflip::QuadrotorParams::paper();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), pitch(-1.3, 1.3), rate(-10, 10),
      logw(-2, 4);
  std::vector<Problem> out;
  out.reserve(n);
  for (int i = 0; i < n; ++i) {
    const Vec3 euler(angle(rng), pitch(rng), angle(rng));
    const Vec3 rates(rate(rng), rate(rng), rate(rng));
    const auto sdc = vpflip::attitude_sdc(params, euler, rates);
    Problem p{sdc.A, sdc.B, Mat6::Zero(), Mat3::Zero()};
    for (int k = 0; k < 6; ++k) p.Q(k, k) = std::pow(10.0, logw(rng));
    if (i % 4 == 0) p.Q = diag6(1, 1, 1, 0, 0, 0);
    if (i % 4 == 1) p.Q.bottomRightCorner<3, 3>().setZero();
    for (int k = 0; k < 3; ++k) p.R(k, k) = std::pow(10.0, logw(rng));
    out.push_back(p);
  }
  return out;
}

// A 1 s roll flip at 1 kHz (eq. 23 along phi = pi (3t^2 - 2t^3)): consecutive control steps.
std::vector<Problem> flip_sequence(int n) {
  const auto params = vpflip::QuadrotorParams::paper();
  std::vector<Problem> out;
  for (int k = 0; k < n; ++k) {
    const double t = k / double(n);
    const Vec3 euler(M_PI * (3 * t * t - 2 * t * t * t), 0.1 * std::sin(M_PI * t), 0.2 * t);
    const Vec3 rates(M_PI * (6 * t - 6 * t * t), 0.1 * M_PI * std::cos(M_PI * t), 0.2);
    const auto sdc = vpflip::attitude_sdc(params, euler, rates);
    out.push_back({sdc.A, sdc.B, diag6(1, 1, 1, 0, 0, 0), Mat3::Identity()});
  }
  return out;
}

Problem paper_attitude_at(const Vec3& euler, const Vec3& rates) {
  const auto sdc = vpflip::attitude_sdc(vpflip::QuadrotorParams::paper(), euler, rates);
  return {sdc.A, sdc.B, diag6(1, 1, 1, 0, 0, 0), Mat3::Identity()};
}

CareOptions with_method(CareMethod m) {
  CareOptions o;
  o.method = m;
  return o;
}

// ---------------------------------------------------------------------------------------------

TEST(Care, DoubleIntegratorsMatchClosedForm) {
  // Three double integrators x'' = u (A = [[0, I], [0, 0]], B = [0; I]), Q = I, R = I:
  // X = [[sqrt3 I, I], [I, sqrt3 I]], K = [I, sqrt3 I].
  Mat6 A = Mat6::Zero();
  A.topRightCorner<3, 3>().setIdentity();
  Mat63 B = Mat63::Zero();
  B.bottomRows<3>().setIdentity();
  const double s3 = std::sqrt(3.0);
  Mat6 Xexact;
  Xexact << s3 * Mat3::Identity(), Mat3::Identity(), Mat3::Identity(), s3 * Mat3::Identity();
  Mat36 Kexact;
  Kexact << Mat3::Identity(), s3 * Mat3::Identity();
  for (CareMethod m : {CareMethod::kSign, CareMethod::kDoubling, CareMethod::kAuto}) {
    CareSolver s(with_method(m));
    ASSERT_EQ(s.solve(A, B, Mat6::Identity(), Mat3::Identity()), CareStatus::kOk)
        << vpflip::to_string(m) << ": " << s.report().message;
    EXPECT_LT((s.X() - Xexact).norm(), 1e-13) << vpflip::to_string(m);
    EXPECT_LT((s.K() - Kexact).norm(), 1e-13) << vpflip::to_string(m);
    EXPECT_EQ(s.report().method, m == CareMethod::kAuto ? CareOptions().primary : m);
  }
}

TEST(Care, TranslationPairMatchesPerAxisClosedForm) {
  // Eq. 22 decouples into three axes x'' = -a x' + b u, a = D_i/m, with Q = diag(q1 I, q2 I),
  // R = r I. Per axis, with c = b^2 / r: x2 = sqrt(q1 r) / b, x3 = (-a + sqrt(a^2 + c (2 x2 +
  // q2))) / c, x1 = a x2 + c x2 x3.
  const auto params = vpflip::QuadrotorParams::paper();
  for (auto input : {vpflip::TranslationInputReading::kAcceleration,
                     vpflip::TranslationInputReading::kPaperMass}) {
    const auto sdc = vpflip::translation_sdc(params, vpflip::TranslationDragReading::kMinusDOverM,
                                             input);
    for (double q1 : {1e-2, 5.0, 1e4}) {
      for (double r : {1e-2, 1.0, 1e4}) {
        const double q2 = 5.0;
        const Mat6 Q = diag6(q1, q1, q1, q2, q2, q2);
        const Mat3 R = r * Mat3::Identity();
        const Mat6 X = vpflip::care(sdc.A, sdc.B, Q, R);
        const double b = sdc.B(3, 0);
        for (int i = 0; i < 3; ++i) {
          const double a = -sdc.A(3 + i, 3 + i);
          const double c = b * b / r;
          const double x2 = std::sqrt(q1 * r) / b;
          const double x3 = (-a + std::sqrt(a * a + c * (2 * x2 + q2))) / c;
          const double x1 = a * x2 + c * x2 * x3;
          EXPECT_NEAR(X(i, i), x1, 1e-10 * x1) << "q1=" << q1 << " r=" << r;
          EXPECT_NEAR(X(i, 3 + i), x2, 1e-10 * x2);
          EXPECT_NEAR(X(3 + i, 3 + i), x3, 1e-10 * x3);
        }
        EXPECT_LT((X - X.transpose()).norm(), 1e-14 * X.norm());
      }
    }
  }
}

TEST(Care, RandomAttitudeSystemsHaveSmallResidualAndStabilize) {
  const auto problems = random_attitude_problems(1200, 20240601u);
  CareSolver sign(with_method(CareMethod::kSign));
  CareSolver sda(with_method(CareMethod::kDoubling));
  double worst_residual = 0.0, worst_sign_vs_sda = 0.0, worst_margin = -1.0;
  int failures = 0;
  for (const auto& p : problems) {
    const CareStatus s1 = sign.solve(p.A, p.B, p.Q, p.R);
    const CareStatus s2 = sda.solve(p.A, p.B, p.Q, p.R);
    if (s1 != CareStatus::kOk || s2 != CareStatus::kOk) {
      ++failures;
      continue;
    }
    worst_residual = std::max({worst_residual, residual_long_double(p, sign.X()),
                               residual_long_double(p, sda.X())});
    worst_sign_vs_sda = std::max(worst_sign_vs_sda, rel_diff(sda.X(), sign.X()));
    worst_margin = std::max(worst_margin, max_closed_loop_real_part(p, sign.K()));
    EXPECT_GE(min_eigenvalue(sign.X()), -1e-12 * sign.X().norm());
    EXPECT_LT((sign.K() - p.R.inverse() * p.B.transpose() * sign.X()).norm(),
              1e-12 * sign.K().norm());
  }
  EXPECT_EQ(failures, 0);
  EXPECT_LE(worst_residual, 1e-9);
  EXPECT_LE(worst_sign_vs_sda, 1e-8);
  EXPECT_LT(worst_margin, 0.0);
  RecordProperty("worst_residual", std::to_string(worst_residual));
  RecordProperty("worst_sign_vs_doubling", std::to_string(worst_sign_vs_sda));
  std::printf("1200 random attitude systems: worst residual %.3g, sign vs doubling %.3g\n",
              worst_residual, worst_sign_vs_sda);
}

TEST(Care, ReportedResidualMatchesIndependentEvaluation) {
  const auto problems = random_attitude_problems(50, 7u);
  CareSolver s;
  for (const auto& p : problems) {
    ASSERT_EQ(s.solve(p.A, p.B, p.Q, p.R), CareStatus::kOk);
    const double r = vpflip::care_relative_residual(p.A, p.B, p.Q, p.R, s.X());
    EXPECT_LE(s.report().residual, 1e-10);
    EXPECT_NEAR(s.report().residual, r, 1e-12);
  }
}

TEST(Care, WarmNewtonKleinmanAgreesWithColdSolveAlongAFlip) {
  const auto seq = flip_sequence(1000);
  CareSolver warm;  // kAuto: warm Newton-Kleinman after the first step
  CareSolver cold(with_method(CareMethod::kSign));
  double worst = 0.0;
  int warm_steps = 0, fallbacks = 0, max_steps = 0, factorizations = 0;
  for (std::size_t k = 0; k < seq.size(); ++k) {
    const auto& p = seq[k];
    ASSERT_EQ(warm.solve(p.A, p.B, p.Q, p.R), CareStatus::kOk) << "step " << k;
    ASSERT_EQ(cold.solve(p.A, p.B, p.Q, p.R), CareStatus::kOk) << "step " << k;
    worst = std::max(worst, rel_diff(warm.X(), cold.X()));
    if (k > 0) {
      EXPECT_EQ(warm.report().method, CareMethod::kNewtonKleinman) << "step " << k;
      warm_steps += warm.report().warm_started ? 1 : 0;
      fallbacks += warm.report().fell_back ? 1 : 0;
      max_steps = std::max(max_steps, warm.report().iterations);
      factorizations += warm.report().factorizations;
    }
    EXPECT_LE(residual_long_double(p, warm.X()), 1e-12) << "step " << k;
  }
  EXPECT_LE(worst, 1e-11);
  EXPECT_EQ(warm_steps, 999);
  EXPECT_EQ(fallbacks, 0);
  // The fast path: a few chord/Newton steps, and a fresh Lyapunov factorization on a minority
  // of the steps only.
  EXPECT_LE(max_steps, 4);
  EXPECT_LT(factorizations, 500);
}

TEST(Care, PlainNewtonKleinmanWithoutReuseGivesTheSameSolutions) {
  const auto seq = flip_sequence(200);
  CareOptions o;
  o.reuse_factorization = false;
  o.extrapolate_warm_start = false;
  CareSolver plain(o);
  CareSolver fast;
  for (std::size_t k = 0; k < seq.size(); ++k) {
    const auto& p = seq[k];
    ASSERT_EQ(plain.solve(p.A, p.B, p.Q, p.R), CareStatus::kOk);
    ASSERT_EQ(fast.solve(p.A, p.B, p.Q, p.R), CareStatus::kOk);
    EXPECT_LE(rel_diff(fast.X(), plain.X()), 1e-11) << "step " << k;
    if (k > 0) {
      // Without reuse every Newton step factors the Lyapunov operator afresh.
      EXPECT_EQ(plain.report().factorizations, plain.report().iterations) << "step " << k;
      EXPECT_GE(plain.report().iterations, 1);
    }
  }
}

TEST(Care, ColdFallsBackToTheOtherMethodWhenThePrimaryFails) {
  const auto p = paper_attitude_at(Vec3(1.2, 0.1, 0.3), Vec3(4.0, 0.3, -0.2));
  CareOptions o;
  o.primary = CareMethod::kDoubling;
  o.max_doubling_iterations = 1;  // cannot converge in one doubling step
  CareSolver s(o);
  ASSERT_EQ(s.solve(p.A, p.B, p.Q, p.R), CareStatus::kOk) << s.report().message;
  EXPECT_TRUE(s.report().fell_back);
  EXPECT_EQ(s.report().first_failure, CareStatus::kNoConvergence);
  EXPECT_EQ(s.report().method, CareMethod::kSign);
  EXPECT_LE(residual_long_double(p, s.X()), 1e-12);
}

TEST(Care, NewtonKleinmanMethodNeedsAWarmStart) {
  const auto p = paper_attitude_at(Vec3(0.3, 0.2, 0.1), Vec3(1, 0, 0));
  CareSolver nk(with_method(CareMethod::kNewtonKleinman));
  EXPECT_EQ(nk.solve(p.A, p.B, p.Q, p.R), CareStatus::kNoWarmStart);
  EXPECT_FALSE(nk.has_solution());
  // Once primed by a solve under another method it runs warm and agrees with the cold solution.
  CareOptions o = nk.options();
  o.method = CareMethod::kSign;
  nk.set_options(o);
  ASSERT_EQ(nk.solve(p.A, p.B, p.Q, p.R), CareStatus::kOk);
  const Mat6 Xcold = nk.X();
  o.method = CareMethod::kNewtonKleinman;
  nk.set_options(o);
  const auto q = paper_attitude_at(Vec3(0.31, 0.2, 0.1), Vec3(1.05, 0, 0));
  ASSERT_EQ(nk.solve(q.A, q.B, q.Q, q.R), CareStatus::kOk) << nk.report().message;
  EXPECT_TRUE(nk.report().warm_started);
  EXPECT_EQ(nk.report().method, CareMethod::kNewtonKleinman);
  EXPECT_LE(rel_diff(nk.X(), vpflip::care(q.A, q.B, q.Q, q.R)), 1e-11);
  EXPECT_GT(rel_diff(nk.X(), Xcold), 1e-6);  // it did move to the new problem
}

TEST(Care, NonStabilizingWarmStartFallsBackToColdMethod) {
  // X of the unstable-plant problem below does not stabilize a plant whose drift flips sign
  // and grows: A2 = -A1 + 10 I has all eigenvalues at Re >= 10 - |eig(A1)|.
  Problem p1 = paper_attitude_at(Vec3(0.2, 0.1, 0), Vec3(0, 0, 0));
  CareSolver s;
  ASSERT_EQ(s.solve(p1.A, p1.B, p1.Q, p1.R), CareStatus::kOk);
  Problem p2 = p1;
  p2.A = -p1.A + 50.0 * Mat6::Identity();
  ASSERT_EQ(s.solve(p2.A, p2.B, p2.Q, p2.R), CareStatus::kOk) << s.report().message;
  EXPECT_TRUE(s.report().warm_started);
  EXPECT_TRUE(s.report().fell_back);
  EXPECT_EQ(s.report().first_failure, CareStatus::kWarmStartNotStabilizing);
  EXPECT_EQ(s.report().method, CareOptions().primary);
  EXPECT_LT(max_closed_loop_real_part(p2, s.K()), 0.0);
  EXPECT_LE(residual_long_double(p2, s.X()), 1e-12);
}

// --- failures ------------------------------------------------------------------------------

TEST(Care, NaNInputIsReportedWithTheQuantity) {
  const auto good = paper_attitude_at(Vec3(0.3, 0.2, 0.1), Vec3(1, 0, 0));
  CareSolver s;
  ASSERT_EQ(s.solve(good.A, good.B, good.Q, good.R), CareStatus::kOk);
  const Mat6 Xgood = s.X();
  const Mat36 Kgood = s.K();
  const char* names[4] = {"A", "B", "Q", "R"};
  for (int which = 0; which < 4; ++which) {
    Problem p = good;
    if (which == 0) p.A(2, 4) = kNaN;
    if (which == 1) p.B(4, 1) = std::numeric_limits<double>::infinity();
    if (which == 2) p.Q(3, 3) = kNaN;
    if (which == 3) p.R(1, 1) = kNaN;
    EXPECT_EQ(s.solve(p.A, p.B, p.Q, p.R), CareStatus::kNonFiniteInput) << names[which];
    EXPECT_STREQ(s.report().quantity, names[which]);
    EXPECT_FALSE(s.ok());
    // The last good solution is kept for the controller.
    EXPECT_TRUE(s.has_solution());
    EXPECT_EQ(s.X(), Xgood);
    EXPECT_EQ(s.K(), Kgood);
  }
  EXPECT_EQ(s.report().row, 1);
  EXPECT_EQ(s.report().col, 1);
}

TEST(Care, NonPositiveDefiniteRIsReported) {
  const auto good = paper_attitude_at(Vec3(0.3, 0.2, 0.1), Vec3(1, 0, 0));
  CareSolver s;
  for (const Mat3& R : {Mat3(Vec3(1, 0, 1).asDiagonal()), Mat3(Vec3(1, -2, 1).asDiagonal()),
                        Mat3(Mat3::Zero())}) {
    EXPECT_EQ(s.solve(good.A, good.B, good.Q, R), CareStatus::kRNotPositiveDefinite);
    EXPECT_STREQ(s.report().quantity, "R");
  }
  Mat3 asym = Mat3::Identity();
  asym(0, 2) = 0.5;
  EXPECT_EQ(s.solve(good.A, good.B, good.Q, asym), CareStatus::kRNotPositiveDefinite);
  EXPECT_DOUBLE_EQ(s.report().value, 0.5);
  EXPECT_FALSE(s.has_solution());
}

TEST(Care, IndefiniteOrAsymmetricQIsReported) {
  const auto good = paper_attitude_at(Vec3(0.3, 0.2, 0.1), Vec3(1, 0, 0));
  CareSolver s;
  EXPECT_EQ(s.solve(good.A, good.B, diag6(1, 1, 1, -1e-3, 0, 0), good.R),
            CareStatus::kQNotPositiveSemidefinite);
  EXPECT_NEAR(s.report().value, -1e-3, 1e-12);
  Mat6 q = diag6(1, 1, 1, 1, 1, 1);
  q(0, 1) = 2;  // symmetric but indefinite once q(1,0) = 2 too
  q(1, 0) = 2;
  EXPECT_EQ(s.solve(good.A, good.B, q, good.R), CareStatus::kQNotPositiveSemidefinite);
  q(1, 0) = 0;  // asymmetric
  EXPECT_EQ(s.solve(good.A, good.B, q, good.R), CareStatus::kQNotPositiveSemidefinite);
  // Rank-deficient PSD is fine (the paper's own Q_o).
  EXPECT_EQ(s.solve(good.A, good.B, diag6(1, 1, 1, 0, 0, 0), good.R), CareStatus::kOk);
}

TEST(Care, UnstableUncontrollableModeIsNotStabilizable) {
  // The yaw channel loses its input and gets an unstable drift: eigenvalue +2 with B = 0 there.
  Problem p = paper_attitude_at(Vec3(0.3, 0.2, 0.1), Vec3(1, 0.5, 0));
  p.B.row(5).setZero();
  p.B.row(2).setZero();
  p.A.row(5).setZero();
  p.A.col(5).setZero();
  p.A.row(2).setZero();
  p.A.col(2).setZero();
  p.A(5, 5) = 2.0;
  p.Q = Mat6::Identity();
  for (CareMethod m : {CareMethod::kAuto, CareMethod::kSign, CareMethod::kDoubling}) {
    CareSolver s(with_method(m));
    EXPECT_EQ(s.solve(p.A, p.B, p.Q, p.R), CareStatus::kNotStabilizable)
        << vpflip::to_string(m) << ": " << s.report().message;
    EXPECT_FALSE(s.has_solution());
  }
}

TEST(Care, UncontrollableIntegratorIsNotStabilizable) {
  // Attitude at rest with the yaw torque column removed: yaw is a double integrator (eigenvalue
  // 0) with no input, so no gain can stabilize it.
  Problem p = paper_attitude_at(Vec3(0, 0, 0), Vec3(0, 0, 0));
  p.B.col(2).setZero();
  CareSolver s;
  EXPECT_EQ(s.solve(p.A, p.B, p.Q, p.R), CareStatus::kNotStabilizable) << s.report().message;
  EXPECT_THROW(vpflip::care(p.A, p.B, p.Q, p.R), vpflip::SolverError);
}

TEST(Care, UnweightedUndampedOscillatorsGiveImaginaryAxisHamiltonianEigenvalues) {
  // Three undamped oscillators x'' = -w^2 x + u, controllable, with Q = 0: the Hamiltonian has
  // eigenvalues +-i w, and X = 0 (A - B K = A) is the only PSD solution, not stabilizing.
  Mat6 A = Mat6::Zero();
  Mat63 B = Mat63::Zero();
  const double w[3] = {1.0, 2.5, 7.0};
  for (int i = 0; i < 3; ++i) {
    A(2 * i, 2 * i + 1) = 1.0;
    A(2 * i + 1, 2 * i) = -w[i] * w[i];
    B(2 * i + 1, i) = 1.0;
  }
  for (CareMethod m : {CareMethod::kAuto, CareMethod::kSign, CareMethod::kDoubling}) {
    CareSolver s(with_method(m));
    EXPECT_EQ(s.solve(A, B, Mat6::Zero(), Mat3::Identity()),
              CareStatus::kImaginaryAxisEigenvalues)
        << vpflip::to_string(m) << ": " << s.report().message;
  }
  // Weighting one oscillator is not enough: the other two stay on the axis.
  CareSolver s;
  EXPECT_EQ(s.solve(A, B, diag6(1, 1, 0, 0, 0, 0), Mat3::Identity()),
            CareStatus::kImaginaryAxisEigenvalues);
  // Weighting all three makes the problem well posed.
  EXPECT_EQ(s.solve(A, B, diag6(1, 0, 1, 0, 1, 0), Mat3::Identity()), CareStatus::kOk);
}

TEST(Care, UnweightedAttitudeAtRestHasNoStabilizingSolution) {
  // Eq. 23 at rest (C = 0) is a triple double integrator; with Q = 0 the Hamiltonian
  // eigenvalues are all 0. Also after a good warm start: Newton-Kleinman must not accept the
  // slowly converging, barely stable iterates.
  Problem p = paper_attitude_at(Vec3(0, 0, 0), Vec3(0, 0, 0));
  CareSolver s;
  ASSERT_EQ(s.solve(p.A, p.B, p.Q, p.R), CareStatus::kOk);
  const Mat6 Xgood = s.X();
  EXPECT_EQ(s.solve(p.A, p.B, Mat6::Zero(), p.R), CareStatus::kImaginaryAxisEigenvalues)
      << s.report().message;
  EXPECT_TRUE(s.report().warm_started);
  EXPECT_EQ(s.X(), Xgood);
  // Yaw alone unweighted: still on the axis.
  EXPECT_EQ(s.solve(p.A, p.B, diag6(1, 1, 0, 0, 0, 0), p.R),
            CareStatus::kImaginaryAxisEigenvalues)
      << s.report().message;
  CareSolver cold;
  EXPECT_EQ(cold.solve(p.A, p.B, diag6(1, 1, 0, 0, 0, 0), p.R),
            CareStatus::kImaginaryAxisEigenvalues)
      << cold.report().message;
}

// --- the throwing convenience function -------------------------------------------------------

std::string message_of(const std::exception& e) { return e.what(); }

TEST(Care, ConvenienceFunctionThrowsInvalidArgumentNamingTheQuantity) {
  const auto p = paper_attitude_at(Vec3(0.3, 0.2, 0.1), Vec3(1, 0, 0));
  Mat6 A = p.A;
  A(1, 2) = kNaN;
  try {
    vpflip::care(A, p.B, p.Q, p.R);
    FAIL() << "NaN accepted";
  } catch (const vpflip::InvalidArgument& e) {
    EXPECT_NE(message_of(e).find("A must be finite"), std::string::npos) << e.what();
    EXPECT_NE(message_of(e).find("nan"), std::string::npos) << e.what();
    EXPECT_NE(message_of(e).find("(1, 2)"), std::string::npos) << e.what();
  }
  try {
    vpflip::care(p.A, p.B, p.Q, Mat3(Vec3(1, -3, 1).asDiagonal()));
    FAIL() << "indefinite R accepted";
  } catch (const vpflip::InvalidArgument& e) {
    EXPECT_NE(message_of(e).find("R must be symmetric positive definite"), std::string::npos)
        << e.what();
    EXPECT_NE(message_of(e).find("-3"), std::string::npos) << e.what();
  }
  try {
    vpflip::care(p.A, p.B, diag6(1, 1, -2, 0, 0, 0), p.R);
    FAIL() << "indefinite Q accepted";
  } catch (const vpflip::InvalidArgument& e) {
    EXPECT_NE(message_of(e).find("Q must be symmetric positive semidefinite"), std::string::npos)
        << e.what();
    EXPECT_NE(message_of(e).find("-2"), std::string::npos) << e.what();
  }
}

TEST(Care, ConvenienceFunctionThrowsSolverErrorWithTheReason) {
  Mat6 A = Mat6::Zero();
  Mat63 B = Mat63::Zero();
  A(0, 1) = 1;
  A(1, 0) = -4;
  B(1, 0) = 1;
  A(2, 2) = 1;  // unstable, and B has no entry in rows 2..5
  try {
    vpflip::care(A, B, Mat6::Identity(), Mat3::Identity());
    FAIL() << "non-stabilizable pair accepted";
  } catch (const vpflip::SolverError& e) {
    EXPECT_NE(message_of(e).find("not stabilizable"), std::string::npos) << e.what();
  }
  // A = -I is stable, so one input is enough (stabilizable); care_solve also returns the gain.
  const auto sol = vpflip::care_solve(-Mat6::Identity(), B, Mat6::Identity(), Mat3::Identity());
  EXPECT_EQ(sol.report.status, CareStatus::kOk);
  EXPECT_LT((sol.K - B.transpose() * sol.X).norm(), 1e-14 * sol.K.norm());  // R = I
}

TEST(Care, OptionsAreValidated) {
  CareOptions o;
  o.residual_tolerance = 0.0;
  EXPECT_THROW(CareSolver{o}, vpflip::InvalidArgument);
  o = CareOptions();
  o.primary = CareMethod::kNewtonKleinman;
  EXPECT_THROW(CareSolver{o}, vpflip::InvalidArgument);
  o = CareOptions();
  o.max_newton_steps = 0;
  EXPECT_THROW(CareSolver{o}, vpflip::InvalidArgument);
  o = CareOptions();
  o.stability_margin = kNaN;
  EXPECT_THROW(CareSolver{o}, vpflip::InvalidArgument);
}

TEST(Care, StatusTextIsStaticAndDistinct) {
  std::vector<std::string> seen;
  for (int i = 0; i <= static_cast<int>(CareStatus::kNotStabilizing); ++i) {
    const std::string t = vpflip::to_string(static_cast<CareStatus>(i));
    EXPECT_FALSE(t.empty());
    EXPECT_EQ(std::find(seen.begin(), seen.end(), t), seen.end()) << t;
    seen.push_back(t);
  }
  EXPECT_TRUE(vpflip::is_input_error(CareStatus::kNonFiniteInput));
  EXPECT_FALSE(vpflip::is_input_error(CareStatus::kNotStabilizable));
}

// --- zero heap allocation ------------------------------------------------------------------

TEST(Care, SolveNeverAllocates) {
  // Everything is prepared before the counter starts: problems, solvers, failure cases.
  const auto random = random_attitude_problems(100, 99u);
  const auto seq = flip_sequence(300);
  Problem nan_case = seq[10];
  nan_case.A(0, 3) = kNaN;
  Problem bad_r = seq[10];
  bad_r.R(2, 2) = -1;
  Problem bad_q = seq[10];
  bad_q.Q(0, 0) = -1;
  Problem not_stabilizable = paper_attitude_at(Vec3(0, 0, 0), Vec3(0, 0, 0));
  not_stabilizable.B.col(2).setZero();
  Problem axis = paper_attitude_at(Vec3(0, 0, 0), Vec3(0, 0, 0));
  axis.Q.setZero();
  Problem far = seq[10];
  far.A = -seq[10].A + 50.0 * Mat6::Identity();
  CareSolver autos, sign(with_method(CareMethod::kSign)),
      sda(with_method(CareMethod::kDoubling)), nk(with_method(CareMethod::kNewtonKleinman));
  {
    // Newton-Kleinman alone needs a first solution to start from.
    CareOptions o = nk.options();
    o.method = CareMethod::kSign;
    nk.set_options(o);
    ASSERT_EQ(nk.solve(seq[0].A, seq[0].B, seq[0].Q, seq[0].R), CareStatus::kOk);
    o.method = CareMethod::kNewtonKleinman;
    nk.set_options(o);
  }
  int ok = 0, failed = 0;

  vpflip::support::HeapCounter counter;
  for (const auto& p : random) {
    autos.reset();
    ok += autos.solve(p.A, p.B, p.Q, p.R) == CareStatus::kOk;  // cold
    ok += sign.solve(p.A, p.B, p.Q, p.R) == CareStatus::kOk;
    ok += sda.solve(p.A, p.B, p.Q, p.R) == CareStatus::kOk;
  }
  for (const auto& p : seq) {
    ok += autos.solve(p.A, p.B, p.Q, p.R) == CareStatus::kOk;  // warm
    ok += nk.solve(p.A, p.B, p.Q, p.R) == CareStatus::kOk;
  }
  const Problem* cases[] = {&nan_case, &bad_r, &bad_q, &not_stabilizable, &axis, &far, &seq[11]};
  for (const Problem* p : cases) {
    for (CareSolver* s : {&autos, &sign, &sda, &nk}) {
      failed += s->solve(p->A, p->B, p->Q, p->R) != CareStatus::kOk;
    }
  }
  const std::size_t allocations = counter.allocations();

  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(ok, 3 * 100 + 2 * 300);
  EXPECT_GE(failed, 5 * 4);
}

}  // namespace
