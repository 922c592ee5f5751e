// Per-step CARE solver of eqs. 26-27 (see riccati.hpp for the contract).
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
//  - All workspace is fixed-size and lives in the solver; nothing below allocates.

#include <vpflip/errors.hpp>
#include <vpflip/riccati.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace vpflip {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Tolerances of the failure diagnosis only (it runs after every method failed, so loose values
// can at worst mislabel the reason of a failure, never turn a failure into a success).
// Defective eigenvalues on the imaginary axis are computed with errors ~ sqrt(eps) * ||H||.
constexpr double kAxisTolerance = 1e-6;
constexpr double kUncontrollableTolerance = 1e-7;

// Sign iteration: stop determinant scaling once the relative change is below this (pure Newton
// then converges quadratically), and converge when the change is below kSignTolerance.
constexpr double kSignScalingOff = 1e-2;
constexpr double kSignTolerance = 1e-12;
// Doubling: E_k -> 0 quadratically; once ||E_k||_1 is below this the next correction of H_k is
// below 1e-16 relative.
constexpr double kDoublingTolerance = 1e-8;
// Warm Newton: a chord step (reused factorization) must reduce the residual at least this much,
// else the operator is refactored at the current iterate.
constexpr double kChordReduction = 0.1;
constexpr double kChordStale = 0.02;
// An extrapolated warm start with a residual below this is used without comparing it with
// the plain previous solution (saves an evaluation per step).
constexpr double kExtrapolationGood = 1e-4;

// Real parts of the eigenvalues of a matrix from its real Schur form T (quasi-triangular).
template <int K>
void schur_real_parts(const Eigen::Matrix<double, K, K>& T, Eigen::Matrix<double, K, 1>& re) {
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

// True when S1 - shift1 I and S2 - shift2 I are both positive definite: two Cholesky
// factorizations run side by side (fixed size, nothing stored), so the square-root and division
// latencies of one overlap those of the other.
template <int K>
bool both_positive_definite(const Eigen::Matrix<double, K, K>& S1, double shift1,
                            const Eigen::Matrix<double, K, K>& S2, double shift2) {
  double L1[K][K], L2[K][K];
  for (int j = 0; j < K; ++j) {
    double d1 = S1(j, j) - shift1;
    double d2 = S2(j, j) - shift2;
    for (int k = 0; k < j; ++k) {
      d1 -= L1[j][k] * L1[j][k];
      d2 -= L2[j][k] * L2[j][k];
    }
    if (!(d1 > 0.0) || !(d2 > 0.0)) return false;
    const double l1 = std::sqrt(d1), l2 = std::sqrt(d2);
    const double inv1 = 1.0 / l1, inv2 = 1.0 / l2;
    L1[j][j] = l1;
    L2[j][j] = l2;
    for (int i = j + 1; i < K; ++i) {
      double v1 = S1(i, j), v2 = S2(i, j);
      for (int k = 0; k < j; ++k) {
        v1 -= L1[i][k] * L1[j][k];
        v2 -= L2[i][k] * L2[j][k];
      }
      L1[i][j] = v1 * inv1;
      L2[i][j] = v2 * inv2;
    }
  }
  return true;
}

// S <- (S + S^T) / 2 in place (an expression S = 0.5 * (S + S.transpose()) would alias).
template <int K>
void symmetrize(Eigen::Matrix<double, K, K>& S) {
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

// Index of (i, j), i <= j, among the upper-triangular entries of an N x N matrix, row by row.
template <int N>
constexpr int packed_index(int i, int j) {
  return i * N - (i * (i - 1)) / 2 + (j - i);
}

template <typename Derived>
bool first_non_finite(const Eigen::MatrixBase<Derived>& m, int& row, int& col, double& value) {
  for (int j = 0; j < m.cols(); ++j) {
    for (int i = 0; i < m.rows(); ++i) {
      if (!std::isfinite(m(i, j))) {
        row = i;
        col = j;
        value = m(i, j);
        return true;
      }
    }
  }
  return false;
}

// Largest |S(i,j) - S(j,i)| and where it is.
template <typename Derived>
double asymmetry(const Eigen::MatrixBase<Derived>& S, int& row, int& col) {
  double worst = 0.0;
  row = col = -1;
  for (int j = 0; j < S.cols(); ++j) {
    for (int i = 0; i < j; ++i) {
      const double d = std::abs(S(i, j) - S(j, i));
      if (d > worst) {
        worst = d;
        row = i;
        col = j;
      }
    }
  }
  return worst;
}

}  // namespace

// --------------------------------------------------------------------------------------------
// Strings

const char* to_string(CareStatus status) noexcept {
  switch (status) {
    case CareStatus::kOk: return "ok";
    case CareStatus::kNotSolved: return "no solve has run yet";
    case CareStatus::kNonFiniteInput: return "an entry of A, B, Q or R is NaN or infinite";
    case CareStatus::kRNotPositiveDefinite: return "R is not symmetric positive definite";
    case CareStatus::kQNotPositiveSemidefinite: return "Q is not symmetric positive semidefinite";
    case CareStatus::kNotStabilizable:
      return "(A, B) is not stabilizable: a mode with Re(lambda) >= 0 is uncontrollable";
    case CareStatus::kImaginaryAxisEigenvalues:
      return "the Hamiltonian has eigenvalues on the imaginary axis (e.g. an undamped mode that Q "
             "does not weight): no stabilizing solution";
    case CareStatus::kNoWarmStart:
      return "Newton-Kleinman needs a previous solution to start from";
    case CareStatus::kWarmStartNotStabilizing:
      return "the previous solution does not stabilize the new (A, B)";
    case CareStatus::kNoConvergence: return "the iteration did not converge";
    case CareStatus::kSingularIteration: return "a singular matrix was met inside the iteration";
    case CareStatus::kResidualTooLarge: return "the relative residual exceeds the tolerance";
    case CareStatus::kNotPositiveSemidefinite:
      return "the computed X is not symmetric positive semidefinite";
    case CareStatus::kNotStabilizing:
      return "A - B K has an eigenvalue outside the open left half plane";
  }
  return "unknown CARE status";
}

const char* to_string(CareMethod method) noexcept {
  switch (method) {
    case CareMethod::kAuto: return "auto";
    case CareMethod::kSign: return "sign";
    case CareMethod::kDoubling: return "doubling";
    case CareMethod::kNewtonKleinman: return "newton_kleinman";
  }
  return "unknown";
}

bool is_input_error(CareStatus status) noexcept {
  return status == CareStatus::kNonFiniteInput || status == CareStatus::kRNotPositiveDefinite ||
         status == CareStatus::kQNotPositiveSemidefinite;
}

void CareOptions::validate() const {
  if (primary != CareMethod::kSign && primary != CareMethod::kDoubling) {
    throw InvalidArgument(std::string("CareOptions.primary must be doubling or sign, got ") +
                          to_string(primary));
  }
  require_positive("CareOptions.residual_tolerance", residual_tolerance);
  require_positive("CareOptions.refine_tolerance", refine_tolerance);
  require_positive("CareOptions.polish_tolerance", polish_tolerance);
  require_nonnegative("CareOptions.stability_margin", stability_margin);
  require_nonnegative("CareOptions.symmetry_tolerance", symmetry_tolerance);
  require_nonnegative("CareOptions.psd_tolerance", psd_tolerance);
  if (!(residual_tolerance < 1.0)) {
    throw InvalidArgument("CareOptions.residual_tolerance must be < 1, got " +
                          detail::format_value(residual_tolerance));
  }
  if (!(stability_margin < 1.0)) {
    throw InvalidArgument("CareOptions.stability_margin must be < 1, got " +
                          detail::format_value(stability_margin));
  }
  const auto positive_int = [](const char* name, int v) {
    if (v < 1) throw InvalidArgument(std::string(name) + " must be >= 1, got " + std::to_string(v));
  };
  positive_int("CareOptions.max_newton_steps", max_newton_steps);
  if (max_newton_steps > 100) {
    throw InvalidArgument("CareOptions.max_newton_steps must be <= 100, got " +
                          std::to_string(max_newton_steps));
  }
  positive_int("CareOptions.max_sign_iterations", max_sign_iterations);
  positive_int("CareOptions.max_doubling_iterations", max_doubling_iterations);
}

// --------------------------------------------------------------------------------------------
// Lyapunov operator as a symmetric Kronecker system

namespace detail {

template <int K>
bool DenseLU<K>::compute(const Mat& A) noexcept {
  lu_ = A;
  double* a = lu_.data();  // column-major: entry (r, c) at a[c * K + r]
  double scale = 0.0;
  for (int i = 0; i < K * K; ++i) scale = std::max(scale, std::abs(a[i]));
  if (!(scale > 0.0) || !std::isfinite(scale)) return false;
  const double tiny = K * kEps * scale;
  // Right-looking elimination with partial pivoting (LAPACK dgetf2 order); the multipliers
  // overwrite the eliminated part of each column.
  for (int k = 0; k < K; ++k) {
    double* __restrict colk = a + k * K;
    int p = k;
    double best = std::abs(colk[k]);
    for (int r = k + 1; r < K; ++r) {
      const double v = std::abs(colk[r]);
      if (v > best) {
        best = v;
        p = r;
      }
    }
    if (!(best > tiny)) return false;
    piv_[k] = p;
    if (p != k) {
      for (int c = 0; c < K; ++c) std::swap(a[c * K + k], a[c * K + p]);
    }
    const double inv = 1.0 / colk[k];
    inv_diag_[k] = inv;
    for (int r = k + 1; r < K; ++r) colk[r] *= inv;
    for (int c = k + 1; c < K; ++c) {
      double* __restrict colc = a + c * K;
      const double u = colc[k];
      if (u == 0.0) continue;
      for (int r = k + 1; r < K; ++r) colc[r] -= colk[r] * u;
    }
  }
  return true;
}

template <int K>
void DenseLU<K>::solve_column(double* b) const noexcept {
  const double* a = lu_.data();
  // P A = L U with the interchanges applied to whole rows: permute b first, then substitute
  // column by column (contiguous axpy loops).
  for (int k = 0; k < K; ++k) {
    if (piv_[k] != k) std::swap(b[k], b[piv_[k]]);
  }
  for (int k = 0; k < K; ++k) {
    const double bk = b[k];
    if (bk == 0.0) continue;
    const double* __restrict colk = a + k * K;
    for (int r = k + 1; r < K; ++r) b[r] -= colk[r] * bk;
  }
  for (int k = K - 1; k >= 0; --k) {
    const double* __restrict colk = a + k * K;
    const double bk = b[k] * inv_diag_[k];
    b[k] = bk;
    for (int r = 0; r < k; ++r) b[r] -= colk[r] * bk;
  }
}

template <int K>
void DenseLU<K>::solve_column_transposed(double* b) const noexcept {
  // A^T = U^T L^T P: solve U^T y = b, then L^T z = y, then undo the interchanges.
  const double* a = lu_.data();
  for (int k = 0; k < K; ++k) {
    const double* __restrict colk = a + k * K;
    double s = b[k];
    for (int r = 0; r < k; ++r) s -= colk[r] * b[r];
    b[k] = s * inv_diag_[k];
  }
  for (int k = K - 1; k >= 0; --k) {
    const double* __restrict colk = a + k * K;
    double s = b[k];
    for (int r = k + 1; r < K; ++r) s -= colk[r] * b[r];
    b[k] = s;
  }
  for (int k = K - 1; k >= 0; --k) {
    if (piv_[k] != k) std::swap(b[k], b[piv_[k]]);
  }
}

template <int K>
template <int C>
void DenseLU<K>::solve_in_place(Eigen::Matrix<double, K, C>& B) const noexcept {
  if constexpr (C == 1) {
    solve_column(B.data());
  } else {
    // Several right-hand sides: work on rows of a row-major copy, so every update is a
    // fixed-length (C) contiguous row operation that vectorizes and unrolls.
    Eigen::Matrix<double, K, C, Eigen::RowMajor> Y = B;
    for (int k = 0; k < K; ++k) {
      if (piv_[k] != k) Y.row(k).swap(Y.row(piv_[k]));
    }
    for (int k = 0; k < K; ++k) {
      for (int r = k + 1; r < K; ++r) {
        const double l = lu_(r, k);
        if (l != 0.0) Y.row(r) -= l * Y.row(k);
      }
    }
    for (int k = K - 1; k >= 0; --k) {
      Y.row(k) *= inv_diag_[k];
      for (int r = 0; r < k; ++r) {
        const double u = lu_(r, k);
        if (u != 0.0) Y.row(r) -= u * Y.row(k);
      }
    }
    B = Y;
  }
}

template <int K>
template <int C>
void DenseLU<K>::solve_transposed_in_place(Eigen::Matrix<double, K, C>& B) const noexcept {
  if constexpr (C == 1) {
    solve_column_transposed(B.data());
  } else {
    // A^T = U^T L^T P, row operations on a row-major copy as in solve_in_place.
    Eigen::Matrix<double, K, C, Eigen::RowMajor> Y = B;
    for (int k = 0; k < K; ++k) {
      for (int r = 0; r < k; ++r) {
        const double u = lu_(r, k);
        if (u != 0.0) Y.row(k) -= u * Y.row(r);
      }
      Y.row(k) *= inv_diag_[k];
    }
    for (int k = K - 1; k >= 0; --k) {
      for (int r = k + 1; r < K; ++r) {
        const double l = lu_(r, k);
        if (l != 0.0) Y.row(k) -= l * Y.row(r);
      }
    }
    for (int k = K - 1; k >= 0; --k) {
      if (piv_[k] != k) Y.row(k).swap(Y.row(piv_[k]));
    }
    B = Y;
  }
}

template <int K>
double DenseLU<K>::log_abs_det() const noexcept {
  double s = 0.0;
  for (int k = 0; k < K; ++k) s -= std::log(std::abs(inv_diag_[k]));
  return s;
}

template <int K>
double DenseLU<K>::pivot_ratio() const noexcept {
  double lo = kInf, hi = 0.0;
  for (int k = 0; k < K; ++k) {
    const double u = 1.0 / std::abs(inv_diag_[k]);
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  return hi > 0.0 ? lo / hi : 0.0;
}

template <int N>
bool SymmetricLyapunovKron<N>::factor(const MatN& Ac) noexcept {
  // Row r = (i,j), i <= j, of Ac^T X + X Ac is sum_k Ac(k,i) X(k,j) + X(i,k) Ac(k,j), where
  // X(p,q) and X(q,p) are one unknown.
  op_.setZero();
  for (int i = 0; i < N; ++i) {
    for (int j = i; j < N; ++j) {
      const int r = packed_index<N>(i, j);
      for (int k = 0; k < N; ++k) {
        op_(r, k <= j ? packed_index<N>(k, j) : packed_index<N>(j, k)) += Ac(k, i);
        op_(r, i <= k ? packed_index<N>(i, k) : packed_index<N>(k, i)) += Ac(k, j);
      }
    }
  }
  return lu_.compute(op_);
}

template <int N>
void SymmetricLyapunovKron<N>::solve(const MatN& C, MatN& X) const noexcept {
  Eigen::Matrix<double, P, 1> b;
  for (int i = 0; i < N; ++i)
    for (int j = i; j < N; ++j) b(packed_index<N>(i, j)) = C(i, j);
  lu_.solve_in_place(b);
  for (int i = 0; i < N; ++i) {
    for (int j = i; j < N; ++j) {
      X(i, j) = b(packed_index<N>(i, j));
      X(j, i) = X(i, j);
    }
  }
}

}  // namespace detail

// --------------------------------------------------------------------------------------------
// CareSolverT

template <int N, int M>
CareSolverT<N, M>::CareSolverT(const CareOptions& options) : options_(options) {
  options_.validate();
  A_.setZero();
  Q_.setZero();
  B_.setZero();
  R_.setIdentity();
  Linv_.setIdentity();
  Rchol_.compute(R_);
  W_.setZero();
  G_.setZero();
  H_.setZero();
  Q_seen_.setZero();
  R_seen_.setZero();
  Xc_.setZero();
  X_prev_.setZero();
  X_prev2_.setZero();
  AtX_.setZero();
  XGX_.setZero();
  Res_.setZero();
  Ac_.setZero();
  D_.setZero();
  T1_.setZero();
  T2_.setZero();
  T3_.setZero();
  V_.setZero();
  Kc_.setZero();
  Z_.setZero();
  Zinv_.setZero();
  E_.setZero();
  Gk_.setZero();
  Hk_.setZero();
  X_.setZero();
  K_.setZero();
}

template <int N, int M>
void CareSolverT<N, M>::set_options(const CareOptions& options) {
  options.validate();
  options_ = options;
}

template <int N, int M>
void CareSolverT<N, M>::reset() noexcept {
  factor_valid_ = false;
  factor_stale_ = false;
  consecutive_ok_ = 0;
  X_.setZero();
  K_.setZero();
  has_solution_ = false;
  report_ = CareReport();
}

template <int N, int M>
CareStatus CareSolverT<N, M>::validate_inputs(const MatA& A, const MatB& B, const MatA& Q,
                                              const MatR& R) noexcept {
  int row = -1, col = -1;
  double value = 0.0;
  const char* quantity = nullptr;
  if (first_non_finite(A, row, col, value)) {
    quantity = "A";
  } else if (first_non_finite(B, row, col, value)) {
    quantity = "B";
  } else if (first_non_finite(Q, row, col, value)) {
    quantity = "Q";
  } else if (first_non_finite(R, row, col, value)) {
    quantity = "R";
  }
  if (quantity != nullptr) {
    report_.quantity = quantity;
    report_.row = row;
    report_.col = col;
    report_.value = value;
    return CareStatus::kNonFiniteInput;
  }

  // The weights are usually the same every control step: validate them once.
  if (!(weights_valid_ && Q == Q_seen_ && R == R_seen_)) {
    weights_valid_ = false;
    // R symmetric positive definite.
    const double r_asym = asymmetry(R, row, col);
    if (r_asym > options_.symmetry_tolerance * R.cwiseAbs().maxCoeff()) {
      report_.quantity = "R";
      report_.row = row;
      report_.col = col;
      report_.value = r_asym;
      return CareStatus::kRNotPositiveDefinite;
    }
    R_ = 0.5 * (R + R.transpose());
    Rchol_.compute(R_);
    const double r_scale = R_.diagonal().cwiseAbs().maxCoeff();
    bool r_ok = Rchol_.info() == Eigen::Success && r_scale > 0.0;
    if (r_ok) {
      const auto L = Rchol_.matrixLLT().diagonal();
      r_ok = (L.array().square() > M * kEps * r_scale).all();
    }
    if (!r_ok) {
      Eigen::LDLT<MatR> ldlt(R_);
      report_.quantity = "R";
      report_.value = ldlt.vectorD().minCoeff();
      return CareStatus::kRNotPositiveDefinite;
    }
    // Q symmetric positive semidefinite.
    const double q_asym = asymmetry(Q, row, col);
    if (q_asym > options_.symmetry_tolerance * Q.cwiseAbs().maxCoeff()) {
      report_.quantity = "Q";
      report_.row = row;
      report_.col = col;
      report_.value = q_asym;
      return CareStatus::kQNotPositiveSemidefinite;
    }
    Q_ = 0.5 * (Q + Q.transpose());
    if (!positive_semidefinite(Q_, options_.psd_tolerance)) {
      report_.quantity = "Q";
      report_.value = ldlt_.vectorD().minCoeff();
      return CareStatus::kQNotPositiveSemidefinite;
    }
    // L^-1 once per weight change: W = L^-1 B^T and K = L^-T V become small fixed products.
    Linv_.setIdentity();
    Rchol_.matrixL().solveInPlace(Linv_);
    Q_seen_ = Q;
    R_seen_ = R;
    weights_valid_ = true;
  }
  A_ = A;
  B_ = B;
  W_.noalias() = Linv_ * B_.transpose();  // W = L^-1 B^T, so G = B R^-1 B^T = W^T W
  return CareStatus::kOk;
}

template <int N, int M>
void CareSolverT<N, M>::evaluate() noexcept {
  AtX_.noalias() = A_.transpose() * Xc_;
  V_.noalias() = W_ * Xc_;
  XGX_.noalias() = V_.transpose() * V_;
  Res_ = AtX_ + AtX_.transpose() - XGX_ + Q_;  // eq. 26/27 residual
  Kc_.noalias() = Linv_.transpose() * V_;  // K = L^-T V = R^-1 B^T X
  denominator_ = 2.0 * AtX_.norm() + XGX_.norm() + Q_.norm();
  const double num = Res_.norm();
  residual_ = denominator_ > 0.0 ? num / denominator_ : (num == 0.0 ? 0.0 : kInf);
  if (!std::isfinite(residual_)) residual_ = kInf;
}

template <int N, int M>
bool CareSolverT<N, M>::positive_semidefinite(const MatA& S, double tolerance) noexcept {
  ldlt_.compute(S);
  if (ldlt_.info() != Eigen::Success) return false;
  const double scale = S.diagonal().cwiseAbs().maxCoeff();
  return ldlt_.vectorD().minCoeff() >= -tolerance * scale;
}

template <int N, int M>
bool CareSolverT<N, M>::stability_certified(const MatA& Ac, const MatA& X,
                                            const MatA& negLyap) noexcept {
  // Lyapunov: X > 0 and -(Ac^T X + X Ac) >= tau I give, for every eigenpair (lambda, v),
  // 2 Re(lambda) v^* X v <= -tau |v|^2, so max Re(lambda) <= -tau / (2 ||X||_2), which is
  // <= -stability_margin ||Ac||_F for the tau below; the 64 eps terms cover rounding in negLyap
  // and in the Cholesky factorizations. The certificate proves X > 0 as well.
  const double nX = X.norm();
  if (!(nX > 0.0)) return false;
  const double tau = 2.0 * options_.stability_margin * Ac.norm() * nX +
                     64.0 * kEps * std::max(denominator_, negLyap.norm());
  return both_positive_definite<N>(negLyap, tau, X, 64.0 * kEps * nX);
}

template <int N, int M>
bool CareSolverT<N, M>::eigenvalues_stable(const MatA& Ac) noexcept {
  schur_n_.compute(Ac, false);
  if (schur_n_.info() != Eigen::Success) return false;
  Eigen::Matrix<double, N, 1> re;
  schur_real_parts<N>(schur_n_.matrixT(), re);
  return re.maxCoeff() < -options_.stability_margin * Ac.norm();
}

template <int N, int M>
CareStatus CareSolverT<N, M>::check_candidate() noexcept {
  if (!Xc_.allFinite() || !std::isfinite(residual_)) return CareStatus::kNoConvergence;
  if (residual_ > options_.residual_tolerance) return CareStatus::kResidualTooLarge;
  Ac_ = A_;
  Ac_.noalias() -= B_ * Kc_;
  T1_ = 2.0 * XGX_ - AtX_ - AtX_.transpose();  // -(Ac^T X + X Ac)
  if (stability_certified(Ac_, Xc_, T1_)) return CareStatus::kOk;
  if (!positive_semidefinite(Xc_, options_.psd_tolerance)) {
    return CareStatus::kNotPositiveSemidefinite;
  }
  return eigenvalues_stable(Ac_) ? CareStatus::kOk : CareStatus::kNotStabilizing;
}

template <int N, int M>
void CareSolverT<N, M>::extrapolate() noexcept {
  // Polynomial extrapolation in time of the last solutions (equally spaced control steps):
  // quadratic 3 X_k-1 - 3 X_k-2 + X_k-3 when three are consecutive, else linear. Along a smooth
  // trajectory the warm-start residual drops from O(h) to O(h^3) (1e-3 -> 1e-7 on a 1 kHz flip).
  if (consecutive_ok_ >= 3) {
    Xc_ = 3.0 * (X_ - X_prev_) + X_prev2_;
  } else {
    Xc_ = 2.0 * X_ - X_prev_;
  }
}

template <int N, int M>
CareStatus CareSolverT<N, M>::run_newton(bool warm, int& steps) noexcept {
  steps = 0;
  if (warm) {
    // Start from the previous solution, or from its linear extrapolation in time when the two
    // previous solves were consecutive successes (the residual drops from O(h) to O(h^2) along
    // a smooth trajectory); keep whichever has the smaller residual.
    if (options_.extrapolate_warm_start && consecutive_ok_ >= 2) {
      extrapolate();
      evaluate();
      if (!(residual_ <= kExtrapolationGood)) {
        const double r_extrapolated = residual_;
        Xc_ = X_;
        evaluate();
        if (r_extrapolated < residual_) {
          extrapolate();
          evaluate();
        }
      }
    } else {
      Xc_ = X_;
      evaluate();
    }
  } else {
    evaluate();
  }
  if (!std::isfinite(residual_)) return CareStatus::kNoConvergence;
  Ac_ = A_;
  Ac_.noalias() -= B_ * Kc_;
  if (warm) {
    // Kleinman's iteration needs a stabilizing start: A - B K(X_0) Hurwitz.
    T1_ = 2.0 * XGX_ - AtX_ - AtX_.transpose();  // -(Ac^T X + X Ac)
    if (!stability_certified(Ac_, Xc_, T1_) && !eigenvalues_stable(Ac_)) {
      return CareStatus::kWarmStartNotStabilizing;
    }
  }
  // Warm solves may keep the Lyapunov factorization of an earlier iterate (chord, i.e.
  // simplified Newton steps): the closed loop moves little between control steps, so a chord
  // step contracts by about the relative change of A - B K for the price of a substitution.
  // A chord step that contracts by less than kChordReduction triggers a refactorization at the
  // current iterate (a true Newton-Kleinman step); one that contracts by less than
  // kChordStale marks the factorization for renewal at the start of the next solve.
  // Cold results are polished further than warm ones: cold solves are rare, and the tighter
  // target removes the last 1e-9 of relative error in X on ill-conditioned problems.
  const double target = warm ? options_.refine_tolerance : options_.polish_tolerance;
  const bool reuse = options_.reuse_factorization;
  bool have_factor = warm && reuse && factor_valid_ && !factor_stale_;
  bool last_was_chord = false;
  double previous = kInf;
  for (;;) {
    if (last_was_chord && residual_ > kChordStale * previous) factor_stale_ = true;
    if (residual_ <= target) return CareStatus::kOk;
    if (last_was_chord && residual_ > kChordReduction * previous) {
      if (residual_ > previous) {  // the stale operator made it worse: undo the step
        Xc_ -= D_;
        evaluate();
        Ac_ = A_;
        Ac_.noalias() -= B_ * Kc_;
      }
      have_factor = false;
    } else if (steps > 0 && residual_ > 0.5 * previous) {
      // A Newton step that does not halve the residual: Newton converges quadratically only
      // once r < 1/C (C grows with the conditioning), but it must not stall. Stagnation means
      // the rounding floor (accept when small enough) or no convergence.
      return residual_ <= options_.residual_tolerance ? CareStatus::kOk
                                                      : CareStatus::kNoConvergence;
    }
    // The step limit bounds the time per control step and catches the linear convergence of
    // critical problems (imaginary-axis Hamiltonian eigenvalues).
    if (steps >= options_.max_newton_steps) {
      return residual_ <= options_.residual_tolerance ? CareStatus::kOk
                                                      : CareStatus::kNoConvergence;
    }
    last_was_chord = have_factor;
    if (!have_factor) {
      factor_valid_ = lyap_.factor(Ac_);
      if (!factor_valid_) return CareStatus::kSingularIteration;
      factor_stale_ = false;
      ++report_.factorizations;
      have_factor = reuse;  // without reuse every step refactors (plain Newton-Kleinman)
    }
    T1_ = -Res_;
    lyap_.solve(T1_, D_);  // (A - B K)^T D + D (A - B K) = -Res(X)
    Xc_ += D_;
    previous = residual_;
    ++steps;
    evaluate();
    if (!std::isfinite(residual_)) return CareStatus::kNoConvergence;
    Ac_ = A_;
    Ac_.noalias() -= B_ * Kc_;
  }
}

template <int N, int M>
void CareSolverT<N, M>::build_hamiltonian() noexcept {
  G_.noalias() = W_.transpose() * W_;  // G = B R^-1 B^T
  H_.template topLeftCorner<N, N>() = A_;
  H_.template topRightCorner<N, N>() = -G_;
  H_.template bottomLeftCorner<N, N>() = -Q_;
  H_.template bottomRightCorner<N, N>() = -A_.transpose();
}

template <int N, int M>
CareStatus CareSolverT<N, M>::run_sign(int& iterations) noexcept {
  // Newton iteration for sign(H) carried on the symmetric matrix W = J H, J = [[0, I], [-I, 0]]:
  // W <- (W / c + c J W^-1 J) / 2 with the determinant scaling c = |det W|^(1/2N) while far
  // from convergence (Byers 1987; Kenney & Laub 1995).
  iterations = 0;
  G_.noalias() = W_.transpose() * W_;
  Z_.template topLeftCorner<N, N>() = -Q_;
  Z_.template topRightCorner<N, N>() = -A_.transpose();
  Z_.template bottomLeftCorner<N, N>() = -A_;
  Z_.template bottomRightCorner<N, N>() = G_;
  bool scale = true;
  bool converged = false;
  double previous = kInf;
  while (iterations < options_.max_sign_iterations) {
    ++iterations;
    if (!lu_2n_.compute(Z_)) return CareStatus::kSingularIteration;
    const double logdet = lu_2n_.log_abs_det();
    Zinv_.setIdentity();
    lu_2n_.solve_in_place(Zinv_);
    const double c = scale ? std::exp(logdet / (2 * N)) : 1.0;
    const double a = 0.5 / c;
    const double b = 0.5 * c;
    // Zn = a Z + b J Zinv J, J M J = [[-M22, M21], [M12, -M11]]; written into H_ as scratch.
    H_.template topLeftCorner<N, N>() =
        a * Z_.template topLeftCorner<N, N>() - b * Zinv_.template bottomRightCorner<N, N>();
    H_.template topRightCorner<N, N>() =
        a * Z_.template topRightCorner<N, N>() + b * Zinv_.template bottomLeftCorner<N, N>();
    H_.template bottomLeftCorner<N, N>() =
        a * Z_.template bottomLeftCorner<N, N>() + b * Zinv_.template topRightCorner<N, N>();
    H_.template bottomRightCorner<N, N>() =
        a * Z_.template bottomRightCorner<N, N>() - b * Zinv_.template topLeftCorner<N, N>();
    symmetrize<2 * N>(H_);  // keep W exactly symmetric (J H Hamiltonian)
    Zinv_ = H_;
    const double nz = norm1(Zinv_);
    const double change = norm1(Zinv_ - Z_) / nz;
    Z_ = Zinv_;
    if (!std::isfinite(change)) return CareStatus::kSingularIteration;
    if (change < kSignScalingOff) scale = false;
    if (change <= kSignTolerance) {
      converged = true;
      break;
    }
    // Rounding floor: quadratic convergence has stopped well below the scaling switch.
    if (!scale && change < 1e-6 && change >= previous) {
      converged = true;
      break;
    }
    previous = change;
  }
  if (!converged) return CareStatus::kNoConvergence;
  dichotomy_ = true;  // sign(H) exists: no eigenvalue on the imaginary axis
  // sign(H) = -J W. The stable invariant subspace [I; X] satisfies (sign(H) + I) [I; X] = 0:
  // [S12; S22 + I] X = -[S11 + I; S21], i.e. [-W22; W12 + I] X = [W21 - I; -W11].
  Eigen::Matrix<double, 2 * N, N> lhs;
  Eigen::Matrix<double, 2 * N, N> rhs;
  lhs.template topRows<N>() = -Z_.template bottomRightCorner<N, N>();
  lhs.template bottomRows<N>() = Z_.template topRightCorner<N, N>();
  lhs.template bottomRows<N>().diagonal().array() += 1.0;
  rhs.template topRows<N>() = Z_.template bottomLeftCorner<N, N>();
  rhs.template topRows<N>().diagonal().array() -= 1.0;
  rhs.template bottomRows<N>() = -Z_.template topLeftCorner<N, N>();
  Eigen::HouseholderQR<Eigen::Matrix<double, 2 * N, N>> qr(lhs);
  const auto Rdiag = qr.matrixQR().diagonal();
  const double rmax = Rdiag.cwiseAbs().maxCoeff();
  if (!(Rdiag.cwiseAbs().minCoeff() > 2 * N * kEps * rmax)) return CareStatus::kSingularIteration;
  T1_ = qr.solve(rhs);
  Xc_ = 0.5 * (T1_ + T1_.transpose());
  return Xc_.allFinite() ? CareStatus::kOk : CareStatus::kSingularIteration;
}

template <int N, int M>
CareStatus CareSolverT<N, M>::run_doubling(int& iterations) noexcept {
  // SDA for CARE (Chu, Fan & Lin 2005) with the Cayley parameter gamma:
  //   A_g = A - g I, W_g = A_g^T + Q A_g^-1 G,
  //   E_0 = I + 2g W_g^-T, G_0 = 2g A_g^-1 G W_g^-1, H_0 = 2g W_g^-1 Q A_g^-1,
  //   E+ = E (I + G H)^-1 E, G+ = G + E (I + G H)^-1 G E^T, H+ = H + E^T H (I + G H)^-1 E,
  // H_k -> X and E_k -> 0 quadratically unless the Hamiltonian has imaginary-axis eigenvalues.
  iterations = 0;
  G_.noalias() = W_.transpose() * W_;
  // gamma: geometric mean of the Hamiltonian eigenvalue moduli, |det H|^(1/2N), which
  // balances the Cayley factors of the fastest and slowest closed-loop modes.
  Z_.template topLeftCorner<N, N>() = -Q_;
  Z_.template topRightCorner<N, N>() = -A_.transpose();
  Z_.template bottomLeftCorner<N, N>() = -A_;
  Z_.template bottomRightCorner<N, N>() = G_;  // J H: same determinant as H
  const bool det_ok = lu_2n_.compute(Z_);
  const double logdet = det_ok ? lu_2n_.log_abs_det() : 0.0;
  double gamma = det_ok ? std::exp(logdet / (2 * N)) : 1.0;
  if (!(gamma > 0.0) || !std::isfinite(gamma)) gamma = 1.0;
  const MatA I = MatA::Identity();
  // A_g must be well conditioned: move gamma off the eigenvalues of A.
  bool conditioned = false;
  for (int attempt = 0; attempt < 6; ++attempt) {
    T1_ = A_ - gamma * I;
    if (lu_n_.compute(T1_) && lu_n_.pivot_ratio() > 1e-8) {
      conditioned = true;
      break;
    }
    gamma *= 1.75;
  }
  if (!conditioned) return CareStatus::kSingularIteration;
  T2_ = G_;
  lu_n_.solve_in_place(T2_);             // A_g^-1 G
  Hk_ = Q_;
  lu_n_.solve_transposed_in_place(Hk_);  // A_g^-T Q = (Q A_g^-1)^T
  T3_ = T1_.transpose();
  T3_.noalias() += Q_ * T2_;             // W_g
  if (!lu_n_.compute(T3_)) return CareStatus::kSingularIteration;
  E_ = I;
  lu_n_.solve_transposed_in_place(E_);   // W_g^-T
  E_ = (2.0 * gamma) * E_ + I;
  Gk_ = T2_.transpose();
  lu_n_.solve_transposed_in_place(Gk_);  // W_g^-T (A_g^-1 G)^T = (A_g^-1 G W_g^-1)^T
  T1_ = Hk_.transpose();
  lu_n_.solve_in_place(T1_);             // W_g^-1 Q A_g^-1
  Hk_ = T1_;
  symmetrize<N>(Gk_);
  symmetrize<N>(Hk_);
  Gk_ *= 2.0 * gamma;
  Hk_ *= 2.0 * gamma;
  bool converged = false;
  while (iterations < options_.max_doubling_iterations) {
    ++iterations;
    T3_ = I;
    T3_.noalias() += Gk_ * Hk_;  // I + G H, nonsingular for G, H >= 0
    if (!lu_n_.compute(T3_)) return CareStatus::kSingularIteration;
    T1_ = E_;
    lu_n_.solve_in_place(T1_);  // (I + G H)^-1 E
    T2_ = Gk_;
    lu_n_.solve_in_place(T2_);  // (I + G H)^-1 G
    T3_.noalias() = E_ * T2_;
    Gk_.noalias() += T3_ * E_.transpose();
    T3_.noalias() = E_.transpose() * Hk_;
    Hk_.noalias() += T3_ * T1_;
    T3_.noalias() = E_ * T1_;
    E_ = T3_;
    symmetrize<N>(Gk_);
    symmetrize<N>(Hk_);
    const double ne = norm1(E_);
    if (!std::isfinite(ne) || !Hk_.allFinite()) return CareStatus::kSingularIteration;
    if (ne <= kDoublingTolerance) {
      converged = true;
      break;
    }
  }
  if (!converged) return CareStatus::kNoConvergence;
  dichotomy_ = true;  // E_k -> 0: no eigenvalue of H on the imaginary axis
  Xc_ = Hk_;
  return CareStatus::kOk;
}

template <int N, int M>
CareStatus CareSolverT<N, M>::run_method(CareMethod method) noexcept {
  CareStatus st = CareStatus::kOk;
  int iterations = 0;
  int newton = 0;
  switch (method) {
    case CareMethod::kNewtonKleinman:
      report_.warm_started = true;
      st = run_newton(true, iterations);
      break;
    case CareMethod::kSign:
      st = run_sign(iterations);
      if (st == CareStatus::kOk) st = run_newton(false, newton);
      break;
    case CareMethod::kDoubling:
      st = run_doubling(iterations);
      if (st == CareStatus::kOk) st = run_newton(false, newton);
      break;
    case CareMethod::kAuto:
      st = CareStatus::kNoConvergence;  // not a single method
      break;
  }
  if (st == CareStatus::kOk) st = check_candidate();
  report_.method = method;
  report_.iterations = iterations;
  report_.newton_steps = newton;
  report_.residual = residual_;
  return st;
}

template <int N, int M>
CareStatus CareSolverT<N, M>::diagnose(CareStatus numerical_failure) noexcept {
  // Stabilizability (PBH): sigma_min([A - lambda I, B]) > 0 for every eigenvalue with Re >= 0.
  // sigma_min > delta  <=>  P = T T^* - delta^2 I > 0 with T = [A - lambda I, B]; for
  // lambda = a + i b, T T^* = Ar Ar^T + b^2 I + B B^T + i b (Ar - Ar^T), Ar = A - a I, and the
  // Hermitian P is positive definite iff its real form [[Pr, -Pi], [Pi, Pr]] is.
  {
    schur_n_.compute(A_, false);
    if (schur_n_.info() == Eigen::Success) {
      const MatA& T = schur_n_.matrixT();
      // Eigenvalues (re, im >= 0) from the 1x1 and 2x2 diagonal blocks.
      Eigen::Matrix<double, N, 1> lam_re, lam_im;
      int count = 0;
      for (int i = 0; i < N;) {
        if (i + 1 < N && T(i + 1, i) != 0.0) {
          const double p = 0.5 * (T(i, i) + T(i + 1, i + 1));
          const double h = 0.5 * (T(i, i) - T(i + 1, i + 1));
          const double disc = h * h + T(i, i + 1) * T(i + 1, i);
          if (disc >= 0.0) {
            lam_re(count) = p + std::sqrt(disc);
            lam_im(count++) = 0.0;
            lam_re(count) = p - std::sqrt(disc);
            lam_im(count++) = 0.0;
          } else {
            lam_re(count) = p;
            lam_im(count++) = std::sqrt(-disc);
          }
          i += 2;
        } else {
          lam_re(count) = T(i, i);
          lam_im(count++) = 0.0;
          i += 1;
        }
      }
      const double nA = A_.norm();
      const double delta = kUncontrollableTolerance * (nA + B_.norm());
      for (int k = 0; k < count; ++k) {
        const double re = lam_re(k), im = lam_im(k);
        if (re < -std::sqrt(kEps) * std::max(nA, 1.0)) continue;  // stable modes may be lost
        MatA Ar = A_;
        Ar.diagonal().array() -= re;
        MatA Pr = Ar * Ar.transpose();
        Pr.noalias() += B_ * B_.transpose();
        Pr.diagonal().array() += im * im - delta * delta;
        Z_.template topLeftCorner<N, N>() = Pr;
        Z_.template bottomRightCorner<N, N>() = Pr;
        Z_.template bottomLeftCorner<N, N>() = im * (Ar - Ar.transpose());
        Z_.template topRightCorner<N, N>() = -im * (Ar - Ar.transpose());
        llt_2n_.compute(Z_);
        if (llt_2n_.info() != Eigen::Success) return CareStatus::kNotStabilizable;
      }
    }
  }
  // Hamiltonian eigenvalues on the imaginary axis. Skipped when the sign or doubling iteration
  // converged (that proves a dichotomy): the eigenvalue test cannot tell a defective eigenvalue
  // on the axis from a slow mode of a stiff problem at this tolerance, the iterations can.
  if (!dichotomy_) {
    build_hamiltonian();
    schur_2n_.compute(H_, false);
    if (schur_2n_.info() == Eigen::Success) {
      Eigen::Matrix<double, 2 * N, 1> re;
      schur_real_parts<2 * N>(schur_2n_.matrixT(), re);
      if ((re.cwiseAbs().array() <= kAxisTolerance * H_.norm()).any()) {
        return CareStatus::kImaginaryAxisEigenvalues;
      }
    }
  }
  return numerical_failure;
}

template <int N, int M>
CareStatus CareSolverT<N, M>::solve(const MatA& A, const MatB& B, const MatA& Q,
                                    const MatR& R) noexcept {
  report_ = CareReport();
  dichotomy_ = false;
  CareStatus st = validate_inputs(A, B, Q, R);
  if (st == CareStatus::kOk) {
    const CareMethod other =
        options_.primary == CareMethod::kSign ? CareMethod::kDoubling : CareMethod::kSign;
    switch (options_.method) {
      case CareMethod::kNewtonKleinman:
        st = has_solution_ ? run_method(CareMethod::kNewtonKleinman) : CareStatus::kNoWarmStart;
        break;
      case CareMethod::kSign:
      case CareMethod::kDoubling:
        st = run_method(options_.method);
        break;
      case CareMethod::kAuto: {
        // Warm Newton-Kleinman, then the primary cold method, then the other one.
        const CareMethod order[3] = {CareMethod::kNewtonKleinman, options_.primary, other};
        CareStatus cold_failure = CareStatus::kNoConvergence;
        for (int i = (options_.warm_start && has_solution_) ? 0 : 1; i < 3; ++i) {
          st = run_method(order[i]);
          if (st == CareStatus::kOk) break;
          if (i == 1) cold_failure = st;
          if (!report_.fell_back) report_.first_failure = st;
          report_.fell_back = true;
        }
        if (st != CareStatus::kOk) st = cold_failure;
        break;
      }
    }
    if (st == CareStatus::kOk) {
      X_prev2_ = X_prev_;
      X_prev_ = X_;
      consecutive_ok_ = std::min(consecutive_ok_ + 1, 3);
      X_ = Xc_;
      K_ = Kc_;
      has_solution_ = true;
    } else if (!is_input_error(st) && st != CareStatus::kNoWarmStart) {
      st = diagnose(st);
    }
  }
  if (st != CareStatus::kOk) consecutive_ok_ = 0;  // extrapolate across successes only
  report_.status = st;
  report_.message = to_string(st);
  return st;
}

template class CareSolverT<6, 3>;
template class detail::SymmetricLyapunovKron<6>;
template class detail::DenseLU<6>;
template class detail::DenseLU<12>;
template class detail::DenseLU<21>;

// --------------------------------------------------------------------------------------------
// Free functions

double care_relative_residual(const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R,
                              const Mat6& X) {
  Eigen::LLT<Mat3> llt(0.5 * (R + R.transpose()));
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::quiet_NaN();
  Mat36 W = B.transpose();
  llt.matrixL().solveInPlace(W);
  const Mat36 V = W * X;
  const Mat6 XGX = V.transpose() * V;
  const Mat6 AtX = A.transpose() * X;
  const Mat6 Res = AtX + X * A - XGX + Q;
  const double den = AtX.norm() + (X * A).norm() + XGX.norm() + Q.norm();
  const double num = Res.norm();
  return den > 0.0 ? num / den : (num == 0.0 ? 0.0 : kInf);
}

CareSolution care_solve(const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R,
                        const CareOptions& options) {
  CareOptions o = options;
  if (o.method == CareMethod::kNewtonKleinman) {
    throw InvalidArgument("care: method newton_kleinman needs a warm start; use CareSolver");
  }
  CareSolver solver(o);
  const CareStatus st = solver.solve(A, B, Q, R);
  const CareReport& rep = solver.report();
  if (st == CareStatus::kNonFiniteInput) {
    require_finite("A", A);
    require_finite("B", B);
    require_finite("Q", Q);
    require_finite("R", R);
  }
  if (is_input_error(st)) {
    std::ostringstream os;
    const bool is_r = st == CareStatus::kRNotPositiveDefinite;
    os << "care (eq. 27): " << (is_r ? "R must be symmetric positive definite, got "
                                     : "Q must be symmetric positive semidefinite, got ")
       << (is_r ? detail::format_matrix(R) : detail::format_matrix(Q));
    if (rep.row >= 0) {
      os << " (asymmetry " << detail::format_value(rep.value) << " at (" << rep.row << ", "
         << rep.col << "))";
    } else if (is_r) {
      const Mat3 Rs = 0.5 * (R + R.transpose());
      os << " (smallest eigenvalue "
         << detail::format_value(Eigen::SelfAdjointEigenSolver<Mat3>(Rs, Eigen::EigenvaluesOnly)
                                     .eigenvalues()(0))
         << ")";
    } else {
      const Mat6 Qs = 0.5 * (Q + Q.transpose());
      os << " (smallest eigenvalue "
         << detail::format_value(Eigen::SelfAdjointEigenSolver<Mat6>(Qs, Eigen::EigenvaluesOnly)
                                     .eigenvalues()(0))
         << ")";
    }
    throw InvalidArgument(os.str());
  }
  if (st != CareStatus::kOk) {
    std::ostringstream os;
    os << "care (eq. 27) failed: " << rep.message << " (last method " << to_string(rep.method)
       << ", relative residual " << detail::format_value(rep.residual) << ")";
    throw SolverError(os.str());
  }
  return CareSolution{solver.X(), solver.K(), rep};
}

Mat6 care(const Mat6& A, const Mat63& B, const Mat6& Q, const Mat3& R,
          const CareOptions& options) {
  return care_solve(A, B, Q, R, options).X;
}

}  // namespace vpflip
