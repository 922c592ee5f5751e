#pragma once
/// @file allocation.hpp
/// Variable-pitch blade-pitch allocation, paper section 2, eqs. 8-21:
///
///   wrench (T, tau_phi, tau_theta, tau_psi)
///     -> thrust coefficients C_T by the augmented pseudo-inverse of eq. 20
///     -> blade angles alpha by eq. 21
///     -> saturation to [alpha_min, alpha_max] with per-rotor flags
///     -> C_T rebuilt from the saturated blades (the inverse of eq. 21)
///     -> the applied wrench rebuilt by eq. 12 (with eq. 10's pitch row and the yaw law).
///
/// Model/Data split: VariablePitchAllocator holds validated parameters and options and is
/// immutable; allocate() writes into a caller-owned AllocationResult and never touches the heap.
/// StatefulAllocator is the PX4-style convenience that remembers the previous C_T.
///
/// Scalar: the allocator is a class template over the scalar S of the step
/// (VariablePitchAllocatorT<S>, AllocationResultT<S>, StatefulAllocatorT<S>), instantiated for
/// float and double in allocation.cpp; the plain names are the double ones. Parameters and
/// options stay double (configuration, validated at construction); the values the step uses
/// are converted to S once, at construction. The double step computes exactly what it did
/// before templating.
///
/// Errors: try_allocate() / try_update() never throw and return an AllocationStatus; they are
/// the step of a build without exceptions. allocate() / update() and the throwing constructor
/// (InvalidArgument, SolverError naming the values) exist when exceptions are enabled
/// (VPFLIP_HAS_EXCEPTIONS); without exceptions the constructor records whether the parameters
/// and options are valid (valid()) and every try_ call on an invalid allocator is refused.
///
/// Notation (paper): a = (-1, 1, -1, 1) are the yaw signs of the rotors (eqs. 11, 14);
/// s = sqrt(2) tau_psi / (R K) is the scaled yaw command (eq. 14); f(C_T) the scaled yaw
/// torque; Lambda(C_T) = W - W_yaw (s - f(C_T)) F(C_T) (after eq. 19) with W = I.
/// The constraint matrix A of eq. 13 has the one-dimensional null space n = (1, -1, 1, -1)/2,
/// which is exactly the direction along which eq. 15 trades thrust effort for yaw torque.

#include <vpflip/detail/exceptions.hpp>
#include <vpflip/params.hpp>
#include <vpflip/types.hpp>

#include <Eigen/Core>

namespace vpflip {

/// The rotor yaw-torque law (reading "allocation.yaw_law", docs/readings.md).
enum class YawLaw {
  /// f(C_T) = sum_i a_i C_Ti sqrt|C_Ti|: the signed law of eqs. 12 and 14 on which the
  /// derivative of eq. 17 (and so eq. 20) is built. Default.
  kSignedSqrt,
  /// f(C_T) = sum_i a_i |C_Ti|^(3/2): eq. 11 as printed. It differs from the signed law only
  /// for reversed thrust (C_Ti < 0), where it keeps the rotor's drag torque in the same
  /// direction (the physical behaviour of a rotor that keeps spinning the same way). Eq. 17 is
  /// then taken as the derivative of this f: F_ii = 1.5 a_i / sqrt|C_Ti| (no sign factor).
  kAbsThreeHalves,
};

/// How many updates of eq. 20 one call makes (reading "allocation.mode").
enum class AllocationMode {
  /// One update of eq. 20 per call with Lambda evaluated at the previous C_T, as in the paper
  /// (the discretised form after eq. 20). Closed-loop results then depend on the step size. Default.
  kOneStep,
  /// Solve eq. 20 to its fixed point C_T = G(C_T) inside one call, i.e. the KKT point of the
  /// optimisation problem of eq. 15, independent of the step size (see FixedPointSolver).
  kConverged,
};

/// How kConverged finds the fixed point of eq. 20 (reading "allocation.fixed_point_solver").
enum class FixedPointSolver {
  /// Default. Every G(C_T) of eq. 20 satisfies A C_T = zeta, so on the constraint set
  /// C_T = C_p + t n (C_p = A^+ zeta) the fixed-point condition C_T = G(C_T) is the scalar
  /// equation r(t) = n^T Lambda(C_T) C_T = 0 (Lambda C_T in the range of A^T). It is solved by
  /// Newton's method safeguarded by bisection on a bracket, warm-started at n^T ct_prev.
  /// Needs no inverse of Lambda, so it reaches the fixed point also where Lambda is indefinite.
  kNewton,
  /// Relaxed Picard iteration of eq. 20 itself: C_1 = G(ct_prev), then
  /// C_{k+1} = C_k + relaxation (G(C_k) - C_k), with the LambdaGuard applied at every step.
  /// The plain iteration (relaxation = 1) contracts with factor about
  /// -W_yaw (9/16) (sum_i sqrt|C_Ti|)^2, which exceeds 1 in magnitude above about 8.3 N total
  /// thrust; where the guard is active at the limit, the limit is not a fixed point of eq. 20.
  kPicard,
};

/// What to do when Lambda(C_T) is unusable (reading "allocation.lambda_guard").
/// Lambda is diagonal: Lambda_ii = 1 - W_yaw (s - f(C_T)) F_ii(C_T). It goes through zero, and
/// eq. 20 through a pole, when the yaw error s - f is large against sqrt|C_Ti|/1.5 (at hover,
/// |tau_psi| > 0.164 N m) and near every zero crossing of a C_Ti (a flip).
/// Whatever the guard, a non-finite Lambda or an ill-conditioned A Lambda^-1 A^T
/// (reciprocal condition < rcond_min) makes that evaluation fall back to Lambda = W (= I),
/// the plain pseudo-inverse, and the result says so (LambdaStatus::kFallback).
enum class LambdaGuard {
  /// Default. Lambda_ii <- max(Lambda_ii, lambda_min): Lambda stays positive definite, so each
  /// update of eq. 20 remains a weighted minimum-norm solution of A C_T = zeta, and the yaw
  /// torque keeps being (partly) delivered where the literal formula has a pole. Where no
  /// entry is clamped it is exactly eq. 20.
  kClampDiagonal,
  /// Any Lambda_ii < lambda_min: use Lambda = W for this call (the yaw torque is then not
  /// allocated at all for that call; in one-step mode from a symmetric C_T it stays so).
  kFallbackToW,
  /// Eq. 20 as printed: indefinite Lambda is used as it is; only the universal checks above apply.
  kNone,
};

/// Which branch of the Lambda guard an evaluation of eq. 20 took.
enum class LambdaStatus {
  kOk,        ///< Lambda as printed (after eq. 19)
  kClamped,   ///< at least one diagonal entry raised to lambda_min (LambdaGuard::kClampDiagonal)
  kFallback,  ///< Lambda = W used for this evaluation
};

/// Options of the allocator. Defaults follow the paper where it says something.
struct AllocatorOptions {
  /// Yaw-torque law used in f, F of eqs. 14, 17 and in the rebuilt wrench (eq. 12).
  YawLaw yaw_law = YawLaw::kSignedSqrt;
  /// One update of eq. 20 per call (paper) or its fixed point.
  AllocationMode mode = AllocationMode::kOneStep;
  /// W_yaw of eq. 15 [-]; the paper sets 1. Must be finite and >= 0 (0: plain pseudo-inverse,
  /// the yaw torque is ignored). W itself is the identity, as in the paper.
  double yaw_weight = 1.0;
  /// Floor on |C_Ti| inside F(C_T) of eq. 17, which is infinite at C_Ti = 0 [-]
  /// (reading "allocation.ct_floor"): F_ii uses 1/sqrt(max(|C_Ti|, ct_floor)). 1e-3 is 1.6 % of
  /// the hover C_T (0.0612), about 0.24 deg of blade angle from zero thrust; it caps
  /// |F_ii| at 47.4. f(C_T) itself is never floored. Must be > 0.
  double ct_floor = 1e-3;
  /// Guard against a singular or indefinite Lambda (see LambdaGuard).
  LambdaGuard lambda_guard = LambdaGuard::kClampDiagonal;
  /// Smallest accepted diagonal entry of Lambda [-] (W_ii = 1) for kClampDiagonal (the clamp
  /// value) and kFallbackToW (the threshold). 0.1 bounds the weight ratio between rotors that
  /// the clamp can create. Must be in (0, 1].
  double lambda_min = 0.1;
  /// Smallest reciprocal condition number (1-norm estimate) of A Lambda^-1 A^T accepted before
  /// falling back to Lambda = W [-]. Its value with Lambda = I is 0.025. Must be in [0, 1).
  double rcond_min = 1e-10;
  /// kConverged: solver for the fixed point of eq. 20.
  FixedPointSolver fixed_point_solver = FixedPointSolver::kNewton;
  /// kConverged: maximum number of evaluations of the fixed-point residual (Newton, including
  /// the bracket search) or of eq. 20 (Picard). Must be >= 1.
  int max_iterations = 100;
  /// kConverged: converged when |r(t)| = |n^T Lambda(C_T) C_T| <= tolerance (Newton) or when
  /// ||G(C_T) - C_T||_inf <= tolerance (Picard) [-, units of C_T]. Must be > 0.
  double tolerance = 1e-12;
  /// kConverged with kPicard: relaxation factor in (0, 1] (1 = plain iteration of eq. 20).
  /// 0.5 contracts for every factor rho < 3 of the linearised map (the plain one needs rho < 1).
  double relaxation = 0.5;

  /// True when every option is in range (the checks of validate(), without exceptions).
  bool valid() const noexcept;
#if VPFLIP_HAS_EXCEPTIONS
  /// Throws InvalidArgument naming the first option out of range.
  void validate() const;
#endif

  /// Every option as f(name, member pointer, doc): the one list of the bindings and [allocation].
  template <class F>
  static void fields(F&& f) {
    f("yaw_law", &AllocatorOptions::yaw_law, "yaw-torque law of eqs. 11/14 (reading 'yaw_law')");
    f("mode", &AllocatorOptions::mode, "one update of eq. 20 per call (paper) or its fixed point");
    f("yaw_weight", &AllocatorOptions::yaw_weight, "W_yaw of eq. 15 [-]");
    f("ct_floor", &AllocatorOptions::ct_floor, "floor on |C_T| in F of eq. 17 [-]");
    f("lambda_guard", &AllocatorOptions::lambda_guard, "handling of a singular or indefinite Lambda");
    f("lambda_min", &AllocatorOptions::lambda_min, "smallest accepted Lambda_ii [-]");
    f("rcond_min", &AllocatorOptions::rcond_min,
      "smallest accepted reciprocal condition of A Lambda^-1 A^T [-]");
    f("fixed_point_solver", &AllocatorOptions::fixed_point_solver, "CONVERGED: Newton or Picard");
    f("max_iterations", &AllocatorOptions::max_iterations, "CONVERGED: evaluation budget [-]");
    f("tolerance", &AllocatorOptions::tolerance, "CONVERGED: residual tolerance [-]");
    f("relaxation", &AllocatorOptions::relaxation, "PICARD: relaxation in (0, 1] [-]");
  }
};

/// What a non-throwing allocation returned.
enum class AllocationStatus {
  kOk,                    ///< out written in full
  kNonFiniteInput,        ///< wrench or ct_prev not finite; out not written
  kOverflow,              ///< a part of the result was not finite (huge inputs); out not written
  kInvalidConfiguration,  ///< the allocator's parameters or options are invalid; out not written
};

/// The output of one allocation. Fixed size; written in place by allocate().
template <class S>
struct AllocationResultT {
  /// C_T rebuilt from the saturated blades by the inverse of eq. 21 [-]. This is the
  /// "previous C_T" to pass to the next call (reading "allocation.previous_ct").
  RotorVecT<S> ct = RotorVecT<S>::Zero();
  /// C_T from eq. 20 before saturation [-].
  RotorVecT<S> ct_unsaturated = RotorVecT<S>::Zero();
  /// Blade angles after saturation to [alpha_min, alpha_max] [rad].
  RotorVecT<S> alpha = RotorVecT<S>::Zero();
  /// Blade angles of eq. 21 before saturation [rad].
  RotorVecT<S> alpha_unsaturated = RotorVecT<S>::Zero();
  /// The wrench actually applied: eq. 12 (with eq. 10's pitch row) at ct [N, N m].
  WrenchT<S> applied = WrenchT<S>::Zero();
  /// The wrench requested [N, N m].
  WrenchT<S> commanded = WrenchT<S>::Zero();
  /// Per-rotor flag: the blade angle of eq. 21 was outside [alpha_min, alpha_max].
  Eigen::Matrix<bool, kNumRotors, 1> saturated = Eigen::Matrix<bool, kNumRotors, 1>::Constant(false);
  /// Any rotor saturated.
  bool any_saturated = false;
  /// Evaluations made: 1 in one-step mode; residual (Newton) or eq. 20 (Picard) evaluations
  /// in converged mode.
  int iterations = 0;
  /// One-step mode: always true (one update was asked for and made). Converged mode: the
  /// tolerance was reached within max_iterations.
  bool converged = false;
  /// |n^T Lambda(C) C| at C = ct_unsaturated, with Lambda as printed (after eq. 19) [-]:
  /// zero exactly at the fixed point of eq. 20 (C = G(C)); in one-step mode it measures how far
  /// the single update is from that fixed point.
  S fixed_point_residual = S(0);
  /// The Lambda-guard branch of the (last) evaluation of eq. 20 (kOk in Newton mode, which
  /// never inverts Lambda).
  LambdaStatus lambda_status = LambdaStatus::kOk;
};
using AllocationResult = AllocationResultT<double>;

/// The variable-pitch allocator of eqs. 8-21. Immutable after construction; allocate() is
/// const, re-entrant and allocation-free.
template <class S>
class VariablePitchAllocatorT {
 public:
  using Scalar = S;
  using RotorVecS = RotorVecT<S>;
  using WrenchS = WrenchT<S>;
  using Result = AllocationResultT<S>;
  static constexpr int kRotors = kNumRotors;
  static constexpr int kConstraints = 3;  ///< rows of A in eq. 13: T, tau_phi, tau_theta

  /// Copies params and options. With exceptions: validates them (InvalidArgument on bad
  /// values). Without: records the result of the same checks in valid().
  explicit VariablePitchAllocatorT(const QuadrotorParams& params,
                                   const AllocatorOptions& options = AllocatorOptions{});

  /// False when the parameters or options given at construction were invalid (only possible
  /// without exceptions; such an allocator refuses every try_allocate()).
  bool valid() const noexcept { return valid_; }

  /// One allocation (the pipeline in the file comment), never throwing.
  /// @param wrench  commanded (T [N], tau_phi, tau_theta, tau_psi [N m])
  /// @param ct_prev the previous C_T [-], normally the previous result's `ct` (rebuilt from
  ///                the saturated blades); hover_ct() for the first call
  /// @param out     written in full when the status is kOk, untouched otherwise
  AllocationStatus try_allocate(const WrenchS& wrench, const RotorVecS& ct_prev, Result& out) const noexcept;

#if VPFLIP_HAS_EXCEPTIONS
  /// One allocation as try_allocate(). Throws InvalidArgument when wrench or ct_prev is not
  /// finite, SolverError if the result is not finite (only reachable through overflow of huge
  /// inputs).
  void allocate(const WrenchS& wrench, const RotorVecS& ct_prev, Result& out) const;
  /// Value-returning convenience of allocate().
  Result allocate(const WrenchS& wrench, const RotorVecS& ct_prev) const;
  /// allocate() from hover_ct().
  Result allocate(const WrenchS& wrench) const;
#endif

  /// Hover C_T: four equal m g / (4 K) (eq. 8 with T = m g) [-].
  RotorVecS hover_ct() const;
  /// Eq. 21: alpha = 1.5 lambda + 6 C_T / (sigma C_l_alpha) [rad] (no saturation).
  RotorVecS alpha_from_ct(const RotorVecS& ct) const;
  /// Inverse of eq. 21: C_T = sigma C_l_alpha / 2 (alpha / 3 - lambda / 2) [-].
  RotorVecS ct_from_alpha(const RotorVecS& alpha) const;
  /// Eq. 12 with the pitch row of eq. 10: (T, tau_phi, tau_theta, tau_psi) [N, N m] from C_T,
  /// with the yaw law of the options (eq. 11 for kAbsThreeHalves).
  WrenchS wrench_from_ct(const RotorVecS& ct) const;
  /// f(C_T) of eq. 14 (signed law) or eq. 11 scaled by sqrt(2)/(R K) (abs law) [-].
  S yaw_function(const RotorVecS& ct) const;
  /// Diagonal of Lambda(C_T) = W - W_yaw (s - f(C_T)) F(C_T) as printed (no guard), with
  /// s = sqrt(2) tau_psi / (R K) [-]. F uses the ct_floor of the options.
  RotorVecS lambda_diagonal(const RotorVecS& ct, S tau_psi) const;
  /// Saturate blade angles to [alpha_min, alpha_max] [rad].
  RotorVecS saturate(const RotorVecS& alpha) const;

  /// The constraint matrix A of eq. 13 (K included) [N per unit C_T].
  const Eigen::Matrix<S, 3, 4>& constraint_matrix() const { return A_; }
  /// K = rho pi R^4 omega_ss^2 of eq. 8 [N].
  S thrust_scale() const { return K_; }
  /// Total thrust with every blade at alpha_min [N] (about -10.0 N for the paper's vehicle).
  S min_total_thrust() const;
  /// Total thrust with every blade at alpha_max [N] (about 9.09 N for the paper's vehicle).
  S max_total_thrust() const;

  const QuadrotorParams& params() const { return params_; }
  const AllocatorOptions& options() const { return options_; }

 private:
  /// What one solve produced before the result is written.
  struct Solve {
    RotorVecS ct;
    RotorVecS alpha_unsaturated;
    S fixed_point_residual;
    LambdaStatus status;
    int iterations;
    bool converged;
  };
  /// Eq. 20 (one step or converged) and eq. 21; false when any part is not finite.
  bool solve(const WrenchS& wrench, const RotorVecS& ct_prev, Solve& st) const;
  /// Saturation and the rebuilt wrench into out.
  void finish(const WrenchS& wrench, const Solve& st, Result& out) const;
  /// One evaluation of eq. 20 at ct_eval with the guard; returns G(ct_eval).
  RotorVecS eq20(const Vec3T<S>& zeta, S s, const RotorVecS& ct_eval, LambdaStatus& status) const;
  /// r(t) = n^T Lambda(C) C at C = C_p + t n, and dr/dt.
  void residual(const RotorVecS& ct_p, S s, S t, S& r, S& drdt) const;
  /// Newton solve of r(t) = 0; returns C on the constraint set.
  RotorVecS solve_newton(const RotorVecS& ct_p, S s, S t0, int& iterations, bool& converged) const;
  /// Relaxed Picard iteration of eq. 20.
  RotorVecS solve_picard(const Vec3T<S>& zeta, S s, const RotorVecS& ct_prev, int& iterations,
                         bool& converged, LambdaStatus& status) const;
  /// F_ii(C) C_i and its derivative d(F_ii C_i)/dC_i (with the floor), per rotor.
  void floored_gradient(const RotorVecS& ct, RotorVecS& p, RotorVecS& dp) const;
  /// Exact gradient of f: g_i = df/dC_i.
  RotorVecS yaw_gradient(const RotorVecS& ct) const;
  /// The floored F(C_T) diagonal of eq. 17.
  RotorVecS F_diagonal(const RotorVecS& ct) const;
  S scaled_yaw(S tau_psi) const;  ///< s = sqrt(2) tau_psi / (R K)

  QuadrotorParams params_;
  AllocatorOptions options_;
  bool valid_ = true;
  // The configuration the step uses, in S (converted once here; for double the values
  // themselves).
  S K_ = S(0);          ///< [N]
  S sigma_cla_ = S(0);  ///< sigma C_l_alpha [1/rad]
  S inflow_ = S(0);     ///< lambda of eq. 21 [-]
  S rotor_radius_ = S(0);  ///< R [m]
  S alpha_min_ = S(0), alpha_max_ = S(0);  ///< blade-angle bounds [rad]
  S yaw_weight_ = S(0), ct_floor_ = S(0), lambda_min_ = S(0), rcond_min_ = S(0);
  S tolerance_ = S(0), relaxation_ = S(0);
  Eigen::Matrix<S, 3, 4> A_ = Eigen::Matrix<S, 3, 4>::Zero();      ///< eq. 13
  Eigen::Matrix<S, 4, 3> A_pinv_ = Eigen::Matrix<S, 4, 3>::Zero(); ///< A^T (A A^T)^-1 (W = I)
};
using VariablePitchAllocator = VariablePitchAllocatorT<double>;

/// PX4-style convenience: remembers the previous C_T between calls.
/// The first update() starts from hover C_T = m g / (4 K) on every rotor; update() allocates
/// nothing.
template <class S>
class StatefulAllocatorT {
 public:
  using Allocator = VariablePitchAllocatorT<S>;
  using Result = AllocationResultT<S>;

  explicit StatefulAllocatorT(const Allocator& allocator);
  StatefulAllocatorT(const QuadrotorParams& params,
                     const AllocatorOptions& options = AllocatorOptions{});

  /// Forget the past: the next update starts from hover.
  void reset();
  /// The next update starts from ct [-]; false (state unchanged) when ct is not finite.
  bool try_reset(const RotorVecT<S>& ct) noexcept;
  /// Allocate `wrench` [N, N m] from the remembered C_T; on kOk remember the new `ct` and the
  /// result (last()); otherwise the state is unchanged. Never throws.
  AllocationStatus try_update(const WrenchT<S>& wrench) noexcept;
#if VPFLIP_HAS_EXCEPTIONS
  /// The next update starts from ct [-] (InvalidArgument when not finite).
  void reset(const RotorVecT<S>& ct);
  /// Allocate `wrench` [N, N m] from the remembered C_T, remember the new `ct`, return the result.
  /// On an exception the state is unchanged.
  const Result& update(const WrenchT<S>& wrench);
#endif

  /// The C_T the next update starts from [-].
  const RotorVecT<S>& ct_prev() const { return ct_prev_; }
  /// The result of the last update (all zero before the first).
  const Result& last() const { return last_; }
  const Allocator& allocator() const { return allocator_; }

 private:
  Allocator allocator_;
  RotorVecT<S> ct_prev_;
  Result last_;
};
using StatefulAllocator = StatefulAllocatorT<double>;

extern template class VariablePitchAllocatorT<float>;
extern template class VariablePitchAllocatorT<double>;
extern template class StatefulAllocatorT<float>;
extern template class StatefulAllocatorT<double>;

}  // namespace vpflip
