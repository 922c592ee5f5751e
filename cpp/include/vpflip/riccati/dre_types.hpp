#pragma once
/// @file riccati/dre_types.hpp
/// The plain data shared by the backward DRE sweep (riccati/dre.hpp) and its result, the gain
/// schedule (riccati/gain_schedule.hpp): sizes, the tracking weights of section 5, which
/// subsystem and integrator, the sweep's counters. Eigen only (no SUNDIALS).

#include <vpflip/types.hpp>

namespace vpflip {

/// Sizes of one tracking subsystem of section 5.
static constexpr int kDreStateDim = 6;   ///< n: [xi; xidot]
static constexpr int kDreInputDim = 3;   ///< m: three (virtual) inputs
static constexpr int kDreOutputDim = 3;  ///< p: y = C x = xi, C = [I 0]
/// Unknowns of the sweep: the 21 upper-triangle entries of K, then s (6).
static constexpr int kDrePackedDim = 21 + kDreStateDim;

/// Weights of one tracking subsystem (section 5), all on the output y = C x (3 x 3).
/// Units follow the cost J_s: Q on the error [1/(unit of y)^2], R on the input
/// [1/(unit of u)^2], F on the final error [1/(unit of y)^2] (the paper gives them unitless).
struct TrackingWeights {
  Mat3 Q = Mat3::Identity();  ///< error weight, symmetric positive definite
  Mat3 R = Mat3::Identity();  ///< input weight, symmetric positive definite
  Mat3 F = Mat3::Identity();  ///< final-error weight, symmetric positive semi-definite

  /// Section 6-1, translation: Q_t = 10000 I, R_t = 0.1 I, F_t = I.
  static TrackingWeights translation_paper();
  /// Section 6-1, attitude (orientation): Q_o = 1000 I, R_o = 0.1 I, F_o = I.
  static TrackingWeights attitude_paper();

  /// Throws InvalidArgument "<which>.Q must be symmetric positive definite, ..." naming the
  /// smallest eigenvalue (or the asymmetry, or the non-finite entry). F may be singular
  /// (F = 0 drops the final cost; eq. 50 then gives K(t_f) = 0). The tolerance policy is that
  /// of linalg/definiteness.hpp with its default kDefinitenessTolerance.
  void validate(const char* which = "weights") const;

  /// Every field as f(name, member pointer, doc).
  template <class F>
  static void fields(F&& f) {
    f("Q", &TrackingWeights::Q, "error weight (3 x 3), symmetric positive definite");
    f("R", &TrackingWeights::R, "input weight (3 x 3), symmetric positive definite");
    f("F", &TrackingWeights::F, "final-error weight (3 x 3), symmetric positive semi-definite");
  }
};

/// Which subsystem of section 5 a problem or schedule belongs to.
enum class DreSubsystem {
  kTranslation,  ///< x_t = [xi1; xi1dot]; (A_t, B_t) of eq. 22 (constant); r = xi1_ref(t)
  kAttitude,     ///< x_o = [xi2; xi2dot]; (A_o, B_o) of eq. 23 at x_ref(t); r = xi2_ref(t)
  kCustom,       ///< any other (A(t), B(t), r(t)), e.g. the LTI problem used for checks
};
const char* to_string(DreSubsystem s);

/// Integrator of the sweep.
enum class DreMethod {
  kCvodesBdf,  ///< CVODES, variable-order variable-step BDF, dense Newton. Default.
  kRk4,        ///< classical RK4 with a fixed step (DreOptions::rk4_step).
};
const char* to_string(DreMethod m);

/// Counters of one sweep.
struct DreStats {
  long steps = 0;             ///< accepted steps
  long rhs_evals = 0;         ///< right-hand side evaluations (CVODES's, plus one per stored step)
  long jac_evals = 0;         ///< Jacobian evaluations (analytic or difference quotient)
  long linear_setups = 0;     ///< LU factorisations
  long nonlinear_iters = 0;   ///< Newton iterations
  long nonlinear_fails = 0;   ///< Newton convergence failures
  long error_test_fails = 0;  ///< local error test failures
  int last_order = 0;         ///< BDF order of the last step (4 for RK4)
};

}  // namespace vpflip
