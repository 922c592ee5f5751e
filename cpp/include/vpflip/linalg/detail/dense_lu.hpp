#pragma once
/// @file linalg/detail/dense_lu.hpp
/// Internal: the declaration of the CARE solver's small dense LU, here only because
/// CareSolverT holds it by value (its size). The member definitions are private to the library
/// (cpp/src/linalg/dense_lu.hpp); nothing outside vpflip's sources may call them.

#include <Eigen/Core>

namespace vpflip::detail {

/// LU factorization with partial pivoting of a small matrix, written for sizes 1 .. 78 where
/// Eigen's PartialPivLU spends most of its time in blocked kernels (packing,
/// triangular_solve_matrix) meant for large matrices. Column-major; every inner loop is a
/// contiguous axpy or dot product. K is the size, or Eigen::Dynamic with storage for up to
/// MaxK (the size is then that of the matrix factored; nothing is ever allocated). S is the
/// scalar (float or double).
template <int K, int MaxK = K, class S = double>
class DenseLU {
 public:
  using Mat = Eigen::Matrix<S, K, K, Eigen::ColMajor, MaxK, MaxK>;
  /// Factors P A = L U. False when a pivot is below K eps(S) max|A| (numerically singular).
  bool compute(const Mat& A) noexcept;
  /// B <- A^-1 B (B has size() rows).
  template <typename Derived>
  void solve_in_place(Eigen::MatrixBase<Derived>& B) const noexcept;
  /// B <- A^-T B.
  template <typename Derived>
  void solve_transposed_in_place(Eigen::MatrixBase<Derived>& B) const noexcept;
  /// Size of the matrix last factored (K when fixed).
  int size() const noexcept { return static_cast<int>(lu_.rows()); }
  /// log |det A|.
  S log_abs_det() const noexcept;
  /// min |U(k,k)| / max |U(k,k)|, a cheap conditioning indicator.
  S pivot_ratio() const noexcept;

 private:
  void solve_column(S* b) const noexcept;
  void solve_column_transposed(S* b) const noexcept;
  Mat lu_;
  S inv_diag_[MaxK] = {};  ///< 1 / U(k,k)
  int piv_[MaxK] = {};
};

}  // namespace vpflip::detail
