// Tests of the dynamic-size CARE solver (CareSolverDynamic, riccati/care.hpp): any n <= 12 states
// and 1 <= m <= n inputs, indefinite Q, shapes checked, the same answer as the fixed-size solver
// on the controllers' problem, and closed forms (the scalar CARE, CAREX examples 1 and 2).
#include "care_problems.hpp"

#include <gtest/gtest.h>
#include <vpflip/errors.hpp>
#include <vpflip/support/heap_counter.hpp>
#include <vpflip/riccati.hpp>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

namespace {

using namespace vpflip::test_support;  // fixtures and the names they use
using Eigen::MatrixXd;
using vpflip::CareSolverDynamic;
using vpflip::kCareMaxStates;

double max_real_eig(const MatrixXd& M) {
  return Eigen::EigenSolver<MatrixXd>(M).eigenvalues().real().maxCoeff();
}

// The stabilizing X of the scalar CARE 2 a x - b^2 x^2 / r + q = 0: x = r (a + s) / b^2 with
// s = sqrt(a^2 + b^2 q / r) (closed loop a - b^2 x / r = -s).
double scalar_care(double a, double b, double q, double r) {
  return r * (a + std::sqrt(a * a + b * b * q / r)) / (b * b);
}

MatrixXd scalar(double v) { return MatrixXd::Constant(1, 1, v); }

TEST(CareDynamic, ScalarCareMatchesTheClosedFormForEverySignOfAAndQ) {
  for (const double a : {-3.0, -0.1, 0.0, 0.5, 4.0}) {
    for (const double q : {2.0, 0.3, 0.0, -0.04}) {
      const double b = 1.5, r = 0.7;
      if (a * a + b * b * q / r <= 0.0) continue;  // no real root: the next test
      CareSolverDynamic s(1, 1);
      ASSERT_EQ(s.solve(scalar(a), scalar(b), scalar(q), scalar(r)), CareStatus::kOk)
          << "a " << a << " q " << q << ": " << s.report().message;
      EXPECT_NEAR(s.X()(0, 0), scalar_care(a, b, q, r), 1e-12 * (1 + std::abs(s.X()(0, 0))))
          << "a " << a << " q " << q;
    }
  }
}

TEST(CareDynamic, ScalarCareWithoutRealRootIsImaginaryAxis) {
  // a^2 + b^2 q / r < 0: the Hamiltonian's eigenvalues +-sqrt(a^2 + b^2 q / r) are imaginary.
  CareSolverDynamic s(1, 1);
  EXPECT_EQ(s.solve(scalar(1.0), scalar(1.0), scalar(-2.0), scalar(1.0)),
            CareStatus::kImaginaryAxisEigenvalues);
  EXPECT_FALSE(s.has_solution());
}

TEST(CareDynamic, IndefiniteQGivesTheIndefiniteStabilizingSolution) {
  // Two decoupled scalar problems: a = -1, q = -1/2 gives x = -1 + sqrt(1/2) < 0, a = -1, q = 1
  // gives x = -1 + sqrt(2) > 0.
  const MatrixXd A = -MatrixXd::Identity(2, 2);
  const MatrixXd B = MatrixXd::Identity(2, 2);
  MatrixXd Q = MatrixXd::Zero(2, 2);
  Q(0, 0) = -0.5;
  Q(1, 1) = 1.0;
  CareSolverDynamic s(2, 2);
  ASSERT_EQ(s.solve(A, B, Q, MatrixXd::Identity(2, 2)), CareStatus::kOk) << s.report().message;
  EXPECT_NEAR(s.X()(0, 0), -1.0 + std::sqrt(0.5), 1e-13);
  EXPECT_NEAR(s.X()(1, 1), -1.0 + std::sqrt(2.0), 1e-13);
  EXPECT_NEAR(s.X()(0, 1), 0.0, 1e-13);
}

TEST(CareDynamic, CarexExamplesOneAndTwoMatchTheirClosedForms) {
  // Benner, Laub & Mehrmann (1995), CAREX 1 (Laub 1979, ex. 1): X = [[2, 1], [1, 2]].
  MatrixXd A(2, 2), B(2, 1), Q(2, 2);
  A << 0, 1, 0, 0;
  B << 0, 1;
  Q << 1, 0, 0, 2;
  auto sol = vpflip::care_solve(A, B, Q, scalar(1.0));
  MatrixXd X1(2, 2);
  X1 << 2, 1, 1, 2;
  EXPECT_LT((sol.X - X1).norm(), 1e-13);
  // CAREX 2 (Laub 1979, ex. 2): X = (1 + sqrt 2) [[9, 6], [6, 4]].
  A << 4, 3, -4.5, -3.5;
  B << 1, -1;
  Q << 9, 6, 6, 4;
  sol = vpflip::care_solve(A, B, Q, scalar(1.0));
  EXPECT_LT((sol.X - (1 + std::sqrt(2.0)) * Q).norm(), 1e-12 * Q.norm());
}

TEST(CareDynamic, NearlyUncontrollableCarex7IsRefusedAfterASingularIterationNeverANumber) {
  // CAREX 7 at eps = 1e-8: B = [1e-8; 0] leaves the unstable mode +1 within 3e-9 (relative) of
  // uncontrollable and X ~ 2e16. The doubling iteration meets a singular matrix, the sign
  // method's extraction of X too; the diagnosis calls the pair not stabilizable at its 1e-7
  // tolerance. (SciPy, which balances the Hamiltonian first, solves it: tests/python/
  // test_care_carex.py lists it as vpflip's one refusal of a case SciPy solves.)
  MatrixXd A = MatrixXd::Zero(2, 2), B(2, 1);
  A(0, 0) = 1.0;
  A(1, 1) = -2.0;
  B << 1e-8, 0.0;
  CareSolverDynamic s(2, 1);
  EXPECT_EQ(s.solve(A, B, MatrixXd::Ones(2, 2), scalar(1.0)), CareStatus::kNotStabilizable);
  EXPECT_TRUE(s.report().fell_back);
  EXPECT_EQ(s.report().first_failure, CareStatus::kSingularIteration);
  EXPECT_FALSE(s.has_solution());
  EXPECT_TRUE(s.X().allFinite());
}

TEST(CareDynamic, ControllersProblemGivesTheFixedSizeSolution) {
  for (const auto& p : {paper_attitude_at(Vec3(0.3, 0.2, 0.1), Vec3(1, 0, 0)),
                        paper_attitude_at(Vec3(1.2, -0.4, 0.3), Vec3(4, -2, 1))}) {
    CareSolver fixed;
    CareSolverDynamic dynamic(6, 3);
    ASSERT_EQ(fixed.solve(p.A, p.B, p.Q, p.R), CareStatus::kOk);
    ASSERT_EQ(dynamic.solve(p.A, p.B, p.Q, p.R), CareStatus::kOk);
    EXPECT_LT((dynamic.X() - fixed.X()).norm(), 1e-11 * fixed.X().norm());
    EXPECT_LT((dynamic.K() - fixed.K()).norm(), 1e-11 * fixed.K().norm());
  }
}

TEST(CareDynamic, RandomSystemsOfEverySizeAreSolvedAndStabilized) {
  std::mt19937 rng(20261219);
  std::normal_distribution<double> g(0.0, 1.0);
  int solved = 0;
  for (int n = 1; n <= kCareMaxStates; ++n) {
    for (int m = 1; m <= n; m += (n > 4 ? 3 : 1)) {
      MatrixXd A(n, n), B(n, m), C(n, n);
      for (int i = 0; i < A.size(); ++i) A.data()[i] = g(rng);
      for (int i = 0; i < B.size(); ++i) B.data()[i] = g(rng);
      for (int i = 0; i < C.size(); ++i) C.data()[i] = g(rng);
      const MatrixXd Q = C.transpose() * C;
      const MatrixXd R = MatrixXd::Identity(m, m);
      CareSolverDynamic s(n, m);
      ASSERT_EQ(s.solve(A, B, Q, R), CareStatus::kOk) << n << "x" << m << ": " << s.report().message;
      EXPECT_LT(vpflip::care_relative_residual(A, B, Q, R, s.X()), 1e-10) << n << "x" << m;
      EXPECT_LT(max_real_eig(A - B * s.K()), 0.0) << n << "x" << m;
      EXPECT_LT((s.X() - s.X().transpose()).norm(), 1e-12 * s.X().norm());
      // Warm start from the previous solution on a nearby problem.
      const MatrixXd A2 = A + 1e-3 * MatrixXd::Identity(n, n);
      ASSERT_EQ(s.solve(A2, B, Q, R), CareStatus::kOk);
      EXPECT_TRUE(s.report().warm_started);
      ++solved;
    }
  }
  EXPECT_GT(solved, 30);
}

TEST(CareDynamic, SolvesOfEverySizeNeverTouchTheHeap) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  struct Case {
    MatrixXd A, B, Q, R, A_near;
  };
  std::vector<Case> cases;
  std::vector<std::unique_ptr<CareSolverDynamic>> solvers;
  for (int n = 1; n <= kCareMaxStates; ++n) {
    const int m = 1 + n / 2;
    Case c{MatrixXd(n, n), MatrixXd(n, m), MatrixXd::Identity(n, n), MatrixXd::Identity(m, m), {}};
    for (int i = 0; i < c.A.size(); ++i) c.A.data()[i] = g(rng);
    for (int i = 0; i < c.B.size(); ++i) c.B.data()[i] = g(rng);
    c.A_near = c.A + 1e-4 * MatrixXd::Ones(n, n);
    cases.push_back(c);
    solvers.push_back(std::make_unique<CareSolverDynamic>(n, m));
  }
  const MatrixXd bad_shape = MatrixXd::Identity(1, 1);
  int ok = 0;
  vpflip::support::HeapCounter counter;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    ok += solvers[k]->solve(c.A, c.B, c.Q, c.R) == CareStatus::kOk;       // cold
    ok += solvers[k]->solve(c.A_near, c.B, c.Q, c.R) == CareStatus::kOk;  // warm
    ok += solvers[k]->solve(c.A, c.B, -c.Q, c.R) == CareStatus::kOk;      // indefinite (or refused)
    if (k > 0) EXPECT_EQ(solvers[k]->solve(bad_shape, c.B, c.Q, c.R), CareStatus::kWrongSize);
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_GE(ok, 2 * kCareMaxStates);
}

TEST(CareDynamic, ShapesOutsideTheSolversAreRefusedWithTheQuantity) {
  CareSolverDynamic s(3, 2);
  EXPECT_EQ(s.states(), 3);
  EXPECT_EQ(s.inputs(), 2);
  const MatrixXd A = MatrixXd::Identity(3, 3), B = MatrixXd::Ones(3, 2);
  EXPECT_EQ(s.solve(A, MatrixXd::Ones(3, 1), A, MatrixXd::Identity(2, 2)), CareStatus::kWrongSize);
  EXPECT_STREQ(s.report().quantity, "B");
  EXPECT_EQ(s.report().row, 3);
  EXPECT_EQ(s.report().col, 1);
  EXPECT_EQ(s.solve(A, B, A, MatrixXd::Identity(3, 3)), CareStatus::kWrongSize);
  EXPECT_STREQ(s.report().quantity, "R");
  EXPECT_THROW(CareSolverDynamic(13, 1), vpflip::InvalidArgument);
  EXPECT_THROW(CareSolverDynamic(3, 4), vpflip::InvalidArgument);
  EXPECT_THROW(CareSolverDynamic(0, 0), vpflip::InvalidArgument);
  EXPECT_THROW(CareSolver(6, 2), vpflip::InvalidArgument);
  EXPECT_THROW(vpflip::care_solve(MatrixXd::Identity(13, 13), MatrixXd::Ones(13, 1),
                                  MatrixXd::Identity(13, 13), scalar(1.0)),
               vpflip::InvalidArgument);
  EXPECT_THROW(vpflip::care_solve(A, MatrixXd::Ones(3, 1), A, MatrixXd::Identity(2, 2)),
               vpflip::InvalidArgument);
}

}  // namespace
