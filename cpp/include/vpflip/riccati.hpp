#pragma once
/// @file riccati.hpp
/// Per-step continuous algebraic Riccati equation (CARE) of eqs. 26-27,
///
///     A^T X + X A - X B R^-1 B^T X + Q = 0,      K = R^-1 B^T X,
///
/// for the controllers' sizes (6 states, 3 inputs), with fixed-size Eigen types and all workspace
/// made at construction: CareSolver::solve() never touches the heap and never throws.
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
/// symmetric positive semidefinite, and stabilizing (eigenvalues of A - B K in the open left half
/// plane, max Re(lambda) < -stability_margin * ||A - B K||_F). An ill-posed problem is reported as a
/// CareStatus with a reason, never as a number; X() and K() then keep the last good solution.
///
/// A later addition (the backward differential Riccati sweep) sits beside this as its own class.

#include <vpflip/types.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cstdint>
#include <limits>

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
  kQNotPositiveSemidefinite,  ///< Q is not symmetric positive semidefinite
  kNotStabilizable,           ///< (A, B) has an uncontrollable mode with Re(lambda) >= 0
  kImaginaryAxisEigenvalues,  ///< the Hamiltonian has eigenvalues on the imaginary axis
  kNoWarmStart,               ///< kNewtonKleinman was asked for but there is no previous solution
  kWarmStartNotStabilizing,   ///< the previous solution does not stabilize the new (A, B)
  kNoConvergence,             ///< the iteration did not converge within its iteration limit
  kSingularIteration,         ///< a singular matrix was met inside the iteration
  kResidualTooLarge,          ///< converged, but the relative residual exceeds the tolerance
  kNotPositiveSemidefinite,   ///< the computed X is not symmetric positive semidefinite
  kNotStabilizing,            ///< A - B K has an eigenvalue outside the open left half plane
};

/// Static, human-readable text of a status (never allocated).
const char* to_string(CareStatus status) noexcept;
/// Static name of a method ("auto", "sign", "doubling", "newton_kleinman").
const char* to_string(CareMethod method) noexcept;
/// True for statuses that mean invalid input (NaN/inf, R not SPD, Q not SPSD): the throwing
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
  /// with a relative guard against eigenvalues that are on the axis up to rounding.
  double stability_margin = 1e-12;
  /// Relative tolerance on asymmetry of Q and R, and on negative pivots of Q and X [-].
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

  /// Throws InvalidArgument naming the first option out of range.
  void validate() const;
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
  /// (for asymmetry the entry and the asymmetry; for definiteness row = col = -1 and the most
  /// negative pivot of a pivoted LDL^T factorization).
  const char* quantity = nullptr;
  int row = -1;
  int col = -1;
  double value = 0.0;
  /// Static text of status.
  const char* message = "no solve has run yet";
};

namespace detail {

/// LU factorization with partial pivoting of a small fixed-size matrix, written for sizes
/// 6 .. 21 where Eigen's PartialPivLU spends most of its time in blocked kernels (packing,
/// triangular_solve_matrix) meant for large matrices. Column-major; every inner loop is a
/// contiguous axpy or dot product.
template <int K>
class DenseLU {
 public:
  using Mat = Eigen::Matrix<double, K, K>;
  /// Factors P A = L U. False when a pivot is below K eps max|A| (numerically singular).
  bool compute(const Mat& A) noexcept;
  /// B <- A^-1 B.
  template <int C>
  void solve_in_place(Eigen::Matrix<double, K, C>& B) const noexcept;
  /// B <- A^-T B.
  template <int C>
  void solve_transposed_in_place(Eigen::Matrix<double, K, C>& B) const noexcept;
  /// log |det A|.
  double log_abs_det() const noexcept;
  /// min |U(k,k)| / max |U(k,k)|, a cheap conditioning indicator.
  double pivot_ratio() const noexcept;

 private:
  void solve_column(double* b) const noexcept;
  void solve_column_transposed(double* b) const noexcept;
  Mat lu_;
  double inv_diag_[K];  ///< 1 / U(k,k)
  int piv_[K];
};

/// Lyapunov operator X -> Ac^T X + X Ac restricted to symmetric X, as a dense system in the
/// P = N(N+1)/2 upper-triangular unknowns (21 for N = 6), LU-factored with partial pivoting.
template <int N>
class SymmetricLyapunovKron {
 public:
  static constexpr int P = N * (N + 1) / 2;
  using MatN = Eigen::Matrix<double, N, N>;
  /// Builds and factors the operator of Ac. False when it is numerically singular
  /// (Ac has eigenvalues with lambda_i + lambda_j = 0).
  bool factor(const MatN& Ac) noexcept;
  /// Solves Ac^T X + X Ac = C for symmetric X (C symmetric) with the last factorization.
  void solve(const MatN& C, MatN& X) const noexcept;

 private:
  Eigen::Matrix<double, P, P> op_;
  DenseLU<P> lu_;
};

}  // namespace detail

/// Fixed-size CARE solver (Model/Data split: options at construction, all workspace inside,
/// about 25 kB for 6x3). One solver per control loop (not thread-safe); consecutive solves of a
/// slowly varying problem warm-start from each other. Instantiated for <6, 3> (CareSolver);
/// other sizes need one line in riccati.cpp.
template <int N, int M>
class CareSolverT {
 public:
  static constexpr int kStates = N;
  static constexpr int kInputs = M;
  using MatA = Eigen::Matrix<double, N, N>;
  using MatB = Eigen::Matrix<double, N, M>;
  using MatR = Eigen::Matrix<double, M, M>;
  using MatK = Eigen::Matrix<double, M, N>;
  using MatH = Eigen::Matrix<double, 2 * N, 2 * N>;

  /// Throws InvalidArgument when options are out of range (the only place that can throw).
  explicit CareSolverT(const CareOptions& options = CareOptions());

  /// Solves eq. 26/27 for (A, B, Q, R); Q symmetric PSD, R symmetric PD (asymmetry within
  /// symmetry_tolerance is symmetrized away). Returns the status (also in report()).
  /// On success X() and K() hold the new solution; on failure they keep the last good one.
  /// No heap allocation, no exceptions.
  CareStatus solve(const MatA& A, const MatB& B, const MatA& Q, const MatR& R) noexcept;

  /// Stabilizing solution X of the last successful solve (zero before the first).
  const MatA& X() const noexcept { return X_; }
  /// Gain K = R^-1 B^T X of the last successful solve; u = -K x (eqs. 24-25).
  const MatK& K() const noexcept { return K_; }
  /// True once any solve succeeded (X() and K() are then meaningful).
  bool has_solution() const noexcept { return has_solution_; }
  bool ok() const noexcept { return report_.status == CareStatus::kOk; }
  CareStatus status() const noexcept { return report_.status; }
  const CareReport& report() const noexcept { return report_; }

  /// Forgets the previous solution: the next kAuto solve is cold.
  void reset() noexcept;
  const CareOptions& options() const noexcept { return options_; }
  /// Throws InvalidArgument when options are out of range.
  void set_options(const CareOptions& options);

 private:
  // --- one pass of each method; each leaves its candidate in Xc_ and returns a status ---
  CareStatus run_newton(bool warm, int& steps) noexcept;
  void extrapolate() noexcept;  ///< Xc_ from X_, X_prev_, X_prev2_
  CareStatus run_sign(int& iterations) noexcept;
  CareStatus run_doubling(int& iterations) noexcept;
  CareStatus run_method(CareMethod method) noexcept;
  CareStatus validate_inputs(const MatA& A, const MatB& B, const MatA& Q, const MatR& R) noexcept;
  /// Residual pieces for Xc_: AtX_, V_, XGX_, Kc_, Res_, residual_, denominator_.
  void evaluate() noexcept;
  /// Accept or reject the evaluated Xc_ (PSD, stabilizing, residual).
  CareStatus check_candidate() noexcept;
  /// Lyapunov certificate that X > 0 and max Re eig(Ac) < -margin (negLyap = -(Ac^T X + X Ac)).
  bool stability_certified(const MatA& Ac, const MatA& X, const MatA& negLyap) noexcept;
  /// max Re eig(Ac) < -stability_margin * ||Ac||_F from the eigenvalues.
  bool eigenvalues_stable(const MatA& Ac) noexcept;
  bool positive_semidefinite(const MatA& S, double tolerance) noexcept;
  /// Classifies a failure: stabilizability (PBH) and imaginary-axis Hamiltonian eigenvalues.
  CareStatus diagnose(CareStatus numerical_failure) noexcept;
  void build_hamiltonian() noexcept;

  CareOptions options_;
  CareReport report_;

  // Problem data (validated copies) and derived quantities.
  MatA A_, Q_;
  MatB B_;
  MatR R_;
  Eigen::LLT<MatR> Rchol_;  ///< R = L L^T
  MatR Linv_;               ///< L^-1
  MatK W_;                  ///< L^-1 B^T, so G = W^T W
  MatA G_;                  ///< B R^-1 B^T
  MatH H_;                  ///< Hamiltonian (built only when a cold method runs)
  // Cache of the last validated Q and R (the controllers pass the same weights every step).
  MatA Q_seen_;
  MatR R_seen_;
  bool weights_valid_ = false;

  // Candidate and its residual pieces.
  MatA Xc_, AtX_, XGX_, Res_, Ac_, D_, T1_, T2_, T3_;
  MatK V_, Kc_;
  double residual_ = 0.0;
  double denominator_ = 0.0;
  bool dichotomy_ = false;  ///< a cold iteration converged this solve (H has no axis eigenvalue)
  bool factor_valid_ = false;  ///< lyap_ holds the operator of a recent closed loop
  bool factor_stale_ = false;  ///< its chord steps contracted poorly: refactor next time
  MatA X_prev_, X_prev2_;      ///< the solutions before X_ (extrapolation of warm starts)
  int consecutive_ok_ = 0;     ///< how many of X_, X_prev_, X_prev2_ are consecutive successes

  // Method workspace.
  detail::SymmetricLyapunovKron<N> lyap_;
  detail::DenseLU<N> lu_n_;
  detail::DenseLU<2 * N> lu_2n_;
  Eigen::LDLT<MatA> ldlt_;
  Eigen::LLT<MatH> llt_2n_;
  Eigen::RealSchur<MatA> schur_n_;
  Eigen::RealSchur<MatH> schur_2n_;
  MatH Z_, Zinv_;
  MatA E_, Gk_, Hk_;

  // Accepted solution.
  MatA X_;
  MatK K_;
  bool has_solution_ = false;
};

/// The controllers' solver: 6 states, 3 inputs (eqs. 22-23).
using CareSolver = CareSolverT<6, 3>;

/// Relative residual used to accept solutions:
///   ||A^T X + X A - X G X + Q||_F / (||A^T X||_F + ||X A||_F + ||X G X||_F + ||Q||_F),
/// with G = B R^-1 B^T and X G X evaluated as V^T V, V = L^-1 B^T X (R = L L^T), which avoids the
/// cancellation of forming G explicitly when R is badly scaled. 0 when the denominator is 0 and
/// so is the numerator. Requires R symmetric positive definite (returns NaN otherwise).
double care_relative_residual(const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R,
                              const Mat6& X);

/// Offline convenience: the stabilizing solution X of eq. 26/27 for the 6x3 system.
/// Throws InvalidArgument for invalid input (NaN/inf, R not SPD, Q not SPSD; the message names the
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

extern template class CareSolverT<6, 3>;

}  // namespace vpflip
