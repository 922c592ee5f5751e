// Tests of the per-step CARE solver (riccati/care.hpp, eqs. 26-27): solutions, warm starts,
// fallbacks and zero allocation. The failure reports are in test_care_failures.cpp.
#include "care_problems.hpp"
#include <vpflip/support/heap_counter.hpp>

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
#include <complex>

namespace {

using namespace vpflip::test_support;  // fixtures and the names they use

using vpflip::test_support::kNaN;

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
TEST(Care, WarmStartAtTheAntiStabilizingSolutionIsRefusedByTheCandidateCheckAndFallsBack) {
  // X- = -X+(-A) solves the same CARE (substitute it), with A - G X- = -(-A - G X+(-A)) anti-stable.
  // Seeded with it, the warm start's residual is at round-off, so it is not certified before the
  // steps (kCertifiedStart): the candidate check must refuse it (X- <= 0 where Q >= 0: not
  // positive semidefinite), and the cold method take over.
  Problem p = paper_attitude_at(Vec3(0.2, 0.1, 0), Vec3(0.5, -0.3, 0.2));
  Problem m = p;
  m.A = -p.A;
  CareSolver s_minus;
  ASSERT_EQ(s_minus.solve(m.A, m.B, m.Q, m.R), CareStatus::kOk);
  const Mat6 X_anti = -s_minus.X();
  ASSERT_LE(residual_long_double(p, X_anti), 1e-12);
  CareSolver s;
  ASSERT_TRUE(s.seed(X_anti));
  ASSERT_EQ(s.solve(p.A, p.B, p.Q, p.R), CareStatus::kOk) << s.report().message;
  EXPECT_TRUE(s.report().fell_back);
  EXPECT_EQ(s.report().first_failure, CareStatus::kNotPositiveSemidefinite);
  EXPECT_LT(max_closed_loop_real_part(p, s.K()), 0.0);
  EXPECT_LE(residual_long_double(p, s.X()), 1e-12);
}
TEST(Care, RankOnePsdWeightCCTransposeIsSolved) {
  // Q = c c^T (rank 1, not diagonal) embedded in a 6x6 controllable problem:
  // x1'' = 0.5 x2 + u1, x2'' = -0.25 x1 + u2 (unstable, observed through c^T x: y and y''
  // determine x1 and x2), x3'' = -x3 - x3' + u3 (stable: detectable whatever Q weights there).
  // c = (3, 2): the weight of the issue. c = (0.1, 0.3, 0.7): the former pivoted LDL^T test of Q
  // rejected it (Eigen's LDLT reports a numerical issue on its rounding-level pivots); the
  // eigenvalue test of linalg/definiteness.hpp accepts both.
  Mat6 A = Mat6::Zero();
  A.topRightCorner<3, 3>().setIdentity();
  A(3, 1) = 0.5;
  A(4, 0) = -0.25;
  A(5, 2) = -1.0;
  A(5, 5) = -1.0;
  Mat63 B = Mat63::Zero();
  B.bottomRows<3>().setIdentity();
  const Mat3 R = Mat3::Identity();
  for (const Vec6& c : {(Vec6() << 3.0, 2.0, 0, 0, 0, 0).finished(),
                        (Vec6() << 0.1, 0.3, 0.7, 0, 0, 0).finished()}) {
    const Mat6 Q = c * c.transpose();
    const Problem p{A, B, Q, R};
    for (CareMethod m : {CareMethod::kAuto, CareMethod::kSign, CareMethod::kDoubling}) {
      CareSolver s(with_method(m));
      ASSERT_EQ(s.solve(A, B, Q, R), CareStatus::kOk)
          << vpflip::to_string(m) << " c = " << c.transpose() << ": " << s.report().message;
      EXPECT_LE(residual_long_double(p, s.X()), 1e-12) << vpflip::to_string(m);
      EXPECT_LT(max_closed_loop_real_part(p, s.K()), 0.0) << vpflip::to_string(m);
      EXPECT_GE(min_eigenvalue(s.X()), -1e-12 * s.X().norm());
    }
    // Independent check: the stable invariant subspace [U1; U2] of the Hamiltonian
    // H = [[A, -G], [-Q, -A^T]] (eigenvectors of its 6 eigenvalues with Re < 0) gives
    // X = U2 U1^-1.
    Eigen::Matrix<double, 12, 12> H;
    H << A, -B * R.inverse() * B.transpose(), -Q, -A.transpose();
    const Eigen::EigenSolver<Eigen::Matrix<double, 12, 12>> es(H);
    Eigen::Matrix<std::complex<double>, 12, 6> U;
    int k = 0;
    for (int i = 0; i < 12; ++i) {
      if (es.eigenvalues()(i).real() < 0.0 && k < 6) U.col(k++) = es.eigenvectors().col(i);
    }
    ASSERT_EQ(k, 6);
    const Eigen::Matrix<std::complex<double>, 6, 6> Xc =
        U.bottomRows<6>() * U.topRows<6>().inverse();
    const Mat6 Xref = Xc.real();
    EXPECT_LT(Xc.imag().norm(), 1e-9 * Xref.norm());
    EXPECT_LE(rel_diff(vpflip::care(A, B, Q, R), Xref), 1e-9) << "c = " << c.transpose();
  }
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
