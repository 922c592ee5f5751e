#pragma once
/// @file riccati/detail/care_workspace.hpp
/// Internal: the data of one CareSolverT (riccati/care.hpp), here only because the solver holds
/// it by value (fixed storage, made at construction, so solve() never allocates). Plain data: the
/// algorithms over it are free functions private to the library (cpp/src/riccati/care_*.cpp).
/// Nothing outside vpflip's sources may read or write it.

#include <vpflip/linalg/detail/dense_lu.hpp>
#include <vpflip/riccati/detail/care_sizes.hpp>
#include <vpflip/riccati/detail/lyapunov_kron.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

namespace vpflip::detail {

/// N states and M inputs, each a size or Eigen::Dynamic (then up to kCareMaxStates), in the
/// scalar S (float or double).
template <int N, int M, class S = double>
struct CareWorkspace {
  using Scalar = S;
  static constexpr int kMaxN = capacity(N, kCareMaxStates);
  static constexpr int kMaxM = capacity(M, kCareMaxStates);
  using MatA = CareMat<N, N, kMaxN, kMaxN, S>;
  using MatB = CareMat<N, M, kMaxN, kMaxM, S>;
  using MatR = CareMat<M, M, kMaxM, kMaxM, S>;
  using MatK = CareMat<M, N, kMaxM, kMaxN, S>;
  using MatH = CareMat<twice(N), twice(N), 2 * kMaxN, 2 * kMaxN, S>;
  using VecN = CareMat<N, 1, kMaxN, 1, S>;
  using VecH = CareMat<twice(N), 1, 2 * kMaxN, 1, S>;

  // Problem data (validated copies) and derived quantities.
  MatA A, Q;
  MatB B;
  MatR R;
  Eigen::LLT<MatR> Rchol;  ///< R = L L^T
  MatR Linv;               ///< L^-1
  MatK W;                  ///< L^-1 B^T, so G = W^T W
  MatA G;                  ///< B R^-1 B^T
  MatH H;                  ///< Hamiltonian (built only when a cold method runs)
  // Cache of the last validated Q and R (the controllers pass the same weights every step).
  MatA Q_seen;
  MatR R_seen;
  bool weights_valid = false;
  bool q_semidefinite = true;  ///< Q >= 0, so the stabilizing X must be >= 0 too
  S q_norm = 0;                ///< ||Q||_F (of the validated weights)

  // Candidate and its residual pieces.
  MatA Xc, AtX, XGX, Res, Ac, D, T1, T2, T3;
  MatK V, Kc;
  S residual = 0;     ///< relative residual of Xc [-]
  S denominator = 0;  ///< its denominator, in the units of Q
  bool closed_loop_valid = false;  ///< Kc and Ac belong to the evaluated Xc
  bool dichotomy = false;  ///< a cold iteration converged this solve (H has no axis eigenvalue)
  bool factor_valid = false;  ///< lyap holds the operator of a recent closed loop
  bool factor_stale = false;  ///< its chord steps contracted poorly: refactor next time
  MatA X_prev, X_prev2, X_prev3;  ///< the solutions before X (extrapolation of warm starts)
  int consecutive_ok = 0;     ///< how many of X, X_prev, X_prev2, X_prev3 are consecutive successes

  // Method workspace.
  SymmetricLyapunovKron<N, kMaxN, S> lyap;
  DenseLU<N, kMaxN, S> lu_n;
  DenseLU<twice(N), 2 * kMaxN, S> lu_2n;
  Eigen::LDLT<MatA> ldlt;
  Eigen::LLT<MatH> llt_2n;
  Eigen::RealSchur<MatA> schur_n;
  Eigen::RealSchur<MatH> schur_2n;
  MatH Z, Zinv;
  MatA E, Gk, Hk;

  // Accepted solution.
  MatA X;
  MatK K;
  bool has_solution = false;

  /// States and inputs (N and M when fixed).
  int n() const noexcept { return static_cast<int>(A.rows()); }
  int m() const noexcept { return static_cast<int>(B.cols()); }
};

}  // namespace vpflip::detail
