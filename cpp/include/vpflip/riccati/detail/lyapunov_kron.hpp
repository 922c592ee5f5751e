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
template <int N, int MaxN = N, class S = double>
class SymmetricLyapunovKron {
 public:
  static constexpr int P = packed_count(N);
  static constexpr int MaxP = packed_count(capacity(N, MaxN));
  using MatN = CareMat<N, N, MaxN, MaxN, S>;
  /// Builds and factors the operator of Ac. False when it is numerically singular
  /// (Ac has eigenvalues with lambda_i + lambda_j = 0).
  bool factor(const MatN& Ac) noexcept;
  /// Solves Ac^T X + X Ac = C for symmetric X (C symmetric) with the last factorization.
  void solve(const MatN& C, MatN& X) const noexcept;

 private:
  CareMat<P, P, MaxP, MaxP, S> op_;
  DenseLU<P, MaxP, S> lu_;
};

}  // namespace vpflip::detail
