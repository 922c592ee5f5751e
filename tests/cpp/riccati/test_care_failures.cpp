// Tests of the CARE solver's failure reports (riccati/care.hpp): invalid input named with its
// quantity and value, ill-posed problems with their reason, the throwing convenience functions.
#include "care_problems.hpp"

#include "numbers.hpp"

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
#include <string>
#include <vector>

namespace {

using namespace vpflip::test_support;  // fixtures and the names they use

using vpflip::test_support::kNaN;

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

TEST(Care, AsymmetricQIsReportedAndIndefiniteQIsSolved) {
  const auto good = paper_attitude_at(Vec3(0.3, 0.2, 0.1), Vec3(1, 0, 0));
  CareSolver s;
  Mat6 q = diag6(1, 1, 1, 1, 1, 1);
  q(0, 1) = 2;  // asymmetric
  EXPECT_EQ(s.solve(good.A, good.B, q, good.R), CareStatus::kQNotSymmetric);
  EXPECT_STREQ(s.report().quantity, "Q");
  EXPECT_DOUBLE_EQ(s.report().value, 2.0);
  EXPECT_EQ(s.report().row, 0);
  EXPECT_EQ(s.report().col, 1);
  // A small negative rate weight: the Hamiltonian keeps its dichotomy, so the stabilizing
  // solution exists; it is checked here independently of the solver's own checks.
  const Mat6 indefinite = diag6(1, 1, 1, -1e-3, 0, 0);
  ASSERT_EQ(s.solve(good.A, good.B, indefinite, good.R), CareStatus::kOk) << s.report().message;
  const Mat6 X = s.X();
  EXPECT_LT(vpflip::care_relative_residual(good.A, good.B, indefinite, good.R, X), 1e-10);
  const Mat6 Ac = good.A - good.B * s.K();
  EXPECT_LT(Eigen::EigenSolver<Mat6>(Ac).eigenvalues().real().maxCoeff(), 0.0);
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
  Mat6 asymmetric = p.Q;
  asymmetric(2, 0) = -2;
  try {
    vpflip::care(p.A, p.B, asymmetric, p.R);
    FAIL() << "asymmetric Q accepted";
  } catch (const vpflip::InvalidArgument& e) {
    EXPECT_NE(message_of(e).find("Q must be symmetric"), std::string::npos) << e.what();
    EXPECT_NE(message_of(e).find("asymmetry 2 at (0, 2)"), std::string::npos) << e.what();
  }
  // An indefinite Q is valid input; this one makes the Hamiltonian's spectrum reach the axis,
  // which is a SolverError with that reason, not a number.
  try {
    vpflip::care(p.A, p.B, diag6(1, 1, -2, 0, 0, 0), p.R);
    FAIL() << "no stabilizing solution, yet a number";
  } catch (const vpflip::SolverError& e) {
    EXPECT_NE(message_of(e).find("imaginary axis"), std::string::npos) << e.what();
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

}  // namespace
