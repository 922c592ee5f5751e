#pragma once
/// @file riccati/detail/lyapunov_kron.hpp
/// Internal: the declaration of the CARE solver's Lyapunov operator, here only because
/// CareSolverT holds it by value (its size). Defined in cpp/src/riccati/lyapunov_kron.cpp.

#include <vpflip/linalg/detail/dense_lu.hpp>
#include <vpflip/riccati/detail/care_sizes.hpp>

#include <Eigen/Core>

namespace vpflip::detail {

/// Lyapunov operator X -> Ac^T X + X Ac restricted to symmetric X, as a dense system in the
/// P = N(N+1)/2 upper-triangular unknowns (21 for N = 6), LU-factored with partial pivoting.
/// N = Eigen::Dynamic holds up to MaxN states (78 unknowns for 12) in fixed storage. S is the
/// scalar.
///
/// A fixed-size operator factored for reuse also keeps its explicit inverse: the chord steps of
/// the warm Newton-Kleinman solve apply one factorization several times, and a P x P product
/// costs a fraction of two triangular substitutions (a fixed-length, vectorized loop against a
/// triangle of varying lengths). The correction a chord step computes only has to contract the
/// residual, which is evaluated afresh after every step, so the inverse's rounding (a few
/// times the LU solve's) moves the converged X by round-off alone.
template <int N, int MaxN = N, class S = double>
class SymmetricLyapunovKron {
 public:
  static constexpr int P = packed_count(N);
  static constexpr int MaxP = packed_count(capacity(N, MaxN));
  using MatN = CareMat<N, N, MaxN, MaxN, S>;
  /// Builds and factors the operator of Ac. False when it is numerically singular
  /// (Ac has eigenvalues with lambda_i + lambda_j = 0).
  /// With `for_reuse`, a fixed-size operator also forms its inverse for the solves that follow.
  bool factor(const MatN& Ac, bool for_reuse = false) noexcept;
  /// Solves Ac^T X + X Ac = C for symmetric X (C symmetric) with the last factorization.
  void solve(const MatN& C, MatN& X) const noexcept;

 private:
  // Only a fixed size keeps an inverse (its storage would be 78 x 78 for the dynamic capacity).
  static constexpr bool kKeepsInverse = N != Eigen::Dynamic;
  static constexpr int InvP = kKeepsInverse ? P : 1;
  CareMat<P, P, MaxP, MaxP, S> op_;
  DenseLU<P, MaxP, S> lu_;
  Eigen::Matrix<S, InvP, InvP, Eigen::RowMajor> inv_;  // row-major: each entry of a solve is one contiguous dot product
  bool has_inverse_ = false;
};

}  // namespace vpflip::detail
