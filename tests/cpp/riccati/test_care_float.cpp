// The per-step CARE in single precision (CareSolverT<6, 3, float>, riccati/care.hpp): which
// method is robust in float over the random attitude systems of the double tests, the warm
// per-step path along a flip, the refusals, and no heap. Each solution is judged in long double
// (care_problems.hpp), independently of the solver's own float evaluation.
#include "care_problems.hpp"
#include <vpflip/support/heap_counter.hpp>

#include <gtest/gtest.h>
#include <vpflip/errors.hpp>
#include <vpflip/riccati.hpp>

#include <algorithm>
#include <cstdio>
#include <string>

namespace {

using namespace vpflip::test_support;
using CareSolverFloat = vpflip::CareSolverT<6, 3, float>;

// What a float solve gives for a problem given in double: the status, and X and K in double.
struct FloatSolution {
  CareStatus status;
  Mat6 X;
  Mat36 K;
};

FloatSolution solve_float(CareSolverFloat& s, const Problem& p) {
  const CareStatus st = s.solve(p.A.cast<float>(), p.B.cast<float>(), p.Q.cast<float>(),
                                p.R.cast<float>());
  return {st, s.X().cast<double>(), s.K().cast<double>()};
}

// The problem as float sees it: its data rounded to float (the solver cannot do better than
// the rounded problem, so the solution is judged against that one).
Problem rounded(const Problem& p) {
  return {p.A.cast<float>().cast<double>(), p.B.cast<float>().cast<double>(),
          p.Q.cast<float>().cast<double>(), p.R.cast<float>().cast<double>()};
}

CareOptions single_with(CareMethod m) {
  CareOptions o = CareOptions::single_precision();
  o.method = m;
  return o;
}

TEST(CareFloat, DefaultOptionsAreTheSinglePrecisionOnes) {
  const CareSolverFloat s;
  EXPECT_EQ(s.options().residual_tolerance, 1e-4);
  EXPECT_EQ(s.options().stability_margin, 5e-6);
  EXPECT_EQ(CareSolver().options().residual_tolerance, 1e-10);
  EXPECT_TRUE(CareOptions::single_precision().check().ok());
}

// The question of issue 15: which method is robust in float. Every cold method on the random
// attitude systems of RandomAttitudeSystemsHaveSmallResidualAndStabilize, judged in long double;
// returns the failures of auto (doubling, then sign) and prints the table.
int cold_float_failures(const std::vector<Problem>& problems, const char* label) {
  struct Row {
    const char* name;
    CareSolverFloat solver;
    int failures = 0;
    double worst_residual = 0.0, worst_x_error = 0.0, worst_margin = -1.0;
    int by_status[32] = {};
  };
  Row rows[] = {{"doubling", CareSolverFloat(single_with(CareMethod::kDoubling))},
                {"sign", CareSolverFloat(single_with(CareMethod::kSign))},
                {"auto (cold)", CareSolverFloat(single_with(CareMethod::kAuto))}};
  CareSolver reference;
  for (const auto& p0 : problems) {
    const Problem p = rounded(p0);
    EXPECT_EQ(reference.solve(p.A, p.B, p.Q, p.R), CareStatus::kOk);
    for (Row& r : rows) {
      r.solver.reset();  // cold every time
      const FloatSolution f = solve_float(r.solver, p);
      if (f.status != CareStatus::kOk) {
        ++r.failures;
        ++r.by_status[static_cast<int>(f.status)];
        continue;
      }
      r.worst_residual = std::max(r.worst_residual, residual_long_double(p, f.X));
      r.worst_x_error = std::max(r.worst_x_error, rel_diff(f.X, reference.X()));
      r.worst_margin = std::max(r.worst_margin, max_closed_loop_real_part(p, f.K));
    }
  }
  for (const Row& r : rows) {
    std::printf("float CARE, %-12s %zu random attitude systems, weights %s: %d failed, worst "
                "residual %.3g, worst |X - X_double| / |X_double| %.3g\n",
                r.name, problems.size(), label, r.failures, r.worst_residual, r.worst_x_error);
    for (int k = 0; k < 32; ++k) {
      if (r.by_status[k] > 0) {
        std::printf("    %d: %s\n", r.by_status[k], vpflip::to_string(static_cast<CareStatus>(k)));
      }
    }
    // Accepted solutions meet the acceptance tolerance when measured independently too (the
    // solver's float evaluation of the residual is itself only good to a few eps), and
    // stabilize.
    EXPECT_LE(r.worst_residual, 2e-4) << r.name;
    EXPECT_LT(r.worst_margin, 0.0) << r.name;
    EXPECT_LE(r.worst_x_error, 1e-2) << r.name;
  }
  return rows[2].failures;
}

// Cold float solves are not robust: at random attitudes and rates (up to 10 rad/s) they refuse
// some systems even with the paper's weights. The failures are refusals, never wrong numbers,
// and the counts are pinned (measured + about 10 %) so that a change shows. The cause, from the
// reports: the first LU of the sign iteration (of J H) or of the SDA's A - gamma I / W_g
// declares a pivot below K eps max|entry| singular, and in float that threshold meets the
// Hamiltonian's spread of scales (G = B R^-1 B^T ~ 4e4 against Q ~ 1 here). A symplectic
// (diagonal, power-of-two) balancing of H before the cold methods is the remedy not yet built.
TEST(CareFloat, ColdMethodsRefuseSomeRandomAttitudeSystemsInFloat) {
  // The controllers' weights: the paper's Q_o = diag(1, 1, 1, 0, 0, 0) and R_o = I (eq. 27).
  auto paper = random_attitude_problems(1200, 20240601u);
  for (auto& p : paper) {
    p.Q = diag6(1, 1, 1, 0, 0, 0);
    p.R = Mat3::Identity();
  }
  const int paper_weights = cold_float_failures(paper, "of the paper");
  const int moderate =
      cold_float_failures(random_attitude_problems(1200, 20240601u, -1, 1), "in [0.1, 10]");
  const int wide = cold_float_failures(random_attitude_problems(1200, 20240601u), "in [1e-2, 1e4]");
  RecordProperty("auto_failures_paper_weights", paper_weights);
  RecordProperty("auto_failures_two_decades", moderate);
  RecordProperty("auto_failures_six_decades", wide);
  EXPECT_LE(paper_weights, 30);  // 23 measured
  EXPECT_LE(moderate, 220);  // 199 measured
  EXPECT_LE(wide, 850);      // 771 measured
}

// The fallback where the float cold methods fail: the double solution as the warm start.
TEST(CareFloat, SeededFromADoubleSolutionWarmNewtonSolvesWhatColdFloatCannot) {
  const auto problems = random_attitude_problems(1200, 20240601u);
  CareSolverFloat cold, seeded;
  CareSolver reference;
  int cold_failures = 0, seeded_failures = 0, by_status[32] = {};
  double worst_residual = 0.0;
  for (const auto& p0 : problems) {
    const Problem p = rounded(p0);
    ASSERT_EQ(reference.solve(p.A, p.B, p.Q, p.R), CareStatus::kOk);
    cold.reset();
    if (solve_float(cold, p).status == CareStatus::kOk) continue;
    ++cold_failures;
    ASSERT_TRUE(seeded.seed(reference.X().cast<float>()));
    const FloatSolution f = solve_float(seeded, p);
    if (f.status != CareStatus::kOk) {
      ++seeded_failures;
      ++by_status[static_cast<int>(f.status)];
      continue;
    }
    EXPECT_EQ(seeded.report().method, CareMethod::kNewtonKleinman);
    worst_residual = std::max(worst_residual, residual_long_double(p, f.X));
  }
  std::printf("float CARE seeded from double: %d of the %d cold failures still fail, worst "
              "residual %.3g\n", seeded_failures, cold_failures, worst_residual);
  // Measured: 461 of 771 rescued. The rest are beyond float: the double solution rounded to
  // float is no start from which float Newton steps reach the tolerance.
  EXPECT_GE(cold_failures - seeded_failures, 400);
  for (int k = 0; k < 32; ++k) {
    if (by_status[k] > 0) {
      std::printf("    %d: %s\n", by_status[k], vpflip::to_string(static_cast<CareStatus>(k)));
    }
  }
  EXPECT_LE(worst_residual, 2e-4);
}

TEST(CareFloat, WarmNewtonKleinmanFollowsAFlipAtOneKilohertz) {
  const auto seq = flip_sequence(1000);
  CareSolverFloat warm;
  CareSolver reference;
  double worst_residual = 0.0, worst_x_error = 0.0;
  int not_warm = 0, fallbacks = 0, max_steps = 0, factorizations = 0;
  for (std::size_t k = 0; k < seq.size(); ++k) {
    const Problem p = rounded(seq[k]);
    const FloatSolution f = solve_float(warm, p);
    ASSERT_EQ(f.status, CareStatus::kOk) << "step " << k;
    ASSERT_EQ(reference.solve(p.A, p.B, p.Q, p.R), CareStatus::kOk);
    worst_residual = std::max(worst_residual, residual_long_double(p, f.X));
    worst_x_error = std::max(worst_x_error, rel_diff(f.X, reference.X()));
    if (k > 0) {
      not_warm += warm.report().method != CareMethod::kNewtonKleinman;
      fallbacks += warm.report().fell_back;
      max_steps = std::max(max_steps, warm.report().iterations);
      factorizations += warm.report().factorizations;
    }
  }
  std::printf("float CARE along a 1 kHz flip: worst residual %.3g, worst X error %.3g, "
              "%d cold steps after the first, %d fallbacks, at most %d Newton steps, "
              "%d Lyapunov factorizations in 999 warm solves\n",
              worst_residual, worst_x_error, not_warm, fallbacks, max_steps, factorizations);
  EXPECT_LE(worst_residual, 2e-4);
  EXPECT_LE(worst_x_error, 1e-3);
  EXPECT_EQ(not_warm, 0);
  EXPECT_EQ(fallbacks, 0);
  EXPECT_LE(max_steps, 8);
  // A chord step that reached the target keeps the factorization (care_newton.cpp): in float
  // the warm start is often within a few times the target, and refactoring after each such step
  // made the 21 x 21 LU a fifth of the flight step.
  EXPECT_LT(factorizations, 50);  // 12 measured; 266 under the old rule
}

TEST(CareFloat, IllPosedProblemsAreRefusedAsInDouble) {
  Problem not_stabilizable = paper_attitude_at(Vec3(0, 0, 0), Vec3(0, 0, 0));
  not_stabilizable.B.col(2).setZero();
  Problem axis = paper_attitude_at(Vec3(0, 0, 0), Vec3(0, 0, 0));
  axis.Q.setZero();
  Problem bad_r = paper_attitude_at(Vec3(0.1, 0.2, 0.3), Vec3(1, 2, 3));
  bad_r.R(2, 2) = -1;
  for (const Problem* p : {&not_stabilizable, &axis, &bad_r}) {
    CareSolverFloat f;
    CareSolver d;
    const CareStatus expected = d.solve(p->A, p->B, p->Q, p->R);
    ASSERT_NE(expected, CareStatus::kOk);
    EXPECT_EQ(solve_float(f, *p).status, expected) << vpflip::to_string(expected);
    EXPECT_FALSE(f.has_solution());
  }
}

TEST(CareFloat, OptionsOutOfRangeAreNamedWithoutBuildingAString) {
  CareOptions o = CareOptions::single_precision();
  o.residual_tolerance = -1.0;
  const vpflip::ConfigError e = CareSolverFloat::check(6, 3, o);
  ASSERT_FALSE(e.ok());
  EXPECT_STREQ(e.quantity, "CareOptions.residual_tolerance");
  EXPECT_STREQ(e.requirement, "must be > 0");
  EXPECT_EQ(e.value, -1.0);
  EXPECT_FALSE(CareSolverFloat::check(5, 3, CareOptions::single_precision()).ok());
  // With exceptions (this build) the constructor throws the named error.
  EXPECT_THROW(CareSolverFloat{o}, vpflip::InvalidArgument);
}

TEST(CareFloat, SolveNeverAllocates) {
  auto random = random_attitude_problems(50, 99u);
  for (auto& p : random) {
    p.Q = diag6(1, 1, 1, 0, 0, 0);
    p.R = Mat3::Identity();
  }
  const auto seq = flip_sequence(200);
  std::vector<Eigen::Matrix<float, 6, 6>> A, Q;
  std::vector<Eigen::Matrix<float, 6, 3>> B;
  std::vector<Eigen::Matrix3f> R;
  const std::vector<Problem>* sets[] = {&random, &seq};
  for (const auto* set : sets) {
    for (const auto& p : *set) {
      A.push_back(p.A.cast<float>());
      B.push_back(p.B.cast<float>());
      Q.push_back(p.Q.cast<float>());
      R.push_back(p.R.cast<float>());
    }
  }
  CareSolverFloat autos, sign(single_with(CareMethod::kSign));
  int ok = 0;
  vpflip::support::HeapCounter counter;
  for (std::size_t i = 0; i < A.size(); ++i) {
    if (i < random.size()) autos.reset();
    ok += autos.solve(A[i], B[i], Q[i], R[i]) == CareStatus::kOk;
    ok += sign.solve(A[i], B[i], Q[i], R[i]) == CareStatus::kOk;
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_GT(ok, static_cast<int>(A.size()));  // both methods ran, most solves succeeded
}

}  // namespace
