#pragma once
/// @file riccati/care.hpp
/// Per-step continuous algebraic Riccati equation (CARE) of eqs. 26-27,
///
///     A^T X + X A - X B R^-1 B^T X + Q = 0,      K = R^-1 B^T X,
///
/// with all workspace made at construction: CareSolverT::solve() never touches the heap and never
/// throws. Sizes: the controllers' (6 states, 3 inputs) as a fixed-size instantiation
/// (CareSolver), and any n <= kCareMaxStates (12) states with 1 <= m <= n inputs in one
/// dynamic-size instantiation (CareSolverDynamic) whose matrices have fixed storage for 12.
/// Scalars: double, and float for the controllers' size (CareSolverT<6, 3, float>, the flight
/// library in single precision, with the tolerances of CareOptions::single_precision();
/// docs/embedded.md).
/// Q is any symmetric matrix: positive semidefinite (the controllers' weights) or indefinite,
/// where the stabilizing solution exists whenever (A, B) is stabilizable and the Hamiltonian has
/// no eigenvalue on the imaginary axis (Zhou, Doyle & Glover 1996, Thm. 13.7).
///
/// Methods (CareMethod):
///  - kDoubling: structure-preserving doubling algorithm (SDA, Chu, Fan & Lin 2005) on the
///    Cayley transform of the Hamiltonian H = [[A, -G], [-Q, -A^T]] (G = B R^-1 B^T), with the
///    Cayley parameter |det H|^(1/2N). The default cold method (the fastest measured here).
///  - kSign: matrix sign function of H by determinant-scaled Newton iteration on the symmetric
///    matrix J H; the cold fallback.
///  - kNewtonKleinman: Newton-Kleinman from the previous solution (warm start), extrapolated
///    in time from the last solutions. Each step solves the Lyapunov equation
///    (A - B K)^T D + D (A - B K) = -Res(X) as a symmetric Kronecker system of N(N+1)/2
///    unknowns (21 for N = 6); by default the LU factorization of that system is reused from
///    the previous control step while it contracts well (simplified Newton).
///  - kAuto (default): warm Newton-Kleinman when a previous solution exists, else the primary
///    cold method; falls back to the primary, then to the other cold method, when the warm start
///    is not stabilizing or Newton does not converge.
/// Every cold result is polished by Newton steps, and every result is checked before it is
/// accepted: finite, relative residual <= residual_tolerance (definition at care_relative_residual),
/// symmetric (positive semidefinite when Q is), and stabilizing (eigenvalues of A - B K in the open left half
/// plane, max Re(lambda) < -stability_margin * ||A - B K||_F). An ill-posed problem is reported as a
/// CareStatus with a reason, never as a number; X() and K() then keep the last good solution.
///
/// The backward differential Riccati sweep sits beside this in riccati/dre.hpp.

#include <vpflip/config_error.hpp>
#include <vpflip/riccati/detail/care_workspace.hpp>
#include <vpflip/types.hpp>

#include <cstdint>
#include <limits>
#include <type_traits>

namespace vpflip {

/// Which algorithm solves the CARE.
enum class CareMethod : std::uint8_t {
  kAuto,            ///< warm Newton-Kleinman if possible, else the primary cold method, with fallbacks
  kSign,            ///< matrix sign function of the Hamiltonian, then Newton polishing
  kDoubling,        ///< structure-preserving doubling (SDA), then Newton polishing
  kNewtonKleinman,  ///< Newton-Kleinman from the previous solution only (no fallback)
};

/// Outcome of a CARE solve. Everything but kOk is a failure; the reasons are ordered roughly from
/// bad input, through ill-posed problems, to numerical failures.
enum class CareStatus : std::uint8_t {
  kOk,                        ///< solution accepted
  kNotSolved,                 ///< no solve has run yet
  kNonFiniteInput,            ///< an entry of A, B, Q or R is NaN or infinite
  kRNotPositiveDefinite,      ///< R is not symmetric positive definite
  kQNotSymmetric,             ///< Q is not symmetric
  kNotStabilizable,           ///< (A, B) has an uncontrollable mode with Re(lambda) >= 0
  kImaginaryAxisEigenvalues,  ///< the Hamiltonian has eigenvalues on the imaginary axis
  kNoWarmStart,               ///< kNewtonKleinman was asked for but there is no previous solution
  kWarmStartNotStabilizing,   ///< the previous solution does not stabilize the new (A, B)
  kNoConvergence,             ///< the iteration did not converge within its iteration limit
  kSingularIteration,         ///< a singular matrix was met inside the iteration
  kResidualTooLarge,          ///< converged, but the relative residual exceeds the tolerance
  kNotPositiveSemidefinite,   ///< the computed X is not symmetric positive semidefinite
  kNotStabilizing,            ///< A - B K has an eigenvalue outside the open left half plane
  kWrongSize,                 ///< an input's shape does not match the solver's states and inputs
  /// The solver was made with sizes or options out of range. Only without exceptions
  /// (-fno-exceptions), where the constructor cannot throw: config_error() says which.
  kInvalidConfiguration,
};

/// Static, human-readable text of a status (never allocated).
const char* to_string(CareStatus status) noexcept;
/// Static name of a method ("auto", "sign", "doubling", "newton_kleinman").
const char* to_string(CareMethod method) noexcept;
/// True for statuses that mean invalid input (NaN/inf, R not SPD, Q not symmetric, a wrong
/// shape): the throwing
/// interface maps them to InvalidArgument, the others to SolverError.
bool is_input_error(CareStatus status) noexcept;

/// Tuning of CareSolver. Defaults suit the controllers; validate() checks ranges.
struct CareOptions {
  CareMethod method = CareMethod::kAuto;
  /// Cold method used by kAuto (kDoubling or kSign); the other one is the last fallback.
  CareMethod primary = CareMethod::kDoubling;
  /// kAuto only: start Newton-Kleinman from the previous solution when there is one.
  bool warm_start = true;
  /// Accept a solution when its relative residual (care_relative_residual) is at most this [-].
  double residual_tolerance = 1e-10;
  /// Warm Newton-Kleinman stops once the relative residual is at most this [-] (or stagnates).
  double refine_tolerance = 1e-12;
  /// Newton polishing after a cold method stops at this relative residual [-] (or stagnation).
  double polish_tolerance = 1e-14;
  /// Require max Re(eig(A - B K)) < -stability_margin * ||A - B K||_F [-]. Open left half plane
  /// with a relative guard against eigenvalues that are on the axis up to rounding (a few eps
  /// ||A - B K||; 1e-14 is about 45 eps). 1e-12 refused CAREX 14 at eps = 1e-6, whose stabilizing
  /// closed loop has Re(lambda) = -5e-13 (1.2e-13 relative), which SciPy solves.
  double stability_margin = 1e-14;
  /// Relative tolerances of the input validation (linalg/definiteness.hpp, same policy and
  /// default as kDefinitenessTolerance) [-]: Q and R are symmetric when
  /// max |M - M^T| <= symmetry_tolerance * max |M|; Q is PSD when its smallest eigenvalue is
  /// >= -psd_tolerance * max |lambda|, R is PD when it is > psd_tolerance * max |lambda|.
  /// psd_tolerance also bounds the negative LDL^T pivots of a computed X (relative to
  /// max |X(i,i)|) when its Lyapunov certificate fails.
  double symmetry_tolerance = 1e-10;
  double psd_tolerance = 1e-10;
  /// Warm solves start from the previous solve's Lyapunov factorization (chord steps), and
  /// refactor only when a chord step contracts by less than 10x.
  bool reuse_factorization = true;
  /// Warm solves start from the polynomial extrapolation of the last 2-3 solutions
  /// (2 X1 - X2, or 3 X1 - 3 X2 + X3) unless the plain previous solution has a smaller residual.
  bool extrapolate_warm_start = true;
  /// Iteration limits. Warm Newton-Kleinman must converge within max_newton_steps (chord and
  /// Newton steps together) or it is abandoned for a cold method (bounded time per step).
  int max_newton_steps = 8;
  int max_sign_iterations = 60;
  int max_doubling_iterations = 60;

  /// The first option out of range (ok() when none is), as plain data.
  ConfigError check() const noexcept;
#if defined(__cpp_exceptions)
  /// Throws InvalidArgument naming the first option out of range.
  void validate() const { throw_if_error(check()); }
#endif

  /// The defaults above for single precision: every tolerance that the double defaults put
  /// within a few hundred eps of 1e-16 moved to the same multiple of float's eps (1.2e-7):
  /// residual_tolerance 1e-4, refine_tolerance 1e-6, polish_tolerance 1e-7,
  /// stability_margin 5e-6 (45 eps, as 1e-14 is for double), symmetry_tolerance and
  /// psd_tolerance 1e-5; the rest as for double.
  static CareOptions single_precision() noexcept;
  /// The defaults for the scalar S: CareOptions() for double, single_precision() for float.
  template <class S>
  static CareOptions defaults_for() noexcept {
    static_assert(std::is_same_v<S, double> || std::is_same_v<S, float>, "float or double");
    if constexpr (std::is_same_v<S, float>) {
      return single_precision();
    } else {
      return CareOptions();
    }
  }

  /// Every option as f(name, member pointer, doc): the one list the bindings use.
  template <class F>
  static void fields(F&& f) {
    f("method", &CareOptions::method, "auto (warm Newton-Kleinman, then cold with fallbacks) or one method");
    f("primary", &CareOptions::primary, "the cold method of auto (doubling or sign)");
    f("warm_start", &CareOptions::warm_start, "auto: start Newton-Kleinman from the previous solution");
    f("reuse_factorization", &CareOptions::reuse_factorization, "warm solves reuse the Lyapunov LU");
    f("extrapolate_warm_start", &CareOptions::extrapolate_warm_start, "warm starts extrapolated in time");
    f("residual_tolerance", &CareOptions::residual_tolerance, "accept a relative residual up to this [-]");
    f("refine_tolerance", &CareOptions::refine_tolerance, "warm Newton stops at this residual [-]");
    f("polish_tolerance", &CareOptions::polish_tolerance, "cold results are polished to this residual [-]");
    f("stability_margin", &CareOptions::stability_margin, "max Re eig(A - B K) < -margin ||A - B K|| [-]");
    f("symmetry_tolerance", &CareOptions::symmetry_tolerance, "relative asymmetry accepted in Q and R [-]");
    f("psd_tolerance", &CareOptions::psd_tolerance, "relative eigenvalue tolerance of Q >= 0 and R > 0 [-]");
    f("max_newton_steps", &CareOptions::max_newton_steps, "warm Newton-Kleinman step budget");
    f("max_sign_iterations", &CareOptions::max_sign_iterations, "sign-function iteration budget");
    f("max_doubling_iterations", &CareOptions::max_doubling_iterations, "doubling iteration budget");
  }
};

/// What the last solve did. Plain data; message points to static text.
struct CareReport {
  CareStatus status = CareStatus::kNotSolved;
  /// The method that produced the accepted solution, or the last one tried on failure.
  CareMethod method = CareMethod::kAuto;
  /// Iterations of that method (sign / doubling steps, or Newton-Kleinman steps when warm).
  int iterations = 0;
  /// Newton polishing steps after a cold method (0 for a warm Newton-Kleinman solve).
  int newton_steps = 0;
  /// Factorizations of the 21x21 Lyapunov operator (the rest of the Newton steps reused one).
  int factorizations = 0;
  /// Relative residual of the returned (or last rejected) X; NaN when none was computed.
  double residual = std::numeric_limits<double>::quiet_NaN();
  /// Newton-Kleinman was tried from the previous solution.
  bool warm_started = false;
  /// A fallback method ran after the first choice failed.
  bool fell_back = false;
  /// Why the first choice failed when fell_back is true (kOk otherwise).
  CareStatus first_failure = CareStatus::kOk;
  /// For input errors: the offending quantity ("A", "B", "Q", "R"), the entry and its value
  /// (for asymmetry the entry and the asymmetry; for definiteness row = col = -1 and the
  /// smallest eigenvalue of the symmetric part, linalg/definiteness.hpp).
  const char* quantity = nullptr;
  int row = -1;
  int col = -1;
  double value = 0.0;
  /// Static text of status.
  const char* message = "no solve has run yet";
};

/// CARE solver (Model/Data split: options at construction, all workspace inside, about 25 kB
/// for 6x3 and 190 kB for the dynamic size in double). One solver per control loop (not
/// thread-safe); consecutive solves of a slowly varying problem warm-start from each other.
/// Instantiated for <6, 3> (CareSolver), <Eigen::Dynamic, Eigen::Dynamic> (CareSolverDynamic,
/// sizes given at construction) and <6, 3, float>; another size or scalar needs one line in
/// VPFLIP_CARE_SIZES (cpp/src/riccati/care_internal.hpp).
template <int N, int M, class S = double>
class CareSolverT {
 public:
  static constexpr int kStates = N;  ///< Eigen::Dynamic for the dynamic-size solver
  static constexpr int kInputs = M;
  using Scalar = S;
  using MatA = typename detail::CareWorkspace<N, M, S>::MatA;
  using MatB = typename detail::CareWorkspace<N, M, S>::MatB;
  using MatR = typename detail::CareWorkspace<N, M, S>::MatR;
  using MatK = typename detail::CareWorkspace<N, M, S>::MatK;

  /// Fixed sizes. Options out of range throw InvalidArgument (the only place that can throw);
  /// without exceptions they are kept in config_error() and every solve returns
  /// kInvalidConfiguration.
  explicit CareSolverT(const CareOptions& options = CareOptions::defaults_for<S>());
  /// Any size: `states` in [1, kCareMaxStates], `inputs` in [1, states] (for a fixed-size
  /// solver they must be N and M). A size or option out of range is refused as above.
  CareSolverT(int states, int inputs, const CareOptions& options = CareOptions::defaults_for<S>());

  /// The first size or option out of range (ok() when none is).
  static ConfigError check(int states, int inputs, const CareOptions& options) noexcept;
  /// What the constructor refused (always ok() with exceptions, which throw instead).
  const ConfigError& config_error() const noexcept { return config_error_; }

  int states() const noexcept { return w_.n(); }
  int inputs() const noexcept { return w_.m(); }

  /// Solves eq. 26/27 for (A, B, Q, R); Q symmetric, R symmetric PD, as decided by
  /// linalg/definiteness.hpp with symmetry_tolerance and psd_tolerance (asymmetry within
  /// symmetry_tolerance is symmetrized away). Returns the status (also in report()).
  /// On success X() and K() hold the new solution; on failure they keep the last good one.
  /// Inputs whose shapes are not (states, states), (states, inputs), ... give kWrongSize.
  /// No heap allocation, no exceptions.
  CareStatus solve(const MatA& A, const MatB& B, const MatA& Q, const MatR& R) noexcept;

  /// Stabilizing solution X of the last successful solve (zero before the first).
  const MatA& X() const noexcept { return w_.X; }
  /// Gain K = R^-1 B^T X of the last successful solve; u = -K x (eqs. 24-25).
  const MatK& K() const noexcept { return w_.K; }
  /// True once any solve succeeded (X() and K() are then meaningful).
  bool has_solution() const noexcept { return w_.has_solution; }
  bool ok() const noexcept { return report_.status == CareStatus::kOk; }
  CareStatus status() const noexcept { return report_.status; }
  const CareReport& report() const noexcept { return report_; }

  /// Forgets the previous solution: the next kAuto solve is cold.
  void reset() noexcept;
  /// Makes X the previous solution the next solve warm-starts from (e.g. the stabilizing
  /// solution of a double-precision solve, for a float solver whose cold methods fail on a
  /// badly scaled problem: mixed precision, docs/embedded.md). X() is then X, K() stays that of
  /// the last solve until the next one succeeds. False (and nothing changes) when X is not
  /// finite or not of the solver's size.
  bool seed(const MatA& X) noexcept;
  const CareOptions& options() const noexcept { return options_; }
  /// Replaces the options when they are in range; returns what was refused (ok() if nothing).
  /// Without exceptions, valid options also mend a solver whose options were refused.
  ConfigError try_set_options(const CareOptions& options) noexcept;
#if defined(__cpp_exceptions)
  /// Throws InvalidArgument when options are out of range.
  void set_options(const CareOptions& options) { throw_if_error(try_set_options(options)); }
#endif

 private:
  CareOptions options_;
  CareReport report_;
  ConfigError config_error_;
  bool size_refused_ = false;  ///< the refusal was of the sizes (options cannot mend it)
  /// Problem data, candidate, method workspace and the accepted solution (internal; the
  /// algorithms are free functions over it in cpp/src/riccati/).
  detail::CareWorkspace<N, M, S> w_;
};

/// The controllers' solver: 6 states, 3 inputs (eqs. 22-23).
using CareSolver = CareSolverT<6, 3>;
/// Any size up to kCareMaxStates states, chosen at construction.
using CareSolverDynamic = CareSolverT<Eigen::Dynamic, Eigen::Dynamic>;

/// Relative residual used to accept solutions:
///   ||A^T X + X A - X G X + Q||_F / (||A^T X||_F + ||X A||_F + ||X G X||_F + ||Q||_F),
/// with G = B R^-1 B^T and X G X evaluated as V^T V, V = L^-1 B^T X (R = L L^T), which avoids the
/// cancellation of forming G explicitly when R is badly scaled. 0 when the denominator is 0 and
/// so is the numerator. Requires R symmetric positive definite (returns NaN otherwise).
double care_relative_residual(const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R,
                              const Mat6& X);

/// Offline convenience: the stabilizing solution X of eq. 26/27 for the 6x3 system.
/// Throws InvalidArgument for invalid input (NaN/inf, R not SPD, Q not symmetric; the message names the
/// quantity and value) and SolverError for a problem without stabilizing solution or a numerical
/// failure (the message gives the reason).
Mat6 care(const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R,
          const CareOptions& options = CareOptions());

/// Like care(), returning the gain K = R^-1 B^T X as well.
struct CareSolution {
  Mat6 X;
  Mat36 K;
  CareReport report;
};
CareSolution care_solve(const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R,
                        const CareOptions& options = CareOptions());

/// The dynamic-size forms of care_relative_residual, care and care_solve: A (n, n), B (n, m),
/// Q (n, n), R (m, m) with n <= kCareMaxStates and 1 <= m <= n (a shape out of that range is an
/// InvalidArgument naming the matrix and its shape). The 6x3 problem gives the same X as the
/// fixed-size solver.
double care_relative_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                              const Eigen::MatrixXd& X);
struct CareSolutionDynamic {
  Eigen::MatrixXd X;
  Eigen::MatrixXd K;
  CareReport report;
};
CareSolutionDynamic care_solve(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                               const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                               const CareOptions& options = CareOptions());

extern template class CareSolverT<6, 3>;
extern template class CareSolverT<Eigen::Dynamic, Eigen::Dynamic>;
extern template class CareSolverT<6, 3, float>;

}  // namespace vpflip
