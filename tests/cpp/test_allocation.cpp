// Tests of the variable-pitch allocation (allocation.hpp, paper eqs. 8-21).
#include "numbers.hpp"

#include <vpflip/support/heap_counter.hpp>

#include <gtest/gtest.h>
#include <vpflip/allocation.hpp>
#include <vpflip/errors.hpp>
#include <vpflip/params.hpp>

#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace {

using vpflip::AllocationMode;
using vpflip::AllocationResult;
using vpflip::AllocatorOptions;
using vpflip::FixedPointSolver;
using vpflip::LambdaGuard;
using vpflip::LambdaStatus;
using vpflip::QuadrotorParams;
using vpflip::RotorVec;
using vpflip::StatefulAllocator;
using vpflip::VariablePitchAllocator;
using vpflip::Wrench;
using vpflip::YawLaw;

AllocatorOptions options(AllocationMode mode, YawLaw law = YawLaw::kSignedSqrt,
                         LambdaGuard guard = LambdaGuard::kClampDiagonal) {
  AllocatorOptions o;
  o.mode = mode;
  o.yaw_law = law;
  o.lambda_guard = guard;
  return o;
}

VariablePitchAllocator one_step(LambdaGuard guard = LambdaGuard::kClampDiagonal) {
  return VariablePitchAllocator(QuadrotorParams::paper(),
                                options(AllocationMode::kOneStep, YawLaw::kSignedSqrt, guard));
}
VariablePitchAllocator converged(FixedPointSolver solver = FixedPointSolver::kNewton) {
  AllocatorOptions o = options(AllocationMode::kConverged);
  o.fixed_point_solver = solver;
  return VariablePitchAllocator(QuadrotorParams::paper(), o);
}

/// Independent of the allocator: the hover C_T from Tables 1-2 by hand (eq. 8, T = m g).
double hand_hover_ct() {
  const double K = 1.225 * M_PI * std::pow(0.075, 4) * 392.5 * 392.5;
  return 0.468 * 9.81 / (4.0 * K);
}

}  // namespace

// --- Hover and saturation limits (issue 2, Must show) --------------------------------------

TEST(Allocation, HoverGivesFourEqualThrustCoefficientsAndThePaperBladeAngle) {
  for (const auto& alloc : {one_step(), converged(), converged(FixedPointSolver::kPicard)}) {
    const QuadrotorParams p = QuadrotorParams::paper();
    EXPECT_NEAR(alloc.thrust_scale(), 18.759, 5e-4);
    const Wrench hover(p.weight(), 0.0, 0.0, 0.0);
    const AllocationResult r = alloc.allocate(hover);
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(r.ct(i), hand_hover_ct(), 1e-14) << "rotor " << i;
      // eq. 21: 1.5 lambda + 6 C_T / (sigma C_l_alpha) = 0.27707 rad
      EXPECT_NEAR(r.alpha(i), 0.2771, 5e-5) << "rotor " << i;
      EXPECT_FALSE(r.saturated(i));
    }
    EXPECT_NEAR(hand_hover_ct(), 0.061185, 1e-6);
    EXPECT_FALSE(r.any_saturated);
    EXPECT_TRUE(r.converged);
    EXPECT_EQ(r.lambda_status, LambdaStatus::kOk);
    EXPECT_LT((r.applied - hover).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Allocation, SaturatedBladesBoundTheTotalThrustToMinus10To9p09Newton) {
  const auto alloc = one_step();
  const AllocationResult up = alloc.allocate(Wrench(100.0, 0.0, 0.0, 0.0));
  const AllocationResult down = alloc.allocate(Wrench(-100.0, 0.0, 0.0, 0.0));
  const QuadrotorParams p = QuadrotorParams::paper();
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(up.saturated(i));
    EXPECT_TRUE(down.saturated(i));
    EXPECT_DOUBLE_EQ(up.alpha(i), p.alpha_max);
    EXPECT_DOUBLE_EQ(down.alpha(i), p.alpha_min);
    EXPECT_GT(up.alpha_unsaturated(i), p.alpha_max);
    EXPECT_LT(down.alpha_unsaturated(i), p.alpha_min);
  }
  EXPECT_TRUE(up.any_saturated);
  // 4 K sigma C_l_alpha / 2 (+-pi/18 - lambda/2): 9.0897 N and -10.0195 N
  EXPECT_NEAR(up.applied(0), 9.09, 5e-3);
  EXPECT_NEAR(down.applied(0), -10.02, 5e-3);
  EXPECT_NEAR(alloc.max_total_thrust(), up.applied(0), 1e-12);
  EXPECT_NEAR(alloc.min_total_thrust(), down.applied(0), 1e-12);
  EXPECT_NEAR(up.applied(1), 0.0, 1e-12);
  EXPECT_NEAR(up.applied(3), 0.0, 1e-12);
}

// --- Reconstruction (eq. 20 then eq. 12) ---------------------------------------------------

TEST(Allocation, UnsaturatedAllocationReturnsCommandedThrustRollAndPitch) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const RotorVec hover = one_step().hover_ct();
  for (const YawLaw law : {YawLaw::kSignedSqrt, YawLaw::kAbsThreeHalves}) {
    for (const AllocationMode mode : {AllocationMode::kOneStep, AllocationMode::kConverged}) {
      for (const LambdaGuard guard :
           {LambdaGuard::kClampDiagonal, LambdaGuard::kFallbackToW, LambdaGuard::kNone}) {
        const VariablePitchAllocator alloc(QuadrotorParams::paper(), options(mode, law, guard));
        int checked = 0;
        for (int k = 0; k < 400; ++k) {
          const Wrench w(4.0 + 4.5 * u(gen), 0.3 * u(gen), 0.3 * u(gen), 0.2 * u(gen));
          const RotorVec ct_prev = hover + 0.03 * RotorVec::Random();
          const AllocationResult r = alloc.allocate(w, ct_prev);
          if (r.any_saturated) continue;
          ++checked;
          // T, tau_phi, tau_theta are hard constraints of eq. 15 (A C_T = zeta, eq. 13)
          EXPECT_LT((r.applied.head<3>() - w.head<3>()).cwiseAbs().maxCoeff(), 1e-9)
              << "wrench " << w.transpose() << " mode " << static_cast<int>(mode);
          EXPECT_LT((r.ct - r.ct_unsaturated).cwiseAbs().maxCoeff(), 1e-14);
        }
        EXPECT_GT(checked, 150) << "too few unsaturated samples to mean anything";
      }
    }
  }
}

TEST(Allocation, OneStepFromHoverMatchesTheClosedFormOfEq20) {
  // At hover with only a yaw command, Lambda = diag(1 + c, 1 - c, 1 + c, 1 - c) with
  // c = 1.5 W_yaw s / sqrt(C_h), and eq. 20 (a weighted minimum-norm solution) gives
  // C_1 = C_3 = C_h (1 - c), C_2 = C_4 = C_h (1 + c). kNone: eq. 20 as printed, for c < 1 and c > 1.
  const auto alloc = one_step(LambdaGuard::kNone);
  const double ch = hand_hover_ct();
  const double K = alloc.thrust_scale(), R = 0.075;
  for (const double tau_psi : {0.02, -0.05, 0.12, 0.3}) {
    const double s = std::sqrt(2.0) * tau_psi / (R * K);
    const double c = 1.5 * s / std::sqrt(ch);
    const AllocationResult r = alloc.allocate(Wrench(0.468 * 9.81, 0.0, 0.0, tau_psi));
    EXPECT_NEAR(r.ct_unsaturated(0), ch * (1 - c), 1e-13) << tau_psi;
    EXPECT_NEAR(r.ct_unsaturated(1), ch * (1 + c), 1e-13) << tau_psi;
    EXPECT_NEAR(r.ct_unsaturated(2), ch * (1 - c), 1e-13) << tau_psi;
    EXPECT_NEAR(r.ct_unsaturated(3), ch * (1 + c), 1e-13) << tau_psi;
    EXPECT_EQ(r.lambda_status, LambdaStatus::kOk);
  }
}

// --- The yaw torque is a soft constraint (eq. 15) ------------------------------------------

TEST(Allocation, YawTorqueDeliveredAtHoverIs55PercentInOneStepAnd36PercentConverged) {
  // Linearised about hover, one update of eq. 20 moves C_T along the null direction n of A
  // and delivers rho = W_yaw (9/16) (sum_i sqrt|C_i|)^2 = 9 W_yaw C_h = 0.551 of the yaw
  // command; the fixed point balances |C_T|^2 against the yaw error of eq. 15 and delivers
  // rho / (1 + rho) = 0.355. Measured: 0.5507 / 0.3551 at 0.001 N m, 0.5414 / 0.3490 at 0.1 N m.
  const auto one = one_step();
  const auto conv = converged();
  const double mg = 0.468 * 9.81;
  for (const double tau_psi : {0.001, 0.02, 0.05, 0.1, -0.1}) {
    const Wrench w(mg, 0.0, 0.0, tau_psi);
    const AllocationResult r1 = one.allocate(w);
    const AllocationResult rc = conv.allocate(w);
    ASSERT_FALSE(r1.any_saturated);
    ASSERT_FALSE(rc.any_saturated);
    EXPECT_GT(r1.applied(3) / tau_psi, 0.54) << tau_psi;
    EXPECT_LT(r1.applied(3) / tau_psi, 0.552) << tau_psi;
    EXPECT_GT(rc.applied(3) / tau_psi, 0.348) << tau_psi;
    EXPECT_LT(rc.applied(3) / tau_psi, 0.3556) << tau_psi;
  }
  // Larger W_yaw delivers more of the yaw command at the fixed point: rho / (1 + rho) with rho
  // proportional to W_yaw (10: 0.846).
  AllocatorOptions o = options(AllocationMode::kConverged);
  o.yaw_weight = 10.0;
  const AllocationResult r10 = VariablePitchAllocator(QuadrotorParams::paper(), o).allocate(Wrench(mg, 0, 0, 0.01));
  EXPECT_NEAR(r10.applied(3) / 0.01, 5.51 / 6.51, 5e-3);
}

TEST(Allocation, OneStepOverDeliversYawAboveAbout8NewtonAndChattersWhenRepeated) {
  // rho = 9 W_yaw C_mean exceeds 1 above 4 K / 9 = 8.34 N: one update then over-delivers the
  // yaw torque, and the repeated update (the paper's once-per-period scheme under a constant
  // command) is a fixed-point iteration with factor -rho: it settles on a period-2 cycle of
  // alternating yaw torque (measured at 8.7 N: +5.75 and -4.98 times the command) instead of the
  // fixed point, which delivers 0.51 of the command.
  const auto one = one_step();
  const auto conv = converged();
  const double K = one.thrust_scale();
  {
    const double T = 8.7, tau_psi = 0.001;
    const AllocationResult r = one.allocate(Wrench(T, 0, 0, tau_psi), RotorVec::Constant(T / (4 * K)));
    ASSERT_FALSE(r.any_saturated);
    EXPECT_GT(r.applied(3) / tau_psi, 1.03);  // measured 1.044
  }
  const double T = 8.7, tau_psi = 0.002;
  const Wrench w(T, 0, 0, tau_psi);
  RotorVec ct = RotorVec::Constant(T / (4 * K));
  AllocationResult r;
  double prev_yaw = 0.0;
  int sign_changes = 0;
  for (int k = 0; k < 400; ++k) {
    r = one.allocate(w, ct);
    ct = r.ct;
    if (k >= 300 && (r.applied(3) > 0) != (prev_yaw > 0)) ++sign_changes;
    prev_yaw = r.applied(3);
  }
  EXPECT_GE(sign_changes, 99);  // the applied yaw torque flips sign every call
  const AllocationResult rc = conv.allocate(w, RotorVec::Constant(T / (4 * K)));
  EXPECT_NEAR(rc.applied(3) / tau_psi, 0.5106, 1e-3);
  EXPECT_FALSE(rc.any_saturated);
}

// --- The fixed point of eq. 20 -------------------------------------------------------------

TEST(Allocation, ConvergedModeReachesTheFixedPointOfEq20) {
  // Check C = G(C) with G the literal eq. 20 (one update, no guard, Lambda at C itself),
  // wherever Lambda(C) is comfortably invertible; and the stationarity form everywhere.
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const YawLaw law : {YawLaw::kSignedSqrt, YawLaw::kAbsThreeHalves}) {
    const VariablePitchAllocator conv(QuadrotorParams::paper(), options(AllocationMode::kConverged, law));
    const VariablePitchAllocator literal(QuadrotorParams::paper(),
                                         options(AllocationMode::kOneStep, law, LambdaGuard::kNone));
    int literal_checked = 0;
    for (int k = 0; k < 2000; ++k) {
      const Wrench w(9.0 * u(gen), 0.3 * u(gen), 0.3 * u(gen), 0.3 * u(gen));
      const AllocationResult r = conv.allocate(w, conv.hover_ct());
      ASSERT_TRUE(r.converged) << w.transpose();
      EXPECT_LE(r.fixed_point_residual, 1e-12);
      EXPECT_LE(r.iterations, 30);
      // A C = zeta (eq. 13)
      EXPECT_LT((conv.constraint_matrix() * r.ct_unsaturated - w.head<3>()).cwiseAbs().maxCoeff(), 1e-12);
      const RotorVec lam = conv.lambda_diagonal(r.ct_unsaturated, w(3));
      if (lam.cwiseAbs().minCoeff() > 0.05) {
        const AllocationResult g = literal.allocate(w, r.ct_unsaturated);
        ASSERT_EQ(g.lambda_status, LambdaStatus::kOk);
        EXPECT_LT((g.ct_unsaturated - r.ct_unsaturated).cwiseAbs().maxCoeff(), 1e-10) << w.transpose();
        ++literal_checked;
      }
    }
    EXPECT_GT(literal_checked, 1000);
  }
}

TEST(Allocation, OneStepRepeatedConvergesToTheConvergedResult) {
  const auto one = one_step();
  const double mg = 0.468 * 9.81;
  for (const Wrench& w : {Wrench(mg, 0.05, -0.03, 0.05), Wrench(3.0, -0.1, 0.02, -0.08),
                          Wrench(6.5, 0.0, 0.1, 0.03)}) {
    for (const FixedPointSolver solver : {FixedPointSolver::kNewton, FixedPointSolver::kPicard}) {
      const AllocationResult rc = converged(solver).allocate(w);
      ASSERT_TRUE(rc.converged);
      RotorVec ct = one.hover_ct();
      AllocationResult r;
      for (int k = 0; k < 300; ++k) {
        r = one.allocate(w, ct);
        ct = r.ct;
      }
      ASSERT_FALSE(r.any_saturated);
      EXPECT_EQ(r.lambda_status, LambdaStatus::kOk);
      EXPECT_LT((r.ct - rc.ct).cwiseAbs().maxCoeff(), 1e-11) << w.transpose();
      EXPECT_LT(r.fixed_point_residual, 1e-12);
    }
  }
}

TEST(Allocation, NewtonConvergesInFewIterationsAndIsIndependentOfTheStart) {
  const auto conv = converged();
  const Wrench w(5.0, 0.1, -0.05, 0.04);
  const AllocationResult a = conv.allocate(w);
  const AllocationResult b = conv.allocate(w, RotorVec(0.2, -0.1, 0.05, 0.0));
  EXPECT_TRUE(a.converged);
  EXPECT_TRUE(b.converged);
  EXPECT_LE(a.iterations, 6);  // measured 4
  EXPECT_LT((a.ct - b.ct).cwiseAbs().maxCoeff(), 1e-12);
  // max_iterations = 1: one residual evaluation, not enough unless already at the fixed point
  AllocatorOptions o = options(AllocationMode::kConverged);
  o.max_iterations = 1;
  const AllocationResult c = VariablePitchAllocator(QuadrotorParams::paper(), o).allocate(w);
  EXPECT_FALSE(c.converged);
  EXPECT_EQ(c.iterations, 1);
  EXPECT_TRUE(c.ct.allFinite());
}

// --- Saturation and the rebuilt wrench -----------------------------------------------------

TEST(Allocation, SaturationFlagsMarkExactlyTheRotorsOutOfRange) {
  // From hover with no yaw, Lambda = I and C_T = A^+ zeta: a torque of 1 N m moves one rotor
  // of the pair up by 1/(2 L K) = 0.118 (alpha 0.76 rad > pi/6) and the other down (-0.21 rad).
  const auto alloc = one_step();
  const double mg = 0.468 * 9.81;
  const Wrench cases[4] = {Wrench(mg, 0, -1.0, 0), Wrench(mg, -1.0, 0, 0), Wrench(mg, 0, 1.0, 0),
                           Wrench(mg, 1.0, 0, 0)};
  const QuadrotorParams p = QuadrotorParams::paper();
  for (int rotor = 0; rotor < 4; ++rotor) {
    const AllocationResult r = alloc.allocate(cases[rotor]);
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(r.saturated(i), i == rotor) << "case " << rotor << " rotor " << i;
    }
    EXPECT_TRUE(r.any_saturated);
    EXPECT_DOUBLE_EQ(r.alpha(rotor), p.alpha_max);
    // the result's C_T is rebuilt from the saturated blades and the applied wrench is eq. 12 of it
    EXPECT_LT((r.ct - alloc.ct_from_alpha(r.alpha)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((r.applied - alloc.wrench_from_ct(r.ct)).cwiseAbs().maxCoeff(), 1e-15);
    // saturation costs torque: less than the 1 N m commanded is delivered
    const int axis = rotor % 2 == 0 ? 2 : 1;
    EXPECT_LT(std::abs(r.applied(axis)), 1.0);
    EXPECT_GT(std::abs(r.applied(axis)), 0.5);
  }
}

TEST(Allocation, WrenchFromCtIsEq12WithThePitchRowOfEq10) {
  const auto signed_law = one_step();
  const VariablePitchAllocator abs_law(QuadrotorParams::paper(),
                                       options(AllocationMode::kOneStep, YawLaw::kAbsThreeHalves));
  const RotorVec ct(0.05, -0.02, 0.08, 0.01);
  const double K = 1.225 * M_PI * std::pow(0.075, 4) * 392.5 * 392.5, L = 0.225, R = 0.075;
  const Wrench w = signed_law.wrench_from_ct(ct);
  EXPECT_NEAR(w(0), K * (0.05 - 0.02 + 0.08 + 0.01), 1e-14);          // eq. 8
  EXPECT_NEAR(w(1), K * L * (0.02 + 0.01), 1e-14);                    // eq. 9
  EXPECT_NEAR(w(2), K * L * (-0.05 + 0.08), 1e-14);                   // eq. 10
  const double f_signed = -0.05 * std::sqrt(0.05) + (-0.02) * std::sqrt(0.02) -
                          0.08 * std::sqrt(0.08) + 0.01 * std::sqrt(0.01);  // eq. 14
  const double f_abs = -std::pow(0.05, 1.5) + std::pow(0.02, 1.5) - std::pow(0.08, 1.5) +
                       std::pow(0.01, 1.5);  // eq. 11
  EXPECT_NEAR(w(3), R * K / std::sqrt(2.0) * f_signed, 1e-15);
  EXPECT_NEAR(abs_law.wrench_from_ct(ct)(3), R * K / std::sqrt(2.0) * f_abs, 1e-15);
  // the laws agree when every rotor pushes up
  const RotorVec up(0.05, 0.02, 0.08, 0.01);
  EXPECT_NEAR(signed_law.wrench_from_ct(up)(3), abs_law.wrench_from_ct(up)(3), 1e-16);
  // eq. 21 and its inverse
  EXPECT_LT((signed_law.ct_from_alpha(signed_law.alpha_from_ct(ct)) - ct).cwiseAbs().maxCoeff(), 1e-16);
}

// --- Lambda guard --------------------------------------------------------------------------

TEST(Allocation, LambdaGuardHandlesTheIndefiniteLambdaOfALargeYawCommand) {
  // At hover, Lambda_2 = Lambda_4 = 1 - 1.5 s / sqrt(C_h) < 0 once tau_psi > 0.164 N m.
  const double mg = 0.468 * 9.81;
  const Wrench w(mg, 0.0, 0.0, 0.3);
  const auto clamp = one_step(LambdaGuard::kClampDiagonal);
  ASSERT_LT(clamp.lambda_diagonal(clamp.hover_ct(), 0.3)(1), 0.0);
  EXPECT_GT(clamp.lambda_diagonal(clamp.hover_ct(), 0.16)(1), 0.0);

  const AllocationResult rc = clamp.allocate(w);
  EXPECT_EQ(rc.lambda_status, LambdaStatus::kClamped);
  EXPECT_GT(rc.applied(3) / 0.3, 0.2);  // measured 0.268: the yaw torque is still delivered
  EXPECT_LT(std::abs(rc.applied(0) - mg), 1e-12);

  const AllocationResult rf = one_step(LambdaGuard::kFallbackToW).allocate(w);
  EXPECT_EQ(rf.lambda_status, LambdaStatus::kFallback);
  EXPECT_LT((rf.ct - clamp.hover_ct()).cwiseAbs().maxCoeff(), 1e-14);  // plain pseudo-inverse
  EXPECT_NEAR(rf.applied(3), 0.0, 1e-14);

  const AllocationResult rn = one_step(LambdaGuard::kNone).allocate(w);
  EXPECT_EQ(rn.lambda_status, LambdaStatus::kOk);
  EXPECT_LT(rn.ct_unsaturated(0), 0.0);  // eq. 20 as printed reverses rotors 1 and 3
}

TEST(Allocation, SingularLambdaFallsBackToWAndNeverReturnsNaN) {
  // Lambda_2 = 0 exactly: c = 1.5 s / sqrt(C_h) = 1.
  const double ch = hand_hover_ct();
  const double K = 1.225 * M_PI * std::pow(0.075, 4) * 392.5 * 392.5;
  const double s = std::sqrt(ch) / 1.5;
  const double tau_psi = s * 0.075 * K / std::sqrt(2.0);
  const auto none = one_step(LambdaGuard::kNone);
  ASSERT_NEAR(none.lambda_diagonal(none.hover_ct(), tau_psi)(1), 0.0, 1e-12);
  const AllocationResult r = none.allocate(Wrench(0.468 * 9.81, 0, 0, tau_psi));
  EXPECT_EQ(r.lambda_status, LambdaStatus::kFallback);
  EXPECT_TRUE(r.ct.allFinite());

  // A sweep of awkward inputs in every mode and guard: everything finite.
  const RotorVec starts[] = {RotorVec::Zero(), RotorVec::Constant(1e-12), RotorVec(1e-3, -1e-3, 0, 5e-4),
                             RotorVec(0.3, -0.3, 0.3, -0.3), RotorVec::Constant(50.0)};
  const Wrench wrenches[] = {Wrench::Zero(), Wrench(0, 0, 0, 1.0), Wrench(0.01, 0.5, -0.5, -0.3),
                             Wrench(-9, 0.2, 0.2, 0.2), Wrench(1e4, -1e3, 1e3, 1e3), Wrench(4.6, 0, 0, -5.0)};
  for (const AllocationMode mode : {AllocationMode::kOneStep, AllocationMode::kConverged}) {
    for (const FixedPointSolver solver : {FixedPointSolver::kNewton, FixedPointSolver::kPicard}) {
      for (const LambdaGuard guard :
           {LambdaGuard::kClampDiagonal, LambdaGuard::kFallbackToW, LambdaGuard::kNone}) {
        AllocatorOptions o = options(mode, YawLaw::kSignedSqrt, guard);
        o.fixed_point_solver = solver;
        const VariablePitchAllocator alloc(QuadrotorParams::paper(), o);
        for (const RotorVec& c0 : starts) {
          for (const Wrench& w : wrenches) {
            const AllocationResult out = alloc.allocate(w, c0);
            EXPECT_TRUE(out.ct_unsaturated.allFinite() && out.ct.allFinite() &&
                        out.applied.allFinite() && out.alpha.allFinite() &&
                        std::isfinite(out.fixed_point_residual))
                << "wrench " << w.transpose() << " ct_prev " << c0.transpose();
          }
        }
      }
    }
  }
}

TEST(Allocation, RcondMinGatesEq20OnTheExactReciprocalConditionOfALambdaInverseATranspose) {
  // At hover with no yaw command Lambda = I, so eq. 20's matrix is A A^T: its reciprocal
  // condition in the 1-norm, computed here from the full inverse, is where rcond_min starts to
  // send the evaluation to the Lambda = W fallback (same C_T here, flagged kFallback).
  const VariablePitchAllocator ref(QuadrotorParams::paper(), AllocatorOptions{});
  const auto& A = ref.constraint_matrix();
  const Mat3 M = A * A.transpose();
  const auto norm1 = [](const Mat3& m) { return m.cwiseAbs().colwise().sum().maxCoeff(); };
  const double rcond = 1.0 / (norm1(M) * norm1(M.inverse()));
  ASSERT_GT(rcond, 0.01);  // ~0.025: well conditioned
  const Wrench hover(0.468 * 9.81, 0.0, 0.0, 0.0);
  for (const double factor : {0.99, 1.01}) {
    AllocatorOptions o = options(AllocationMode::kOneStep, YawLaw::kSignedSqrt, LambdaGuard::kNone);
    o.rcond_min = factor * rcond;
    const VariablePitchAllocator alloc(QuadrotorParams::paper(), o);
    const AllocationResult r = alloc.allocate(hover, alloc.hover_ct());
    EXPECT_EQ(r.lambda_status, factor < 1.0 ? LambdaStatus::kOk : LambdaStatus::kFallback) << factor;
    EXPECT_LT((r.ct_unsaturated - alloc.hover_ct()).cwiseAbs().maxCoeff(), 1e-15) << factor;
  }
}

TEST(Allocation, ZeroYawWeightIsThePlainPseudoInverse) {
  AllocatorOptions o;
  o.yaw_weight = 0.0;
  const VariablePitchAllocator alloc(QuadrotorParams::paper(), o);
  const Wrench w(5.0, 0.1, -0.05, 0.2);
  const AllocationResult r = alloc.allocate(w, RotorVec(0.01, 0.2, 0.03, 0.05));
  const auto& A = alloc.constraint_matrix();
  const RotorVec pinv = A.transpose() * (A * A.transpose()).inverse() * w.head<3>();
  EXPECT_LT((r.ct_unsaturated - pinv).cwiseAbs().maxCoeff(), 1e-15);
}

// --- Numbers shared with tests/python/test_allocation.py (C++ and Python agree) -----------

TEST(Allocation, ReferenceNumbersSharedWithThePythonTests) {
  const Wrench w(5.0, 0.1, -0.05, 0.04);
  const AllocationResult r1 = one_step().allocate(w);
  const AllocationResult rc = converged().allocate(w);
  const RotorVec one_ref(0.056310697654912839, 0.071035391849111312, 0.044464549794073389,
                         0.094727687570790226);
  const RotorVec conv_ref(0.062917742236378749, 0.064428347267645389, 0.051071594375539292,
                          0.088120642989324302);
  EXPECT_LT((r1.ct_unsaturated - one_ref).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT((rc.ct_unsaturated - conv_ref).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_NEAR(r1.applied(3), 0.025218706037840117, 1e-13);
  EXPECT_NEAR(rc.applied(3), 0.015110544949202265, 1e-13);
}

// --- Stateful convenience ------------------------------------------------------------------

TEST(StatefulAllocator, StartsFromHoverAndChainsThePreviousSaturatedCt) {
  const auto alloc = one_step();
  StatefulAllocator st(alloc);
  EXPECT_EQ(st.ct_prev(), alloc.hover_ct());
  const Wrench w1(5.0, 0.1, -0.05, 0.04), w2(9.5, 0.3, 0.0, 0.05);
  const AllocationResult a1 = alloc.allocate(w1, alloc.hover_ct());
  const AllocationResult a2 = alloc.allocate(w2, a1.ct);
  const AllocationResult s1 = st.update(w1);
  EXPECT_EQ(s1.ct, a1.ct);
  const AllocationResult s2 = st.update(w2);
  EXPECT_TRUE(s2.any_saturated);
  EXPECT_EQ(s2.ct_unsaturated, a2.ct_unsaturated);
  EXPECT_EQ(st.ct_prev(), a2.ct);  // rebuilt from the saturated blades
  st.reset();
  EXPECT_EQ(st.ct_prev(), alloc.hover_ct());
  EXPECT_EQ(st.update(w1).ct, a1.ct);
  st.reset(RotorVec::Constant(0.03));
  EXPECT_EQ(st.update(w1).ct, alloc.allocate(w1, RotorVec::Constant(0.03)).ct);
}

TEST(StatefulAllocator, BadInputLeavesTheStateUnchanged) {
  StatefulAllocator st(QuadrotorParams::paper());
  st.update(Wrench(5.0, 0.1, -0.05, 0.04));
  const RotorVec before = st.ct_prev();
  EXPECT_THROW(st.update(Wrench(std::nan(""), 0, 0, 0)), vpflip::InvalidArgument);
  EXPECT_EQ(st.ct_prev(), before);
  EXPECT_THROW(st.reset(RotorVec(0, std::numeric_limits<double>::infinity(), 0, 0)),
               vpflip::InvalidArgument);
  EXPECT_EQ(st.ct_prev(), before);
}

// --- Errors --------------------------------------------------------------------------------

TEST(Allocation, NonFiniteWrenchOrPreviousCtIsRejectedWithNameAndValue) {
  const auto alloc = one_step();
  const double inf = std::numeric_limits<double>::infinity();
  auto message = [&](const Wrench& w, const RotorVec& c) {
    try {
      alloc.allocate(w, c);
    } catch (const vpflip::InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  const std::string m1 = message(Wrench(4.0, 0.0, std::nan(""), 0.0), alloc.hover_ct());
  EXPECT_NE(m1.find("wrench"), std::string::npos) << m1;
  EXPECT_NE(m1.find("nan"), std::string::npos) << m1;
  const std::string m2 = message(Wrench(4.0, 0.0, 0.0, 0.0), RotorVec(0.0, -inf, 0.0, 0.0));
  EXPECT_NE(m2.find("ct_prev"), std::string::npos) << m2;
  EXPECT_NE(m2.find("inf"), std::string::npos) << m2;
}

// Regression of fuzz/fuzz_allocator.cpp (docs/reliability.md): a roll torque of 1.5e239 N m
// gives a finite C_T, but the fixed-point residual (|C_T|^(3/2)) overflowed to inf - inf = NaN
// and was handed out in a result that allocate() returned normally.
TEST(Allocation, AWrenchThatOverflowsAnyPartOfTheResultIsASolverErrorNamingIt) {
  for (const auto& alloc : {one_step(), converged(), converged(FixedPointSolver::kPicard)}) {
    std::string msg = "no exception";
    try {
      alloc.allocate(Wrench(-5.1237902768820635e+132, 1.5367446866899865e+239, 3e-322, 0.0),
                     alloc.hover_ct());
    } catch (const vpflip::SolverError& e) {
      msg = e.what();
    }
    EXPECT_NE(msg.find("allocation overflowed"), std::string::npos) << msg;
  }
  // Just below the overflow the result is finite, saturated, and returned.
  const auto alloc = one_step();
  const AllocationResult r = alloc.allocate(Wrench(0.0, 1e100, 0.0, 0.0), alloc.hover_ct());
  EXPECT_TRUE(std::isfinite(r.fixed_point_residual));
  EXPECT_TRUE(r.alpha_unsaturated.allFinite());
  EXPECT_TRUE(r.any_saturated);
}

TEST(Allocation, InvalidOptionsAndParametersAreRejectedWithNameAndValue) {
  auto expect_message = [](const AllocatorOptions& o, const std::string& name, const std::string& value) {
    try {
      VariablePitchAllocator(QuadrotorParams::paper(), o);
      ADD_FAILURE() << name << " accepted";
    } catch (const vpflip::InvalidArgument& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(name), std::string::npos) << m;
      EXPECT_NE(m.find(value), std::string::npos) << m;
    }
  };
  AllocatorOptions o;
  o.yaw_weight = -1.0;
  expect_message(o, "yaw_weight", "-1");
  o = {};
  o.ct_floor = 0.0;
  expect_message(o, "ct_floor", "0");
  o = {};
  o.lambda_min = 1.5;
  expect_message(o, "lambda_min", "1.5");
  o = {};
  o.max_iterations = 0;
  expect_message(o, "max_iterations", "0");
  o = {};
  o.tolerance = std::nan("");
  expect_message(o, "tolerance", "nan");
  o = {};
  o.relaxation = 0.0;
  expect_message(o, "relaxation", "0");
  QuadrotorParams p = QuadrotorParams::paper();
  p.mass = -1.0;
  EXPECT_THROW(VariablePitchAllocator{p}, vpflip::InvalidArgument);
}

// --- No heap allocation in the control step ------------------------------------------------

TEST(Allocation, AllocateAndUpdateDoNotTouchTheHeap) {
  const auto one = one_step();
  const auto newton = converged();
  const auto picard = converged(FixedPointSolver::kPicard);
  const auto none = one_step(LambdaGuard::kNone);
  StatefulAllocator st(one);
  AllocationResult out;
  const Wrench ws[] = {Wrench(4.6, 0, 0, 0), Wrench(5.0, 0.1, -0.05, 0.04), Wrench(4.6, 0, 0, 0.3),
                       Wrench(100, 1, 1, 1)};
  vpflip::support::HeapCounter counter;
  for (const Wrench& w : ws) {
    one.allocate(w, one.hover_ct(), out);
    newton.allocate(w, one.hover_ct(), out);
    picard.allocate(w, one.hover_ct(), out);
    none.allocate(w, one.hover_ct(), out);
    st.update(w);
  }
  const std::size_t n = counter.allocations();
  EXPECT_EQ(n, 0u);
}

// --- Float against double (the flight computer's scalar) ----------------------------------
// The double reference is evaluated at the float inputs (cast back exactly), so the difference
// is the float arithmetic alone. Its bound: eq. 20 solves with A Lambda^-1 A^T, whose condition
// number is ~40 at Lambda = I (rcond 0.025) and a few times that where Lambda is clamped, so
// C_T carries ~cond * eps_f relative error: tolerances are a few hundred eps_f.

namespace {

using WrenchF = vpflip::WrenchT<float>;
using RotorVecF = vpflip::RotorVecT<float>;
using vpflip::test_support::kEpsF;

/// The wrenches of the paper's runs: hover, climb, roll and pitch torques, the inverted part of
/// a flip (negative thrust, reversed blades), yaw, and saturating commands on either side.
std::vector<Wrench> paper_wrenches() {
  const QuadrotorParams p = QuadrotorParams::paper();
  const double mg = p.mass * p.gravity;
  std::vector<Wrench> ws = {Wrench(mg, 0, 0, 0),        Wrench(mg, 0, 0, 0.05),   Wrench(6.0, 0.2, -0.1, 0.0),
                            Wrench(mg, 0.8, 0, 0),       Wrench(1.0, -0.6, 0.3, 0.02), Wrench(-mg, 0.3, 0, 0),
                            Wrench(-8.0, -0.4, 0.2, 0.01), Wrench(0.0, 0.0, 0.0, 0.0), Wrench(100, 1, 1, 1),
                            Wrench(-100, 0, 0, 0),       Wrench(9.0, 1.5, 0, 0),    Wrench(mg, 0, 0, 0.3)};
  // A flip: thrust from hover through zero to inverted and back, with a roll torque pulse.
  for (int k = 0; k <= 40; ++k) {
    const double s = k / 40.0;
    ws.emplace_back(mg * std::cos(2 * M_PI * s), 0.9 * std::sin(2 * M_PI * s), 0.05 * s, 0.02 * (1 - s));
  }
  return ws;
}

struct AllocErrors {
  double ct = 0, alpha = 0, applied = 0, residual = 0;
  int flag_mismatch = 0, saturated = 0;
};

AllocErrors compare_float_to_double(const AllocatorOptions& o) {
  const VariablePitchAllocator d(QuadrotorParams::paper(), o);
  const vpflip::VariablePitchAllocatorT<float> f(QuadrotorParams::paper(), o);
  AllocErrors e;
  RotorVecF ct_prev_f = f.hover_ct();
  for (const Wrench& w_in : paper_wrenches()) {
    const WrenchF wf = w_in.cast<float>();
    const vpflip::AllocationResultT<float> rf = f.allocate(wf, ct_prev_f);
    const AllocationResult rd = d.allocate(wf.cast<double>(), ct_prev_f.cast<double>());
    const double ct_scale = std::max(rd.ct_unsaturated.cwiseAbs().maxCoeff(), 1e-3);
    e.ct = std::max(e.ct, (rf.ct_unsaturated.cast<double>() - rd.ct_unsaturated).cwiseAbs().maxCoeff() / ct_scale);
    e.alpha = std::max(e.alpha, (rf.alpha.cast<double>() - rd.alpha).cwiseAbs().maxCoeff());
    const double w_scale = std::max(rd.applied.cwiseAbs().maxCoeff(), 1.0);
    e.applied = std::max(e.applied, (rf.applied.cast<double>() - rd.applied).cwiseAbs().maxCoeff() / w_scale);
    e.residual = std::max(e.residual, double(rf.fixed_point_residual));
    for (int i = 0; i < 4; ++i) {
      // A flag may differ only where the blade is within the float error of a bound.
      const double a = rd.alpha_unsaturated(i);
      const double to_bound = std::min(std::abs(a - 0.5235987755982988), std::abs(a + 0.5235987755982988));
      if (rf.saturated(i) != rd.saturated(i) && to_bound > 1e-4) ++e.flag_mismatch;
      e.saturated += rd.saturated(i);
    }
    ct_prev_f = rf.ct;  // chained as in flight
  }
  return e;
}

}  // namespace

TEST(AllocationFloat, FloatAgreesWithDoubleOnThePaperWrenchesIncludingSaturation) {
  for (LambdaGuard guard : {LambdaGuard::kClampDiagonal, LambdaGuard::kFallbackToW}) {
    const AllocErrors e = compare_float_to_double(options(AllocationMode::kOneStep, YawLaw::kSignedSqrt, guard));
    std::cout << "[ float-vs-double one step, eps_f ] ct " << e.ct / kEpsF << " alpha " << e.alpha / kEpsF
              << " applied " << e.applied / kEpsF << " (" << e.saturated << " saturated blades)\n";
    EXPECT_LT(e.ct, 256 * kEpsF);
    EXPECT_LT(e.alpha, 256 * kEpsF);
    EXPECT_LT(e.applied, 256 * kEpsF);
    EXPECT_EQ(e.flag_mismatch, 0);
    EXPECT_GT(e.saturated, 10);  // saturation is exercised (14 blades of the 53 wrenches)
  }
}

TEST(AllocationFloat, FloatConvergedModesReachTheFixedPointWithinTheFloatTolerance) {
  for (FixedPointSolver solver : {FixedPointSolver::kNewton, FixedPointSolver::kPicard}) {
    AllocatorOptions o = options(AllocationMode::kConverged);
    o.fixed_point_solver = solver;
    const AllocErrors e = compare_float_to_double(o);
    std::cout << "[ float-vs-double converged, eps_f ] ct " << e.ct / kEpsF << " alpha " << e.alpha / kEpsF
              << " applied " << e.applied / kEpsF << " max residual " << e.residual << "\n";
    // The float tolerance of r(t) is 1e-6 (allocation.cpp): C_T within ~1e-6 / dr/dt of the
    // double fixed point, i.e. a few 1e-5 relative to C_T ~ 0.06.
    EXPECT_LT(e.ct, 1e-4);
    EXPECT_LT(e.alpha, 1e-4);
    EXPECT_LT(e.applied, 1e-4);
    EXPECT_EQ(e.flag_mismatch, 0);
  }
}

TEST(AllocationFloat, TryAllocateReportsAStatusWhereAllocateThrowsAndLeavesOutUntouched) {
  const vpflip::VariablePitchAllocatorT<float> f(QuadrotorParams::paper());
  const VariablePitchAllocator d(QuadrotorParams::paper());
  vpflip::AllocationResultT<float> out;
  out.iterations = -7;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(f.try_allocate(WrenchF(nan, 0, 0, 0), f.hover_ct(), out), vpflip::AllocationStatus::kNonFiniteInput);
  EXPECT_EQ(f.try_allocate(WrenchF(4.6f, 0, 0, 0), RotorVecF::Constant(nan), out),
            vpflip::AllocationStatus::kNonFiniteInput);
  // 1e30 N overflows the float blade angles and residual (|C_T|^(3/2)).
  EXPECT_EQ(f.try_allocate(WrenchF(1e30f, 1e30f, 0, 1e30f), f.hover_ct(), out), vpflip::AllocationStatus::kOverflow);
  EXPECT_EQ(out.iterations, -7);
  EXPECT_THROW(f.allocate(WrenchF(1e30f, 1e30f, 0, 1e30f), f.hover_ct()), vpflip::SolverError);
  EXPECT_THROW(d.allocate(Wrench(1e300, 1e300, 0, 1e300)), vpflip::SolverError);
  EXPECT_EQ(d.try_allocate(Wrench(1e300, 1e300, 0, 1e300), d.hover_ct(), *std::make_unique<AllocationResult>()),
            vpflip::AllocationStatus::kOverflow);
  // Good input: kOk and exactly the numbers of allocate().
  ASSERT_EQ(f.try_allocate(WrenchF(5.0f, 0.1f, -0.05f, 0.04f), f.hover_ct(), out), vpflip::AllocationStatus::kOk);
  const vpflip::AllocationResultT<float> ref = f.allocate(WrenchF(5.0f, 0.1f, -0.05f, 0.04f), f.hover_ct());
  EXPECT_EQ(out.ct, ref.ct);
  EXPECT_EQ(out.applied, ref.applied);
  // The stateful form keeps its state on a refusal.
  vpflip::StatefulAllocatorT<float> st(f);
  const RotorVecF before = st.ct_prev();
  EXPECT_EQ(st.try_update(WrenchF(nan, 0, 0, 0)), vpflip::AllocationStatus::kNonFiniteInput);
  EXPECT_EQ(st.ct_prev(), before);
  EXPECT_FALSE(st.try_reset(RotorVecF::Constant(nan)));
  EXPECT_EQ(st.try_update(WrenchF(5.0f, 0.1f, 0, 0)), vpflip::AllocationStatus::kOk);
  EXPECT_EQ(st.ct_prev(), st.last().ct);
  EXPECT_TRUE(f.valid());
  EXPECT_TRUE(QuadrotorParams::paper().valid());
  QuadrotorParams bad = QuadrotorParams::paper();
  bad.alpha_min = 0.1;
  EXPECT_FALSE(bad.valid());
  AllocatorOptions bad_o;
  bad_o.lambda_min = 0.0;
  EXPECT_FALSE(bad_o.valid());
  EXPECT_TRUE(AllocatorOptions{}.valid());
}

TEST(AllocationFloat, FloatTryAllocateAndTryUpdateDoNotTouchTheHeap) {
  const vpflip::VariablePitchAllocatorT<float> one(QuadrotorParams::paper());
  AllocatorOptions o = options(AllocationMode::kConverged);
  const vpflip::VariablePitchAllocatorT<float> newton(QuadrotorParams::paper(), o);
  vpflip::StatefulAllocatorT<float> st(one);
  vpflip::AllocationResultT<float> out;
  const WrenchF ws[] = {WrenchF(4.6f, 0, 0, 0), WrenchF(5.0f, 0.1f, -0.05f, 0.04f), WrenchF(-4.6f, 0.3f, 0, 0.3f),
                        WrenchF(100, 1, 1, 1)};
  int ok = 0;
  vpflip::support::HeapCounter counter;
  for (const WrenchF& w : ws) {
    ok += one.try_allocate(w, one.hover_ct(), out) == vpflip::AllocationStatus::kOk;
    ok += newton.try_allocate(w, one.hover_ct(), out) == vpflip::AllocationStatus::kOk;
    ok += st.try_update(w) == vpflip::AllocationStatus::kOk;
  }
  const std::size_t n = counter.allocations();
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(ok, 12);
}
