#pragma once
// Private: the pieces the CARE sources (cpp/src/riccati/care_*.cpp) share. CareSolverT
// (riccati/care.hpp) keeps its data in a detail::CareWorkspace; the algorithms are free function
// templates over it, each defined in the file of its concept and instantiated there for every
// size of VPFLIP_CARE_SIZES (6x3, and the dynamic size):
//   care_solver.cpp    validate_inputs, evaluate, the candidate checks, run_method, solve()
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
//    only when the certificate fails (e.g. Q and X G X leave a direction unweighted).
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

template <int N, int M>
using Workspace = detail::CareWorkspace<N, M>;

// Every instantiated size (N, M): X(N, M) for each. Adding a size is one entry here.
#define VPFLIP_CARE_SIZES(X) X(6, 3) X(Eigen::Dynamic, Eigen::Dynamic)

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Real parts of the eigenvalues of a matrix from its real Schur form T (quasi-triangular).
template <typename DerivedT, typename DerivedRe>
void schur_real_parts(const Eigen::MatrixBase<DerivedT>& T, Eigen::MatrixBase<DerivedRe>& re) {
  const int K = static_cast<int>(T.rows());
  for (int i = 0; i < K;) {
    if (i + 1 < K && T(i + 1, i) != 0.0) {
      const double p = 0.5 * (T(i, i) + T(i + 1, i + 1));
      const double h = 0.5 * (T(i, i) - T(i + 1, i + 1));
      const double disc = h * h + T(i, i + 1) * T(i + 1, i);
      const double r = disc > 0.0 ? std::sqrt(disc) : 0.0;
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
      const double v = 0.5 * (S(i, j) + S(j, i));
      S(i, j) = v;
      S(j, i) = v;
    }
  }
}

template <typename Derived>
double norm1(const Eigen::MatrixBase<Derived>& m) {
  return m.cwiseAbs().colwise().sum().maxCoeff();
}

// w.G = B R^-1 B^T = W^T W and w.Z = J H = [[-Q, -A^T], [-A, G]] (J = [[0, I], [-I, 0]]): the
// symmetric form of the Hamiltonian, with the same determinant as H. The start of the sign and
// doubling iterations.
template <int N, int M>
void build_jh(Workspace<N, M>& w) noexcept {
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
template <int N, int M>
CareStatus validate_inputs(Workspace<N, M>& w, const CareOptions& o, CareReport& rep,
                           const typename Workspace<N, M>::MatA& A,
                           const typename Workspace<N, M>::MatB& B,
                           const typename Workspace<N, M>::MatA& Q,
                           const typename Workspace<N, M>::MatR& R) noexcept;
/// Residual pieces for w.Xc: AtX, V, XGX, Kc, Res, residual, denominator.
template <int N, int M>
void evaluate(Workspace<N, M>& w) noexcept;
/// Lyapunov certificate that X > 0 and max Re eig(Ac) < -margin (negLyap = -(Ac^T X + X Ac)).
template <int N, int M>
bool stability_certified(const Workspace<N, M>& w, const CareOptions& o,
                         const typename Workspace<N, M>::MatA& Ac,
                         const typename Workspace<N, M>::MatA& X,
                         const typename Workspace<N, M>::MatA& negLyap) noexcept;
/// max Re eig(Ac) < -stability_margin * ||Ac||_F from the eigenvalues.
template <int N, int M>
bool eigenvalues_stable(Workspace<N, M>& w, const CareOptions& o,
                        const typename Workspace<N, M>::MatA& Ac) noexcept;
/// Accept or reject the evaluated w.Xc (PSD, stabilizing, residual).
template <int N, int M>
CareStatus check_candidate(Workspace<N, M>& w, const CareOptions& o) noexcept;
/// One pass of a method, its Newton polishing and the candidate check; fills rep's counters.
template <int N, int M>
CareStatus run_method(Workspace<N, M>& w, const CareOptions& o, CareReport& rep,
                      CareMethod method) noexcept;

// --- one pass of each method; each leaves its candidate in w.Xc and returns a status ---

/// Newton-Kleinman from the previous solution (warm) or from w.Xc (polishing a cold result).
template <int N, int M>
CareStatus run_newton(Workspace<N, M>& w, const CareOptions& o, CareReport& rep, bool warm,
                      int& steps) noexcept;
template <int N, int M>
CareStatus run_sign(Workspace<N, M>& w, const CareOptions& o, int& iterations) noexcept;
template <int N, int M>
CareStatus run_doubling(Workspace<N, M>& w, const CareOptions& o, int& iterations) noexcept;
/// Classifies a failure: stabilizability (PBH) and imaginary-axis Hamiltonian eigenvalues.
template <int N, int M>
CareStatus diagnose(Workspace<N, M>& w, CareStatus numerical_failure) noexcept;

}  // namespace vpflip::care_impl
