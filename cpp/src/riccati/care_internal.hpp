#pragma once
// Private: the pieces the CARE sources (cpp/src/riccati/care_*.cpp) share. CareSolverT
// (riccati/care.hpp) keeps its data in a detail::CareWorkspace; the algorithms are free function
// templates over it, each defined in the file of its concept and instantiated there for every
// size of VPFLIP_CARE_SIZES (6x3, and the dynamic size):
//   care_solver.cpp    validate_inputs, evaluate, closed_loop, run_method, solve()
//   care_candidate.cpp the candidate checks (stability certificate, eigenvalues, check_candidate)
//   care_newton.cpp    run_newton (warm Newton-Kleinman and the polishing of cold results)
//   care_sign.cpp      run_sign (matrix sign function)
//   care_doubling.cpp  run_doubling (SDA)
//   care_diagnose.cpp  diagnose (why every method failed)
//
// Numerical notes (why the code looks the way it does):
//  - X G X is always formed as V^T V with V = L^-1 B^T X (R = L L^T). Forming G = B R^-1 B^T and
//    multiplying X G X loses up to 1e-9 relative accuracy on the stiff weight range of the tests
//    (R entries 1e-2 .. 1e4, |B| ~ 1e3): the Newton polishing then stalls at that level. The Gram
//    form is accurate to ~1e-13 and is also cheaper (two 3x6 products instead of two 6x6).
//  - Newton steps are taken in residual-correction form, (A - B K)^T D + D (A - B K) = -Res(X),
//    X <- X + D (mathematically Newton-Kleinman; numerically it refines to the rounding level).
//  - Stability of A - B K is certified by Lyapunov's theorem when possible: with X > 0 and
//    -(Ac^T X + X Ac) > tau I, every eigenvalue has Re(lambda) <= -tau / (2 ||X||). Two 6x6
//    Cholesky factorizations instead of an eigenvalue decomposition; the eigenvalues are computed
//    only when the certificate fails (e.g. Q and X G X leave a direction unweighted). Every
//    accepted solution is certified; a warm start only when it is far from a solution.
//  - Speed (6x3, measured in bench/bench_care.cpp): the per-step path is warm Newton-Kleinman
//    from the time-extrapolated previous solutions (warm-start residual ~1e-7 instead of ~1e-3
//    at 1 kHz), with the 21x21 Lyapunov LU reused across steps (chord steps, ~2.7 substitutions
//    and ~0.1 factorizations per step). Small LUs are hand-written (DenseLU): Eigen's
//    PartialPivLU spends most of its time in blocked kernels at these sizes.
//  - All workspace is fixed-size (or dynamic with fixed storage) and lives in the solver;
//    nothing below allocates. Sizes are taken from the matrices (rows()), which are
//    compile-time constants for the fixed sizes, so those loops still unroll.

#include <vpflip/riccati/care.hpp>

#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace vpflip::care_impl {

template <int N, int M, class S>
using Workspace = detail::CareWorkspace<N, M, S>;

// Every instantiated size and scalar (N, M, S): X(N, M, S) for each. Adding one is one entry
// here (and its DenseLU sizes in linalg/dense_lu.cpp, its Lyapunov operator in
// lyapunov_kron.cpp).
#if defined(VPFLIP_FLIGHT_SIZES_ONLY)
// The flight computer's build (docs/embedded.md): the controllers' size only. The dynamic size
// is for offline use; some of Eigen's kernels it instantiates (QR, Schur) reference the heap.
#define VPFLIP_CARE_SIZES(X) X(6, 3, double) X(6, 3, float)
#else
#define VPFLIP_CARE_SIZES(X) X(6, 3, double) X(Eigen::Dynamic, Eigen::Dynamic, double) X(6, 3, float)
#endif

template <class S>
constexpr S kEps = std::numeric_limits<S>::epsilon();
template <class S>
constexpr S kInf = std::numeric_limits<S>::infinity();

// The iterations' own thresholds, per scalar (the options' tolerances are in CareOptions). The
// double values are the measured ones the files explain; the float ones keep the same relation
// to float's eps (1.2e-7): convergence tests at ~100 eps, tests meant at sqrt(eps) at sqrt(eps),
// the diagnosis's loose tolerances a few decades above the float rounding of its eigenvalues.
template <class S>
struct Thresholds;
template <>
struct Thresholds<double> {
  static constexpr double kSignTolerance = 1e-12;   // sign: converged (relative change)
  static constexpr double kSignFloor = 1e-6;        // sign: below this, stagnation is the floor
  static constexpr double kDoublingTolerance = 1e-8;  // SDA: ||E_k||_1 ~ sqrt(eps)
  static constexpr double kPivotRatio = 1e-8;       // SDA: A - gamma I well conditioned
  static constexpr double kAxisTolerance = 1e-6;    // diagnosis: |Re lambda(H)| / ||H||
  static constexpr double kUncontrollableTolerance = 1e-7;  // diagnosis: PBH sigma_min
};
template <>
struct Thresholds<float> {
  static constexpr float kSignTolerance = 1e-5f;     // ~84 eps
  static constexpr float kSignFloor = 1e-3f;
  static constexpr float kDoublingTolerance = 3e-4f;  // sqrt(eps) = 3.5e-4
  static constexpr float kPivotRatio = 3e-4f;
  static constexpr float kAxisTolerance = 1e-2f;
  static constexpr float kUncontrollableTolerance = 1e-3f;
};

// Real parts of the eigenvalues of a matrix from its real Schur form T (quasi-triangular).
template <typename DerivedT, typename DerivedRe>
void schur_real_parts(const Eigen::MatrixBase<DerivedT>& T, Eigen::MatrixBase<DerivedRe>& re) {
  const int K = static_cast<int>(T.rows());
  for (int i = 0; i < K;) {
    if (i + 1 < K && T(i + 1, i) != 0) {
      using S = typename DerivedT::Scalar;
      const S p = S(0.5) * (T(i, i) + T(i + 1, i + 1));
      const S h = S(0.5) * (T(i, i) - T(i + 1, i + 1));
      const S disc = h * h + T(i, i + 1) * T(i + 1, i);
      const S r = disc > S(0) ? std::sqrt(disc) : S(0);
      re(i) = p + r;
      re(i + 1) = p - r;
      i += 2;
    } else {
      re(i) = T(i, i);
      i += 1;
    }
  }
}

// S <- (S + S^T) / 2 in place (an expression S = 0.5 * (S + S.transpose()) would alias).
template <typename Derived>
void symmetrize(Eigen::MatrixBase<Derived>& S) {
  const int K = static_cast<int>(S.rows());
  for (int j = 0; j < K; ++j) {
    for (int i = 0; i < j; ++i) {
      const typename Derived::Scalar v = typename Derived::Scalar(0.5) * (S(i, j) + S(j, i));
      S(i, j) = v;
      S(j, i) = v;
    }
  }
}

template <typename Derived>
typename Derived::Scalar norm1(const Eigen::MatrixBase<Derived>& m) {
  return m.cwiseAbs().colwise().sum().maxCoeff();
}

// w.G = B R^-1 B^T = W^T W and w.Z = J H = [[-Q, -A^T], [-A, G]] (J = [[0, I], [-I, 0]]): the
// symmetric form of the Hamiltonian, with the same determinant as H. The start of the sign and
// doubling iterations.
template <int N, int M, class S>
void build_jh(Workspace<N, M, S>& w) noexcept {
  const int n = w.n();
  w.G.noalias() = w.W.transpose() * w.W;
  w.Z.resize(2 * n, 2 * n);
  w.Z.template topLeftCorner<N, N>(n, n) = -w.Q;
  w.Z.template topRightCorner<N, N>(n, n) = -w.A.transpose();
  w.Z.template bottomLeftCorner<N, N>(n, n) = -w.A;
  w.Z.template bottomRightCorner<N, N>(n, n) = w.G;
}

// --- care_solver.cpp ---------------------------------------------------------------------

/// Checks A, B (finite) and Q, R (linalg/definiteness.hpp) and copies them into w; the weights
/// are validated only when they change. Fills rep.quantity/row/col/value on failure.
template <int N, int M, class S>
CareStatus validate_inputs(Workspace<N, M, S>& w, const CareOptions& o, CareReport& rep,
                           const typename Workspace<N, M, S>::MatA& A,
                           const typename Workspace<N, M, S>::MatB& B,
                           const typename Workspace<N, M, S>::MatA& Q,
                           const typename Workspace<N, M, S>::MatR& R) noexcept;
/// Residual pieces for w.Xc: AtX, V, XGX, Res, residual, denominator.
template <int N, int M, class S>
void evaluate(Workspace<N, M, S>& w) noexcept;
/// The gain and closed loop of the evaluated w.Xc: Kc = R^-1 B^T X, Ac = A - B Kc (formed once
/// per evaluation, and only where a factorization or a certificate needs them).
template <int N, int M, class S>
void closed_loop(Workspace<N, M, S>& w) noexcept;
/// One pass of a method, its Newton polishing and the candidate check; fills rep's counters.
template <int N, int M, class S>
CareStatus run_method(Workspace<N, M, S>& w, const CareOptions& o, CareReport& rep,
                      CareMethod method) noexcept;

// --- care_candidate.cpp ------------------------------------------------------------------

/// Lyapunov certificate that w.Xc > 0 and max Re eig(w.Ac) < -margin, for the evaluated w.Xc
/// and its closed loop (closed_loop); may use w.T1.
template <int N, int M, class S>
bool stability_certified(Workspace<N, M, S>& w, const CareOptions& o) noexcept;
/// max Re eig(Ac) < -stability_margin * ||Ac||_F from the eigenvalues.
template <int N, int M, class S>
bool eigenvalues_stable(Workspace<N, M, S>& w, const CareOptions& o,
                        const typename Workspace<N, M, S>::MatA& Ac) noexcept;
/// Accept or reject the evaluated w.Xc (PSD, stabilizing, residual).
template <int N, int M, class S>
CareStatus check_candidate(Workspace<N, M, S>& w, const CareOptions& o) noexcept;

// --- one pass of each method; each leaves its candidate in w.Xc and returns a status ---

/// Newton-Kleinman from the previous solution (warm) or from w.Xc (polishing a cold result).
template <int N, int M, class S>
CareStatus run_newton(Workspace<N, M, S>& w, const CareOptions& o, CareReport& rep, bool warm,
                      int& steps) noexcept;
template <int N, int M, class S>
CareStatus run_sign(Workspace<N, M, S>& w, const CareOptions& o, int& iterations) noexcept;
template <int N, int M, class S>
CareStatus run_doubling(Workspace<N, M, S>& w, const CareOptions& o, int& iterations) noexcept;
/// Classifies a failure: stabilizability (PBH) and imaginary-axis Hamiltonian eigenvalues.
template <int N, int M, class S>
CareStatus diagnose(Workspace<N, M, S>& w, CareStatus numerical_failure) noexcept;

}  // namespace vpflip::care_impl
